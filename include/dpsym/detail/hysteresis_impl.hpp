// Implementation of hysteresis.hpp. Two exact ways, chosen by how many
// pixels are >= low: a flood fill from the pixels >= high through
// 8-neighbours >= low (the spec's definition as an algorithm), which touches
// only those pixels, for sparse images like an axes image; and for dense
// ones 8-connected components of the pixels >= low (cv::connectedComponents,
// a fixed cost per pixel) joined across the seam by a union-find, kept where
// one of their pixels is >= high.
// Included at the end of hysteresis.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_HYSTERESIS_IMPL_HPP
#define DPSYM_DETAIL_HYSTERESIS_IMPL_HPP

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../hysteresis.hpp"
#include "errors.hpp"

namespace dpsym {

namespace detail {

// v >= t for pixels of type T, exactly, as one comparison with a T:
// integer pixels compare with ceil(t) (clamped: `none` when t is above the
// type's range), float pixels with the smallest float >= t.
template <typename T>
struct AtLeast {
    T k{};
    bool none = false;  // no pixel is >= t

    explicit AtLeast(double t) {
        if (std::numeric_limits<T>::is_integer) {
            const double c = std::ceil(t);
            none = c > static_cast<double>(std::numeric_limits<T>::max());
            k = c <= 0 ? T(0) : none ? T(0) : static_cast<T>(c);
        } else {
            float f = static_cast<float>(t);  // t beyond the floats: +-inf, still exact
            if (static_cast<double>(f) < t) f = std::nextafter(f, std::numeric_limits<float>::infinity());
            k = static_cast<T>(f);
        }
    }
    bool operator()(T v) const { return !none && v >= k; }
};

// Which way (tests run each; Auto: the flood where at most 1/8 of the
// pixels are >= low, where it was measured faster than the labelling).
enum class HysteresisMethod { Auto, Flood, Labels };

// The labelling: 8-connected components of the pixels >= low (under wrap
// those touching across the seam are one: (y, W-1) is a neighbour of
// (y-1, 0), (y, 0) and (y+1, 0)), kept where one of their pixels is >= high.
template <typename T, typename O>
void hysteresisLabels(const cv::Mat& n, const AtLeast<T>& weak, const AtLeast<T>& strong, bool wrap, bool binary,
                      cv::Mat& out) {
    const int W = n.cols, H = n.rows;
    cv::Mat labels;
    const cv::Mat weakMask = n >= weak.k;  // exact: weak.k is a T
    const int count = cv::connectedComponents(weakMask, labels, 8, CV_32S);
    std::vector<int> parent(count);
    std::iota(parent.begin(), parent.end(), 0);
    auto root = [&](int i) {
        while (parent[i] != i) i = parent[i] = parent[parent[i]];
        return i;
    };
    if (wrap) {
        for (int y = 0; y < H; ++y) {
            const int a = labels.at<int>(y, W - 1);
            if (a == 0) continue;
            for (int yy = std::max(y - 1, 0); yy <= std::min(y + 1, H - 1); ++yy) {
                const int b = labels.at<int>(yy, 0);
                if (b != 0) parent[root(a)] = root(b);
            }
        }
    }
    std::vector<uchar> keepLabel(count, 0);
    for (int y = 0; y < H; ++y) {
        const int* l = labels.ptr<int>(y);
        const T* r = n.ptr<T>(y);
        for (int x = 0; x < W; ++x)
            if (strong(r[x])) keepLabel[root(l[x])] = 1;
    }
    keepLabel[0] = 0;  // background: below low
    for (int i = 1; i < count; ++i) keepLabel[i] = keepLabel[root(i)];
    for (int y = 0; y < H; ++y) {
        const int* l = labels.ptr<int>(y);
        const T* r = n.ptr<T>(y);
        O* o = out.ptr<O>(y);
        for (int x = 0; x < W; ++x)
            if (keepLabel[l[x]]) o[x] = binary ? O(255) : static_cast<O>(r[x]);
    }
}

// Writes the kept pixels into `out` (zero on entry, n's size, type O): N, or
// 255 when `binary`.
template <typename T, typename O>
void hysteresisFill(const cv::Mat& n, double low, double high, bool wrap, bool binary, cv::Mat& out,
                    HysteresisMethod method) {
    const AtLeast<T> weak(low), strong(high);
    if (strong.none) return;  // nothing is strong (and low <= high: nothing is kept)
    const int W = n.cols, H = n.rows;

    // open[y][x] = 1 where N >= low and not yet queued, by a loop the compiler
    // vectorises; a border of zeros around the image (rows -1 and H, columns
    // -1 and W): an off-image neighbour is never open
    cv::Mat openMat(H + 2, W + 2, CV_8U);
    std::memset(openMat.data, 0, openMat.step[0] * openMat.rows);
    const ptrdiff_t os = static_cast<ptrdiff_t>(openMat.step[0]);
    uchar* const open = openMat.ptr<uchar>(1) + 1;
    size_t weakCount = 0;
    for (int y = 0; y < H; ++y) {
        const T* row = n.ptr<T>(y);
        uchar* o = open + y * os;
        unsigned rowCount = 0;
        for (int x = 0; x < W; ++x) rowCount += o[x] = row[x] >= weak.k;  // (weak.none implies strong.none)
        weakCount += rowCount;
    }
    if (method == HysteresisMethod::Labels ||
        (method == HysteresisMethod::Auto && weakCount > static_cast<size_t>(W) * H / 8))
        return hysteresisLabels<T, O>(n, weak, strong, wrap, binary, out);

    uchar* const Od = out.data;
    const uchar* const Nd = n.data;
    const size_t ostep = out.step[0], nstep = n.step[0];
    std::vector<cv::Point> queue(1024);
    std::vector<uchar> seed(static_cast<size_t>(W) + 8, 0);
    for (int y0 = 0; y0 < H; ++y0) {
        // The pixels >= high of row y0 that no earlier row's flood reached,
        // queued (and closed), 8 at a time; then one flood from them (row by
        // row, the flood stays near the rows in cache).
        const T* row = n.ptr<T>(y0);
        uchar* o0 = open + y0 * os;
        for (int x = 0; x < W; ++x) seed[x] = (row[x] >= strong.k) & o0[x];
        size_t end = 0;
        for (int x8 = 0; x8 < W; x8 += 8) {
            uint64_t eight;
            std::memcpy(&eight, seed.data() + x8, 8);
            for (; eight; eight &= eight - 1) {
                const int x = x8 + __builtin_ctzll(eight) / 8;
                if (queue.size() <= end) queue.resize(2 * queue.size());
                queue[end++] = cv::Point(x, y0);
                o0[x] = 0;
            }
        }

        // Breadth-first, without data-dependent branches: the 8 neighbours
        // are read first (a uchar store may alias anything, so reads after one
        // would wait for it), then each is queued, the queue's end advanced
        // only if it was open, and all closed. An axes image is short chains,
        // whose branches would mispredict; and first-in first-out, the next
        // pixel does not depend on this one's reads, so the CPU overlaps them.
        for (size_t head = 0; head < end; ++head) {
            if (queue.size() < end + 8) queue.resize(2 * queue.size());
            const cv::Point p = queue[head];
            reinterpret_cast<O*>(Od + p.y * ostep)[p.x] =
                binary ? O(255) : static_cast<O>(reinterpret_cast<const T*>(Nd + p.y * nstep)[p.x]);
            // the 8 neighbours; under wrap columns 0 and W-1 are adjacent
            const int xl = p.x > 0 ? p.x - 1 : wrap ? W - 1 : -1;
            const int xr = p.x < W - 1 ? p.x + 1 : wrap ? 0 : W;
            uchar* const up = open + (p.y - 1) * os;
            uchar* const mid = up + os;
            uchar* const down = mid + os;
            const size_t c0 = up[xl], c1 = up[p.x], c2 = up[xr], c3 = mid[xl], c4 = mid[xr], c5 = down[xl],
                         c6 = down[p.x], c7 = down[xr];
            up[xl] = up[p.x] = up[xr] = mid[xl] = mid[xr] = down[xl] = down[p.x] = down[xr] = 0;
            cv::Point* q = queue.data() + end;
            size_t k = 0;
            q[k] = {xl, p.y - 1}, k += c0;
            q[k] = {p.x, p.y - 1}, k += c1;
            q[k] = {xr, p.y - 1}, k += c2;
            q[k] = {xl, p.y}, k += c3;
            q[k] = {xr, p.y}, k += c4;
            q[k] = {xl, p.y + 1}, k += c5;
            q[k] = {p.x, p.y + 1}, k += c6;
            q[k] = {xr, p.y + 1}, k += c7;
            end += k;
        }
    }
}

}  // namespace detail

namespace detail {

inline void hysteresisWith(const cv::Mat& n, cv::OutputArray H, double low, double high, Border border, bool binary,
                           HysteresisMethod method) {
    const bool wrap = border == Border::Wrap;
    // Written into H's own memory, unless H overlaps N (in place): then into
    // a fresh matrix, copied at the end.
    const int type = binary ? CV_8U : n.type();
    bool direct = H.kind() == cv::_InputArray::MAT;
    if (direct) {
        const cv::Mat h = H.getMat();
        direct = h.empty() || h.dataend <= n.datastart || n.dataend <= h.datastart;
    }
    cv::Mat out;
    if (direct) {
        H.create(n.size(), type);
        out = H.getMat();
        out.setTo(0);
    } else {
        out = cv::Mat(n.size(), type, cv::Scalar(0));
    }
    switch (n.depth()) {
        case CV_8U: hysteresisFill<uchar, uchar>(n, low, high, wrap, binary, out, method); break;
        case CV_16U:
            if (binary) hysteresisFill<ushort, uchar>(n, low, high, wrap, true, out, method);
            else hysteresisFill<ushort, ushort>(n, low, high, wrap, false, out, method);
            break;
        default:
            if (binary) hysteresisFill<float, uchar>(n, low, high, wrap, true, out, method);
            else hysteresisFill<float, float>(n, low, high, wrap, false, out, method);
            break;
    }
    if (!direct) out.copyTo(H);
}

}  // namespace detail

inline void hysteresis(cv::InputArray N, cv::OutputArray H, double low, double high, Border border, bool binary) {
    const cv::Mat n = N.getMat();
    detail::checkOneChannelImage(n, "N");
    HysteresisParams check;
    check.low = low;
    check.high = high;
    check.validate();
    detail::hysteresisWith(n, H, low, high, border, binary, detail::HysteresisMethod::Auto);
}

}  // namespace dpsym

#endif
