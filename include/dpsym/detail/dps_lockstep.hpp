// The lockstep DPS kernel: the pixels x0 .. x0+L-1 of a row solved together,
// one SIMD lane each (OpenCV's 128-bit universal intrinsics: SSE2 on x86_64,
// NEON on aarch64, whatever the consumer compiles for). Their patterns are
// neighbouring loads (L_i of pixel x0+j is I[x0+j-i]). It gives exactly what
// the scalar kernel (dps_kernel.hpp) gives, for the masks whose valid cells
// at step k are a diagonal band |l - r| <= D_k (none, band, sector; not
// custom), and holds only that band: memory O(D), not O(n^2).
//
// At step k the border cells are (k, k-j) and (k-j, k), j = 1..D_k, and the
// corner (k, k); indexing them by d = l - r, each depends on the previous
// border at d-1, d, d+1 and on its neighbour of the same border nearer the
// edge (spec order: (k, r) after (k, r-1), (r, k) after (r-1, k)):
//   (k, k-j): min(P[j-1] + w1 t, N[j+1] + w2 t, P[j] + w3 t)
//   (k-j, k): min(N[-j-1] + w1 t, P[1-j] + w2 t, P[-j] + w3 t)
//   (k, k):   min(N[-1] + w1 t, N[1] + w2 t, P[0] + w3 t)
// with P the previous border, N the current one, +inf outside |d| <= D.
//
// Two numeric modes:
//  - Double: the scalar kernel's arithmetic lane by lane (pixels as double,
//    |L - R| summed over channels in order, each product rounded, then added).
//  - Saturating uint16, for 8-bit input with integral weights when
//    T + max(w) * 255 * channels < 65535: costs are integers, and a cost that
//    saturates at 65535 can never matter: a lane's best cell at step k-1 costs
//    <= T, its diagonal successor is valid under these masks, so the step-k
//    minimum is <= T + w3 * t_max < 65535 and exact, ties compare exactly,
//    and Pe > T is decided on exact values.
#ifndef DPSYM_DETAIL_DPS_LOCKSTEP_HPP
#define DPSYM_DETAIL_DPS_LOCKSTEP_HPP

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>

#include "fp.hpp"

#if CV_SIMD128 && CV_SIMD128_64F
#define DPSYM_HAVE_LOCKSTEP 1
#else
#define DPSYM_HAVE_LOCKSTEP 0
#endif

