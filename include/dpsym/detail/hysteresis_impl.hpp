// Implementation of hysteresis.hpp: exact thresholds per depth, 8-connected
// components, and a union-find that joins components across the seam.
// Included at the end of hysteresis.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_HYSTERESIS_IMPL_HPP
#define DPSYM_DETAIL_HYSTERESIS_IMPL_HPP

#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../hysteresis.hpp"
#include "errors.hpp"

namespace dpsym {

namespace detail {

// mask = (src >= t), exact for every depth and any double t: integer pixels
// compare with ceil(t), float pixels with the smallest float >= t.
inline void atLeast(const cv::Mat& src, double t, cv::Mat& mask) {
    if (src.depth() == CV_32F) {
        float f = static_cast<float>(t);
        if (static_cast<double>(f) < t) f = std::nextafter(f, std::numeric_limits<float>::infinity());
        cv::compare(src, static_cast<double>(f), mask, cv::CMP_GE);
        return;
    }
    const double top = src.depth() == CV_8U ? 255.0 : 65535.0;
    const double k = std::ceil(t);
    if (k <= 0)
        mask = cv::Mat(src.size(), CV_8U, cv::Scalar(255));
    else if (k > top)
        mask = cv::Mat(src.size(), CV_8U, cv::Scalar(0));
    else
        cv::compare(src, k, mask, cv::CMP_GE);
}

// Union-find over component labels.
inline int findRoot(std::vector<int>& parent, int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
}

}  // namespace detail

inline void hysteresis(cv::InputArray N, cv::OutputArray H, double low, double high, Border border, bool binary) {
    const cv::Mat n = N.getMat();
    detail::checkOneChannelImage(n, "N");
    HysteresisParams check;
    check.low = low;
    check.high = high;
    check.validate();

    cv::Mat weak, strong, labels;
    detail::atLeast(n, low, weak);
    detail::atLeast(n, high, strong);
    const int count = cv::connectedComponents(weak, labels, 8, CV_32S);

    // Under wrap, components touching across the seam are one: (y, W-1) is a
    // neighbour of (y-1, 0), (y, 0) and (y+1, 0).
    std::vector<int> parent(count);
    std::iota(parent.begin(), parent.end(), 0);
    const int W = n.cols, Hh = n.rows;
    if (border == Border::Wrap) {
        for (int y = 0; y < Hh; ++y) {
            const int a = labels.at<int>(y, W - 1);
            if (a == 0) continue;
            for (int dy = -1; dy <= 1; ++dy) {
                if (y + dy < 0 || y + dy >= Hh) continue;
                const int b = labels.at<int>(y + dy, 0);
                if (b != 0) parent[detail::findRoot(parent, a)] = detail::findRoot(parent, b);
            }
        }
    }

    // A component is kept when one of its pixels is strong.
    std::vector<unsigned char> keepLabel(count, 0);
    for (int y = 0; y < Hh; ++y) {
        const int* l = labels.ptr<int>(y);
        const uchar* s = strong.ptr<uchar>(y);
        for (int x = 0; x < W; ++x)
            if (s[x]) keepLabel[detail::findRoot(parent, l[x])] = 1;
    }
    keepLabel[0] = 0;  // background: below low
    for (int i = 1; i < count; ++i) keepLabel[i] = keepLabel[detail::findRoot(parent, i)];

    cv::Mat keep(n.size(), CV_8U);
    for (int y = 0; y < Hh; ++y) {
        const int* l = labels.ptr<int>(y);
        uchar* k = keep.ptr<uchar>(y);
        for (int x = 0; x < W; ++x) k[x] = keepLabel[l[x]] ? 255 : 0;
    }

    cv::Mat out(n.size(), binary ? CV_8U : n.type(), cv::Scalar(0));
    if (binary)
        out.setTo(255, keep);
    else
        n.copyTo(out, keep);
    out.copyTo(H);
}

}  // namespace dpsym

#endif
