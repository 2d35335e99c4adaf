// Implementation of axes.hpp: the window maximum by dilation, then the
// plateaus of each row.
// Included at the end of axes.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_AXES_IMPL_HPP
#define DPSYM_DETAIL_AXES_IMPL_HPP

#include <algorithm>
#include <climits>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../axes.hpp"
#include "errors.hpp"

namespace dpsym {

namespace detail {

// The maxima of one row: s the row, m its window maximum (max over |x'-x| <= q),
// out the row of N (all zero on entry); buf is scratch.
template <typename T>
void rowMaximaRow(const T* s, const T* m, T* out, int W, bool wrap, std::vector<T>& buf) {
    // Walk the runs from a run boundary: column 0 under clip; under wrap the
    // first column that differs from its left neighbour (a run may cross the
    // seam). t is the row rotated to start there, with the neighbours across
    // its ends at t[-1] and t[W] (so no index is taken modulo W in the walk).
    int start = 0;
    if (wrap) {
        start = -1;
        for (int x = 0; x < W; ++x)
            if (s[x] != s[x == 0 ? W - 1 : x - 1]) {
                start = x;
                break;
            }
        if (start < 0) return;  // one constant run: no maximum
    }
    buf.resize(static_cast<size_t>(W) + 2);
    T* t = buf.data() + 1;
    std::copy(s + start, s + W, t);
    std::copy(s, s + start, t + (W - start));
    t[-1] = t[W - 1];  // read only under wrap
    t[W] = t[0];

    for (int a = 0; a < W;) {
        const T v = t[a];
        int b = a;
        while (b + 1 < W && t[b + 1] == v) ++b;
        // [a, b] is a maximal run; its outside neighbours must be smaller
        // (off-image counts as smaller under clip, but a whole-row run is no maximum).
        bool isMax = v > 0;
        if (wrap) {
            isMax = isMax && t[a - 1] < v && t[b + 1] < v;
        } else {
            isMax = isMax && !(a == 0 && b == W - 1) && (a == 0 || t[a - 1] < v) && (b == W - 1 || t[b + 1] < v);
        }
        if (isMax) {
            int c = start + a + (b - a) / 2;  // the plateau's centre, back in row coordinates
            if (c >= W) c -= W;
            if (m[c] <= v) out[c] = v;  // S(c) >= every S within |x'-x| <= q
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
    auto rowsOf = [&](auto zero, const cv::Range& rows) {
        using T = decltype(zero);
        std::vector<T> buf;
        for (int y = rows.start; y < rows.end; ++y)
            detail::rowMaximaRow(s.ptr<T>(y), windowMax.ptr<T>(y), n.ptr<T>(y), W, wrap, buf);
    };
    cv::parallel_for_(cv::Range(0, s.rows), [&](const cv::Range& rows) {
        switch (s.depth()) {
            case CV_8U: rowsOf(uchar(), rows); break;
            case CV_16U: rowsOf(ushort(), rows); break;
            default: rowsOf(float(), rows); break;
        }
    });
    n.copyTo(N);
}

}  // namespace dpsym

#endif