namespace dpsym {
namespace detail {

#if DPSYM_HAVE_LOCKSTEP

// The two lane types, with what the kernel needs of each.
struct LanesU16 {
    using Vec = cv::v_uint16x8;
    using Elem = ushort;
    static constexpr int kLanes = 8;
    static Vec all(double v) { return cv::v_setall_u16(static_cast<ushort>(v)); }
    static Vec inf() { return cv::v_setall_u16(65535); }
    static Vec load(const Elem* p) { return cv::v_load(p); }
    static Vec absdiff(const Vec& a, const Vec& b) { return cv::v_absdiff(a, b); }
    static Vec add(const Vec& a, const Vec& b) { return a + b; }  // saturating
    static Vec mul(const Vec& w, const Vec& t) { return cv::v_mul_wrap(w, t); }  // w*t < 65535: exact
};

struct LanesF64 {
    using Vec = cv::v_float64x2;
    using Elem = double;
    static constexpr int kLanes = 2;
    static Vec all(double v) { return cv::v_setall_f64(v); }
    static Vec inf() { return cv::v_setall_f64(std::numeric_limits<double>::infinity()); }
    static Vec load(const Elem* p) { return cv::v_load(p); }
    static Vec absdiff(const Vec& a, const Vec& b) { return cv::v_absdiff(a, b); }  // |a - b|, exact as std::abs
    static Vec add(const Vec& a, const Vec& b) { return a + b; }
    static Vec mul(const Vec& w, const Vec& t) {
        Vec p = w * t;
        roundedInPlace(p.val);  // no fused multiply-add with the following addition
        return p;
    }
};

// One row, laid out for the kernel: each channel a plane of Elem, padded by
// `pad` elements on both sides (circular copies under wrap, zeros under clip:
// a lane never reads past its own radius, lanes past the row are discarded).
template <class Lanes>
struct LockstepRow {
    std::vector<typename Lanes::Elem> planes;
    int W = 0, cn = 1, pad = 0, stride = 0;
    const typename Lanes::Elem* plane(int c) const { return planes.data() + static_cast<size_t>(c) * stride + pad; }
};

struct LockstepParams {
    double w1, w2, w3, threshold;
    int maxRadius;
    bool wrap;
    std::vector<int> D;  // D[k]: the valid cells of step k are |l - r| <= D[k] (non-decreasing)
};

// The per-thread state: the two borders, one Vec per d in [-D-1, D+1].
template <class Lanes>
struct LockstepWork {
    std::vector<typename Lanes::Vec> P, N;
};

// DPS of the pixels x0 .. x0+L-1 of `row` (n[j] the effective radius of lane
// j, 0 for lanes past the row); results into pl, pr, cost (L entries).
template <class Lanes>
void lockstepBlock(const LockstepRow<Lanes>& row, const LockstepParams& p, const int* n, int x0,
                   LockstepWork<Lanes>& work, ushort* plOut, ushort* prOut, float* costOut) {
    using Vec = typename Lanes::Vec;
    using Elem = typename Lanes::Elem;
    constexpr int L = Lanes::kLanes;
    const int cn = row.cn;

    int kmax = 0;
    Elem nLane[L];
    for (int j = 0; j < L; ++j) {
        kmax = std::max(kmax, n[j]);
        nLane[j] = static_cast<Elem>(n[j]);
    }
    const int Dmax = p.D[kmax] + 1;  // a border reads one past its own band: +inf there
    const size_t size = static_cast<size_t>(2 * Dmax + 1);
    if (work.P.size() < size) {
        work.P.resize(size);
        work.N.resize(size);
    }
    const Vec inf = Lanes::inf(), zero = Lanes::all(0);
    for (size_t i = 0; i < size; ++i) work.P[i] = work.N[i] = inf;
    Vec* P = work.P.data() + Dmax;  // P[d], d in [-Dmax, Dmax]; +inf where |d| > D of its step
    Vec* N = work.N.data() + Dmax;
    P[0] = zero;  // C(0,0) = w3 * T(0,0) = 0: both patterns start at the pixel

    const Vec w1 = Lanes::all(p.w1), w2 = Lanes::all(p.w2), w3 = Lanes::all(p.w3);
    const Vec T = Lanes::all(p.threshold);
    const Vec nv = Lanes::load(nLane);
    Vec resCost = zero, resPL = zero, resPR = zero;
    Vec active = zero < nv;  // n = 0: the result of step 0

    // t(l, r) of the lanes: sum over channels of |I[x - l] - I[x + r]|
    auto transition = [&](int l, int r) {
        Vec t = Lanes::absdiff(Lanes::load(row.plane(0) + x0 - l), Lanes::load(row.plane(0) + x0 + r));
        for (int c = 1; c < cn; ++c)
            t = Lanes::add(t, Lanes::absdiff(Lanes::load(row.plane(c) + x0 - l), Lanes::load(row.plane(c) + x0 + r)));
        return t;
    };
    auto cell = [&](const Vec& a, const Vec& b, const Vec& c, const Vec& t) {
        return cv::v_min(cv::v_min(Lanes::add(a, Lanes::mul(w1, t)), Lanes::add(b, Lanes::mul(w2, t))),
                         Lanes::add(c, Lanes::mul(w3, t)));
    };

    for (int k = 1; k <= kmax && cv::v_check_any(active); ++k) {
        const int Dk = p.D[k];
        // (k, k-j) from the edge in: j = Dk .. 1
        for (int j = Dk; j >= 1; --j) N[j] = cell(P[j - 1], N[j + 1], P[j], transition(k, k - j));
        // (k-j, k) from the edge in
        for (int j = Dk; j >= 1; --j) N[-j] = cell(N[-j - 1], P[1 - j], P[-j], transition(k - j, k));
        N[0] = cell(N[-1], N[1], P[0], transition(k, k));

        // the cheapest border cell; ties to the first of (k,k), (k,k-1), (k-1,k), (k,k-2), ...
        const Vec kv = Lanes::all(k);
        Vec best = N[0], bpl = kv, bpr = kv;
        for (int j = 1; j <= Dk; ++j) {
            const Vec kj = Lanes::all(k - j);
            const Vec a = N[j] < best;
            best = cv::v_select(a, N[j], best);
            bpl = cv::v_select(a, kv, bpl);
            bpr = cv::v_select(a, kj, bpr);
            const Vec b = N[-j] < best;
            best = cv::v_select(b, N[-j], best);
            bpl = cv::v_select(b, kj, bpl);
            bpr = cv::v_select(b, kv, bpr);
        }
        const Vec reachable = best < inf;  // else the result of step k-1 stands
        const Vec take = active & reachable;
        resCost = cv::v_select(take, best, resCost);
        resPL = cv::v_select(take, bpl, resPL);
        resPR = cv::v_select(take, bpr, resPR);
        // stop: nothing reachable, Pe > T (the failing step's cell stands), or k = n
        active = take & (best <= T) & (kv < nv);
        std::swap(P, N);
    }

    Elem c[L], a[L], b[L];
    cv::v_store(c, resCost);
    cv::v_store(a, resPL);
    cv::v_store(b, resPR);
    for (int j = 0; j < L; ++j) {
        plOut[j] = static_cast<ushort>(a[j]);
        prOut[j] = static_cast<ushort>(b[j]);
        costOut[j] = static_cast<float>(c[j]);
    }
}

#endif  // DPSYM_HAVE_LOCKSTEP

}  // namespace detail
}  // namespace dpsym

#endif
