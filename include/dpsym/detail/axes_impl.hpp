// Implementation of axes.hpp: the window maximum by dilation, then the
// plateaus of each row.
// Included at the end of axes.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_AXES_IMPL_HPP
#define DPSYM_DETAIL_AXES_IMPL_HPP

#include <algorithm>
#include <climits>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../axes.hpp"
#include "errors.hpp"

namespace dpsym {

namespace detail {

// The maxima of one row: s the row, m its window maximum (max over |x'-x| <= q),
// out the row of N (all zero on entry).
template <typename T>
void rowMaximaRow(const T* s, const T* m, T* out, int W, bool wrap) {
    // Walk the runs from a run boundary: column 0 under clip; under wrap the
    // first column that differs from its left neighbour (a run may cross the
    // seam). idx maps an offset from that start to a column.
    int start = 0;
    if (wrap) {
        start = -1;
        for (int x = 0; x < W; ++x)
            if (s[x] != s[(x + W - 1) % W]) {
                start = x;
                break;
            }
        if (start < 0) return;  // one constant run: no maximum
    }
    auto idx = [&](int k) { return ((start + k) % W + W) % W; };

    for (int a = 0; a < W;) {
        const T v = s[idx(a)];
        int b = a;
        while (b + 1 < W && s[idx(b + 1)] == v) ++b;
        // [a, b] is a maximal run; its outside neighbours must be smaller
        // (off-image counts as smaller under clip, but a whole-row run is no maximum).
        bool isMax = v > 0;
        if (wrap) {
            isMax = isMax && s[idx(a - 1)] < v && s[idx(b + 1)] < v;
        } else {
            isMax = isMax && !(a == 0 && b == W - 1) && (a == 0 || s[a - 1] < v) && (b == W - 1 || s[b + 1] < v);
        }
        if (isMax) {
            const int c = idx(a + (b - a) / 2);  // the plateau's centre
            if (m[c] <= v) out[c] = v;           // S(c) >= every S within |x'-x| <= q
        }
        a = b + 1;
    }
}

}  // namespace detail

inline void rowMaxima(cv::InputArray S, cv::OutputArray N, int radius, Border border) {
    const cv::Mat s = S.getMat();
    detail::checkOneChannelImage(s, "S");
    detail::checkIntRange(radius, 1, INT_MAX, "radius");
    const int W = s.cols;
    const bool wrap = border == Border::Wrap;

    // Window maximum over |x' - x| <= q; q >= W already covers the whole row.
    // BORDER_ISOLATED: pixels of a parent image around an ROI are off-image.
    const int q = std::min(radius, W);
    cv::Mat windowMax;
    const cv::Mat kernel = cv::Mat::ones(1, 2 * q + 1, CV_8U);
    if (wrap) {
        cv::Mat padded;
        cv::copyMakeBorder(s, padded, 0, 0, q, q, cv::BORDER_WRAP | cv::BORDER_ISOLATED);
        cv::dilate(padded, windowMax, kernel);
        windowMax = windowMax.colRange(q, q + W);
    } else {
        // off-image pixels never win
        cv::dilate(s, windowMax, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT | cv::BORDER_ISOLATED);
    }

    cv::Mat n(s.size(), s.type(), cv::Scalar(0));
    cv::parallel_for_(cv::Range(0, s.rows), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
            switch (s.depth()) {
                case CV_8U:
                    detail::rowMaximaRow(s.ptr<uchar>(y), windowMax.ptr<uchar>(y), n.ptr<uchar>(y), W, wrap);
                    break;
                case CV_16U:
                    detail::rowMaximaRow(s.ptr<ushort>(y), windowMax.ptr<ushort>(y), n.ptr<ushort>(y), W, wrap);
                    break;
                default:
                    detail::rowMaximaRow(s.ptr<float>(y), windowMax.ptr<float>(y), n.ptr<float>(y), W, wrap);
                    break;
            }
        }
    });
    n.copyTo(N);
}

}  // namespace dpsym

#endif
