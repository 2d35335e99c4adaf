// Implementation of axes.hpp: one pass per row, branch-free where it can be.
// A plateau [a, b] of up to 4 pixels is a maximum iff its outside
// neighbours are smaller (and it is positive, and its centre dominates the
// window): a handful of comparisons around its centre, decided for every
// pixel at once by a loop the compiler vectorises and written as a select
// (S is mostly short plateaus). Longer plateaus are found by their first
// pixel and walked one by one. The window |x' - x| <= q is the max of the
// row shifted by 1..q (q small) or a sliding maximum (q large); for q = 1 it
// is implied by the plateau test and never computed.
// Included at the end of axes.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_AXES_IMPL_HPP
#define DPSYM_DETAIL_AXES_IMPL_HPP

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include <opencv2/core.hpp>

#include "../axes.hpp"
#include "errors.hpp"

namespace dpsym {

namespace detail {

// Windows wider than this use the sliding maximum.
constexpr int kAxesShiftedWindow = 16;

// m[x] = max(t[x - q .. x + q]) for x in [0, W), t readable on [-q, W+q);
// van Herk / Gil-Werman: prefix and suffix maxima of blocks of 2q+1, each
// window the max of one suffix and one prefix.
template <typename T>
void slidingMax(const T* t, int W, int q, T* m, std::vector<T>& g, std::vector<T>& h) {
    const int K = 2 * q + 1, M = W + 2 * q;
    const T* P = t - q;
    g.resize(static_cast<size_t>(M));
    h.resize(static_cast<size_t>(M));
    for (int j = 0; j < M; ++j) g[j] = j % K == 0 ? P[j] : std::max(g[j - 1], P[j]);
    for (int j = M - 1; j >= 0; --j) h[j] = (j == M - 1 || (j + 1) % K == 0) ? P[j] : std::max(h[j + 1], P[j]);
    for (int x = 0; x < W; ++x) m[x] = std::max(h[x], g[x + 2 * q]);
}

// Scratch of one thread.
template <typename T>
struct AxesScratch {
    std::vector<T> row, win, g, h;
    std::vector<uint8_t> first;
};

// The maxima of one row s (width W, window radius 1 <= q <= W) into out.
template <typename T>
void rowMaximaRow(const T* s, T* out, int W, int q, bool wrap, AxesScratch<T>& sc) {
    // Under clip a constant row is one run, the whole row: no maximum. Any
    // other run has an outside neighbour on the image.
    if (!wrap && std::count(s, s + W, s[0]) == W) return std::fill(out, out + W, T(0));

    // t: the row padded by P >= q on both sides, continued circularly under
    // wrap, below every pixel under clip ("off-image counts as smaller")
    const T below = std::numeric_limits<T>::lowest();
    const int P = std::max(q, 4);
    sc.row.resize(static_cast<size_t>(W) + 2 * P);
    T* t = sc.row.data() + P;
    std::copy(s, s + W, t);
    for (int i = 1; i <= P; ++i) {
        t[-i] = wrap ? s[((W - i) % W + W) % W] : below;
        t[W - 1 + i] = wrap ? s[(i - 1) % W] : below;
    }
    // m[x]: the window maximum (q > 1)
    T* m = nullptr;
    if (q > 1) {
        sc.win.resize(static_cast<size_t>(W));
        m = sc.win.data();
        if (q <= kAxesShiftedWindow) {
            std::copy(t, t + W, m);
            for (int d = 1; d <= q; ++d)
                for (int x = 0; x < W; ++x) m[x] = std::max(m[x], std::max(t[x - d], t[x + d]));
        } else {
            slidingMax(t, W, q, m, sc.g, sc.h);
        }
    }

    // x the centre a + floor((b - a) / 2) of a plateau [a, b] of 1..4 pixels
    // with smaller outside neighbours: [x, x], [x, x+1], [x-1, x+1], [x-1, x+2].
    // Under wrap these cells are distinct modulo W whenever the comparisons
    // can all hold (a cell met twice would be both equal to v and smaller).
    // first[x]: x starts a plateau of 5 or more.
    sc.first.resize(static_cast<size_t>(W) + 8);
    uint8_t* first = sc.first.data();
    auto shortPlateaus = [&](auto window) {
        for (int x = 0; x < W; ++x) {
            const T v = t[x];
            const bool pos = v > T(0);
            const bool gtL = v > t[x - 1], eqL = v == t[x - 1], gtR = v > t[x + 1], eqR = v == t[x + 1];
            const bool len1 = gtL & gtR;
            const bool len2 = gtL & eqR & (v > t[x + 2]);
            const bool len34 = eqL & (v > t[x - 2]) & eqR & ((v > t[x + 2]) | ((v == t[x + 2]) & (v > t[x + 3])));
            bool axis = pos & (len1 | len2 | len34);
            if constexpr (decltype(window)::value) axis = axis & (m[x] <= v);
            out[x] = axis ? v : T(0);
            first[x] = pos & gtL & eqR & (v == t[x + 2]) & (v == t[x + 3]) & (v == t[x + 4]);
        }
    };
    if (m) shortPlateaus(std::true_type());
    else shortPlateaus(std::false_type());
    std::fill(first + W, first + W + 8, uint8_t(0));

    // Plateaus [a, b] of 5 or more: b + 1 taken modulo W under wrap (a run
    // may cross the seam; it is found at its one first pixel, and the walk
    // ends before reaching a again, since the pixel left of a is smaller).
    auto at = [&](int i) { return i < W ? s[i] : wrap ? s[i - W] : below; };
    for (int x = 0; x < W; x += 8) {
        uint64_t eight;
        std::memcpy(&eight, first + x, 8);
        for (; eight; eight &= eight - 1) {
            const int a = x + __builtin_ctzll(eight) / 8;
            const T v = s[a];
            int b = a + 4;
            while (at(b + 1) == v) ++b;
            if (!(at(b + 1) < v)) continue;      // a larger right neighbour
            const int centre = a + (b - a) / 2;  // the plateau's centre (floor)
            // S(c) >= every S within |x' - c| <= q: the plateau and its outside
            // neighbours (smaller) are known; the window matters only beyond them
            if (q > std::min(centre - a, b - centre) + 1 && !(m[centre % W] <= v)) continue;
            out[centre % W] = v;
        }
    }
}

}  // namespace detail

inline void rowMaxima(cv::InputArray S, cv::OutputArray N, int radius, Border border) {
    const cv::Mat s = S.getMat();
    detail::checkOneChannelImage(s, "S");
    detail::checkIntRange(radius, 1, INT_MAX, "radius");
    const int W = s.cols;
    const bool wrap = border == Border::Wrap;
    const int q = std::min(radius, W);  // q >= W already covers the whole row

    // Written into N's own memory, unless N overlaps S (in place): then into
    // a fresh matrix, copied at the end.
    bool direct = N.kind() == cv::_InputArray::MAT;
    if (direct) {
        const cv::Mat m = N.getMat();
        direct = m.empty() || m.dataend <= s.datastart || s.dataend <= m.datastart;
    }
    cv::Mat n;
    if (direct) {
        N.create(s.size(), s.type());
        n = N.getMat();
    } else {
        n.create(s.size(), s.type());
    }

    auto rowsOf = [&](auto zero, const cv::Range& rows) {
        using T = decltype(zero);
        detail::AxesScratch<T> scratch;
        for (int y = rows.start; y < rows.end; ++y)
            detail::rowMaximaRow(s.ptr<T>(y), n.ptr<T>(y), W, q, wrap, scratch);
    };
    cv::parallel_for_(cv::Range(0, s.rows), [&](const cv::Range& rows) {
        switch (s.depth()) {
            case CV_8U: rowsOf(uchar(), rows); break;
            case CV_16U: rowsOf(ushort(), rows); break;
            default: rowsOf(float(), rows); break;
        }
    });
    if (!direct) n.copyTo(N);
}

}  // namespace dpsym

#endif
