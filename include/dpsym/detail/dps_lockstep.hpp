// The lockstep DPS kernel: the pixels x0 .. x0+L-1 of a row solved together,
// one SIMD lane each (OpenCV's 128-bit universal intrinsics: SSE2 on x86_64,
// NEON on aarch64, whatever the consumer compiles for). Their patterns are
// neighbouring loads (L_i of pixel x0+j is I[x0+j-i]). It gives exactly what
// the scalar kernel (dps_kernel.hpp) gives, for every mask. The mask is the
// same for every pixel, so a cell is valid or not in all lanes at once.
// Memory O(R) per thread: two borders of the search space, never a table.
//
// At step k the border cells are (k, k-j), j = 1..Dl_k, (k-j, k), j =
// 1..Dr_k, and the corner (k, k); Dl and Dr are non-decreasing envelopes of
// the valid cells (none, band, sector: the band |l - r| <= D_k, both sides;
// custom: the farthest valid cell of each side at this step or an earlier
// one); cells past them are invalid. Indexing the cells by d = l - r, each
// depends on the previous border at d-1, d, d+1 and on its neighbour of the
// same border nearer the edge (spec order: (k, r) after (k, r-1), (r, k)
// after (r-1, k)):
//   (k, k-j): min(P[j-1] + w1 t, N[j+1] + w2 t, P[j] + w3 t)
//   (k-j, k): min(N[-j-1] + w1 t, P[1-j] + w2 t, P[-j] + w3 t)
//   (k, k):   min(N[-1] + w1 t, N[1] + w2 t, P[0] + w3 t)
// with P the previous border, N the current one, +inf for invalid cells and
// past the envelopes (never written: since they do not shrink, each step
// overwrites everything the border two steps back left in N).
//
// Two numeric modes:
//  - Double: the scalar kernel's arithmetic lane by lane (pixels as double,
//    |L - R| summed over channels in order, each product rounded, then added).
//  - Saturating 16-bit, for 8-bit input with integral weights: costs are
//    integers and a cell holds min(its cost, L), L = kCost16Limit = 32767
//    (saturation commutes with min and with adding a non-negative term), L
//    also standing for +inf. Exact when T + max(w) * 255 * channels < L and
//    either
//    (a) every valid cell before step n has a valid successor in the next
//        border (none, band, sector: the diagonal one; a custom mask is
//        checked): a live lane's best cell at step k-1 costs <= T, so the
//        step-k minimum is <= T + max(w) * t_max < L and exact, a
//        saturated cell never wins or ties, and Pe > T is decided on exact
//        values; or
//    (b) 2 n max(w) * 255 * channels < L: a path to B_n has at most 2n
//        moves, so no cell saturates at all (a custom mask that fails (a)).
//    chooseKernel (symmetry_impl.hpp) checks this.
#ifndef DPSYM_DETAIL_DPS_LOCKSTEP_HPP
#define DPSYM_DETAIL_DPS_LOCKSTEP_HPP

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/hal/intrin.hpp>

#include "../stop.hpp"
#include "fp.hpp"

#if CV_SIMD128 && CV_SIMD128_64F
#define DPSYM_HAVE_LOCKSTEP 1
#else
#define DPSYM_HAVE_LOCKSTEP 0
#endif

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // wide lanes (dps_lanes_wide.hpp) pass only inside flattened kernels
#endif

namespace dpsym {
namespace detail {

// The largest cost of the 16-bit lanes; it also stands for +inf there.
constexpr int kCost16Limit = 32767;

#if DPSYM_HAVE_LOCKSTEP

// The two lane types, with what the kernel needs of each. The 16-bit lanes
// are signed with costs in 0..kCost16Limit, so that on x86 every operation
// is one native instruction (SSE2 and AVX2 have signed 16-bit compares,
// minima and saturating sums; unsigned ones take two to four).
struct LanesI16 {
    using Vec = cv::v_int16x8;
    using Mask = Vec;
    using Elem = short;
    static constexpr int kLanes = 8;
    static Vec all(double v) { return cv::v_setall_s16(static_cast<short>(v)); }
    static Vec inf() { return cv::v_setall_s16(kCost16Limit); }
    static Vec load(const Elem* p) { return cv::v_load(p); }
    static Vec absdiff(const Vec& a, const Vec& b) { return cv::v_reinterpret_as_s16(cv::v_absdiff(a, b)); }  // <= 255
    static Vec add(const Vec& a, const Vec& b) { return a + b; }  // saturating at 32767
    static Vec sub(const Vec& a, const Vec& b) { return a - b; }  // a >= b here
    static Vec mul(const Vec& w, const Vec& t) { return cv::v_mul_wrap(w, t); }  // w*t < 32767: exact
    static Vec min(const Vec& a, const Vec& b) { return cv::v_min(a, b); }
    static Mask lt(const Vec& a, const Vec& b) { return a < b; }  // lanes all ones where a < b
    static Mask le(const Vec& a, const Vec& b) { return a <= b; }
    static Vec select(const Mask& m, const Vec& a, const Vec& b) { return cv::v_select(m, a, b); }
    static bool any(const Mask& m) { return cv::v_check_any(m); }
    static void store(Elem* p, const Vec& v) { cv::v_store(p, v); }
};

struct LanesF64 {
    using Vec = cv::v_float64x2;
    using Mask = Vec;
    using Elem = double;
    static constexpr int kLanes = 2;
    static Vec all(double v) { return cv::v_setall_f64(v); }
    static Vec inf() { return cv::v_setall_f64(std::numeric_limits<double>::infinity()); }
    static Vec load(const Elem* p) { return cv::v_load(p); }
    static Vec absdiff(const Vec& a, const Vec& b) { return cv::v_absdiff(a, b); }  // |a - b|, exact as std::abs
    static Vec add(const Vec& a, const Vec& b) { return a + b; }
    static Vec sub(const Vec& a, const Vec& b) { return a - b; }
    static Vec mul(const Vec& w, const Vec& t) {
        Vec p = w * t;
        roundedInPlace(p.val);  // no fused multiply-add with the following addition
        return p;
    }
    static Vec min(const Vec& a, const Vec& b) { return cv::v_min(a, b); }
    static Mask lt(const Vec& a, const Vec& b) { return a < b; }
    static Mask le(const Vec& a, const Vec& b) { return a <= b; }
    static Vec select(const Mask& m, const Vec& a, const Vec& b) { return cv::v_select(m, a, b); }
    static bool any(const Mask& m) { return cv::v_check_any(m); }
    static void store(Elem* p, const Vec& v) { cv::v_store(p, v); }
};

// Two vectors of Lanes side by side: twice the lanes, and two independent
// dependency chains for the CPU to overlap.
template <class Lanes>
struct Twice {
    struct Vec {
        typename Lanes::Vec a, b;
    };
    struct Mask {
        typename Lanes::Mask a, b;
        Mask operator&(const Mask& o) const { return {a & o.a, b & o.b}; }
    };
    using Elem = typename Lanes::Elem;
    static constexpr int kLanes = 2 * Lanes::kLanes;
    static Vec all(double v) { return {Lanes::all(v), Lanes::all(v)}; }
    static Vec inf() { return {Lanes::inf(), Lanes::inf()}; }
    static Vec load(const Elem* p) { return {Lanes::load(p), Lanes::load(p + Lanes::kLanes)}; }
    static Vec absdiff(Vec x, Vec y) { return {Lanes::absdiff(x.a, y.a), Lanes::absdiff(x.b, y.b)}; }
    static Vec add(Vec x, Vec y) { return {Lanes::add(x.a, y.a), Lanes::add(x.b, y.b)}; }
    static Vec sub(Vec x, Vec y) { return {Lanes::sub(x.a, y.a), Lanes::sub(x.b, y.b)}; }
    static Vec mul(Vec x, Vec y) { return {Lanes::mul(x.a, y.a), Lanes::mul(x.b, y.b)}; }
    static Vec min(Vec x, Vec y) { return {Lanes::min(x.a, y.a), Lanes::min(x.b, y.b)}; }
    static Mask lt(Vec x, Vec y) { return {Lanes::lt(x.a, y.a), Lanes::lt(x.b, y.b)}; }
    static Mask le(Vec x, Vec y) { return {Lanes::le(x.a, y.a), Lanes::le(x.b, y.b)}; }
    static Vec select(Mask m, Vec x, Vec y) { return {Lanes::select(m.a, x.a, y.a), Lanes::select(m.b, x.b, y.b)}; }
    static bool any(Mask m) { return Lanes::any(m.a) || Lanes::any(m.b); }
    static void store(Elem* p, Vec v) {
        Lanes::store(p, v.a);
        Lanes::store(p + Lanes::kLanes, v.b);
    }
};

// One row, laid out for the kernel: each channel a plane of Elem, padded by
// `pad` elements on both sides (circular copies under wrap, zeros under clip:
// a lane never reads past its own radius, lanes past the row are discarded).
template <class Lanes>
struct LockstepRow {
    std::vector<typename Lanes::Elem> planes;
    std::vector<int> right;  // right[c]: the plane the right pattern reads for channel c (census: mirrored)
    int W = 0, cn = 1, pad = 0, stride = 0;
    const typename Lanes::Elem* plane(int c) const { return planes.data() + static_cast<size_t>(c) * stride + pad; }
    const typename Lanes::Elem* rightPlane(int c) const { return plane(right[static_cast<size_t>(c)]); }
};

struct LockstepParams {
    double w1, w2, w3, threshold;
    int maxRadius;
    bool wrap;
    // Dl[k], Dr[k] (non-decreasing): step k computes (k, k-j), j <= Dl[k], and
    // (k-j, k), j <= Dr[k]; under none, band and sector all of them are valid
    std::vector<int> Dl, Dr;
    cv::Mat custom;  // a custom mask: which of those cells are valid (custom(l, r) != 0); else empty
    const std::atomic<bool>* stop = nullptr;  // stop.hpp: once requested, blocks end early (results unspecified)
};

// The per-thread state: the two borders, one Vec per d in [-D-1, D+1].
// (Wide vector types need their own alignment: a byte buffer, aligned by hand.)
template <class Lanes>
struct LockstepWork {
    using Vec = typename Lanes::Vec;
    std::vector<unsigned char> bytes;
    Vec* P = nullptr;
    Vec* N = nullptr;
    Vec* J = nullptr;  // J[j]: j in every lane (no broadcast inside the step loop)
    size_t size = 0;
    std::vector<const typename Lanes::Elem*> lefts, rights;  // channel c's planes at x0 (c >= 1)

    void reserve(size_t n) {
        if (n <= size) return;
        bytes.assign(3 * n * sizeof(Vec) + alignof(Vec), 0);
        void* p = bytes.data();
        size_t space = bytes.size();
        P = static_cast<Vec*>(std::align(alignof(Vec), 3 * n * sizeof(Vec), p, space));
        N = P + n;
        J = N + n;
        size = n;
    }
};

// DPS of the pixels x0 .. x0+L-1 of `row` (n[j] the effective radius of lane
// j, 0 for lanes past the row); results into pl, pr, cost (L entries).
// EqualWeights (w1 = w2 = w3 = w, the default): a cell is min(a, b, c) + w t,
// which equals min(a + w t, b + w t, c + w t) exactly (saturation and
// rounding are monotone), with one product and one sum instead of three.
// Custom: p.custom says which cells inside the envelopes are valid.
template <class Lanes, bool EqualWeights, bool Custom>
void lockstepBlock(const LockstepRow<Lanes>& row, const LockstepParams& p, const int* n, int x0,
                   LockstepWork<Lanes>& work, ushort* plOut, ushort* prOut, float* costOut) {
    using Vec = typename Lanes::Vec;
    using Mask = typename Lanes::Mask;
    using Elem = typename Lanes::Elem;
    constexpr int L = Lanes::kLanes;
    const int cn = row.cn;

    int kmax = 0;
    Elem nLane[L];
    for (int j = 0; j < L; ++j) {
        kmax = std::max(kmax, n[j]);
        nLane[j] = static_cast<Elem>(n[j]);
    }
    const int Dmax = std::max(p.Dl[kmax], p.Dr[kmax]) + 1;  // a border reads one past its envelope: +inf there
    const size_t size = static_cast<size_t>(2 * Dmax + 1);
    work.reserve(size);
    const Vec inf = Lanes::inf(), zero = Lanes::all(0);
    for (size_t i = 0; i < size; ++i) work.P[i] = work.N[i] = inf;
    for (int j = 0; j <= Dmax; ++j) work.J[j] = Lanes::all(j);
    const Vec* J = work.J;
    Vec* P = work.P + Dmax;  // P[d], d in [-Dmax, Dmax]; +inf at invalid cells and past the envelopes
    Vec* N = work.N + Dmax;

    const Vec w1 = Lanes::all(p.w1), w2 = Lanes::all(p.w2), w3 = Lanes::all(p.w3);
    const Vec T = Lanes::all(p.threshold);
    const Vec nv = Lanes::load(nLane);

    // t(l, r) of the lanes: sum over channels of |I_c[x - l] - I_right[c][x + r]|
    const Elem* left0 = row.plane(0) + x0;
    const Elem* right0 = row.rightPlane(0) + x0;
    work.lefts.resize(static_cast<size_t>(cn));
    work.rights.resize(static_cast<size_t>(cn));
    for (int c = 1; c < cn; ++c) {
        work.lefts[static_cast<size_t>(c)] = row.plane(c) + x0;
        work.rights[static_cast<size_t>(c)] = row.rightPlane(c) + x0;
    }
    const Elem* const* lefts = work.lefts.data();
    const Elem* const* rights = work.rights.data();
    auto transition = [&](int l, int r) {
        Vec t = Lanes::absdiff(Lanes::load(left0 - l), Lanes::load(right0 + r));
        for (int c = 1; c < cn; ++c)
            t = Lanes::add(t, Lanes::absdiff(Lanes::load(lefts[c] - l), Lanes::load(rights[c] + r)));
        return t;
    };
    // C(0,0) = w3 * t(0,0): 0 unless the right pattern reads other channels (census)
    P[0] = Lanes::mul(w3, transition(0, 0));
    Vec resCost = P[0], resPL = zero, resPR = zero;
    Mask active = Lanes::lt(zero, nv) & Lanes::le(P[0], T);  // n = 0 or C(0,0) > T: the result of step 0
    auto cell = [&](const Vec& a, const Vec& b, const Vec& c, const Vec& t) {
        if constexpr (EqualWeights)
            return Lanes::add(Lanes::min(Lanes::min(a, b), c), Lanes::mul(w1, t));
        else
            return Lanes::min(Lanes::min(Lanes::add(a, Lanes::mul(w1, t)), Lanes::add(b, Lanes::mul(w2, t))),
                              Lanes::add(c, Lanes::mul(w3, t)));
    };

    const Vec one = Lanes::all(1);
    Vec kv = zero;
    // the custom mask's row k and column k (cells (k, r) and (r, k)); true otherwise
    const uchar* mrow = nullptr;
    const uchar* mcol = nullptr;
    const size_t mstep = Custom ? p.custom.step[0] : 0;
    auto validL = [&](int r) { return !Custom || mrow[r] != 0; };          // (k, r)
    auto validR = [&](int l) { return !Custom || mcol[l * mstep] != 0; };  // (l, k)

    for (int k = 1; k <= kmax && Lanes::any(active); ++k) {
        if ((k & 63) == 0 && stopRequested(p.stop)) break;
        kv = Lanes::add(kv, one);
        if constexpr (Custom) {
            mrow = p.custom.ptr<uchar>(k);
            mcol = p.custom.ptr<uchar>(0) + k;
        }
        const int Dl = p.Dl[k], Dr = p.Dr[k];
        // (k, k-j) from the edge in: j = Dl .. 1
        for (int j = Dl; j >= 1; --j)
            N[j] = validL(k - j) ? cell(P[j - 1], N[j + 1], P[j], transition(k, k - j)) : inf;
        // (k-j, k) from the edge in
        for (int j = Dr; j >= 1; --j)
            N[-j] = validR(k - j) ? cell(N[-j - 1], P[1 - j], P[-j], transition(k - j, k)) : inf;
        N[0] = validL(k) ? cell(N[-1], N[1], P[0], transition(k, k)) : inf;

        // the cheapest border cell; ties to the first of (k,k), (k,k-1), (k-1,k), (k,k-2), ...
        // (invalid cells, and those past an envelope, hold +inf and never win)
        Vec best = N[0], bpl = kv, bpr = kv;
        for (int j = 1, D = std::max(Dl, Dr); j <= D; ++j) {
            const Vec kj = Lanes::sub(kv, J[j]);
            const Mask a = Lanes::lt(N[j], best);
            best = Lanes::select(a, N[j], best);
            bpl = Lanes::select(a, kv, bpl);
            bpr = Lanes::select(a, kj, bpr);
            const Mask b = Lanes::lt(N[-j], best);
            best = Lanes::select(b, N[-j], best);
            bpl = Lanes::select(b, kj, bpl);
            bpr = Lanes::select(b, kv, bpr);
        }
        const Mask take = active & Lanes::lt(best, inf);  // unreachable: the result of step k-1 stands
        resCost = Lanes::select(take, best, resCost);
        resPL = Lanes::select(take, bpl, resPL);
        resPR = Lanes::select(take, bpr, resPR);
        // stop: nothing reachable, Pe > T (the failing step's cell stands), or k = n
        active = take & Lanes::le(best, T) & Lanes::lt(kv, nv);
        std::swap(P, N);
    }

    Elem c[L], a[L], b[L];
    Lanes::store(c, resCost);
    Lanes::store(a, resPL);
    Lanes::store(b, resPR);
    for (int j = 0; j < L; ++j) {
        plOut[j] = static_cast<ushort>(a[j]);
        prOut[j] = static_cast<ushort>(b[j]);
        costOut[j] = static_cast<float>(c[j]);
    }
}

// The band kernel: the band mask |l - r| <= B for a small B (1..kBandKernelMax),
// no custom mask. From step B on the border is exactly the 2B+1 cells d = -B..B
// (lockstepBlock's Dl = Dr = min(B, k)), so P and N are fixed-size local arrays,
// every index a constant of the fully unrolled code, which the compiler keeps
// in registers instead of storing and reloading each cell through memory (as
// far as they go: AVX2's 16, for two vectors side by side, hold part of them,
// the rest is spilled; docs/choices.md "Small bands"). The
// steps k < B (the border still growing, D_k = k) run the same code: a cell
// |d| > k there has all three predecessors past the previous border's
// envelope, +inf, so it is +inf itself (saturating: kCost16Limit + w t =
// kCost16Limit), as lockstepBlock leaves it. The arithmetic is
// lockstepBlock's, operation for operation, so the results are the same bit
// for bit; a term that lockstepBlock adds as +inf (the cell past the band of a
// border, never written there) is left out: min(x, +inf) = x and +inf + w t =
// +inf in both modes (saturating at kCost16Limit, or IEEE).
// OneChannel: the pattern values kept in a sliding window of registers (step
// k needs L_k .. L_{k-B} and R_k .. R_{k-B}, two of them new); otherwise
// loaded per cell, every channel.
// Every live lane takes its step: under the band mask the diagonal successor
// of the best cell of step k-1 (cost <= T) is valid, so the step-k minimum is
// <= T + max(w) t_max, below kCost16Limit in the 16-bit mode (chooseKernel)
// and finite in the double one: lockstepBlock's `take` is `active` here.
// symmetry_impl.hpp (rangeOf) runs it in the 16-bit mode only, for bands 1 and
// 2 (the default), equal weights and one channel (each instantiation is a
// large flattened function, and a sanitizer build's compile time grew with
// them: 7 minutes a file for bands 1..4 with both weight and channel kinds);
// the template takes unequal weights and several channels too, not
// instantiated. Every other case keeps lockstepBlock.
constexpr int kBandKernelMax = 2;

template <int... I, class F>
inline void unrolledImpl(std::integer_sequence<int, I...>, F&& f) {
    (f(std::integral_constant<int, I>{}), ...);
}
// f(0), f(1), .., f(N-1), each index a compile-time constant.
template <int N, class F>
inline void unrolled(F&& f) {
    unrolledImpl(std::make_integer_sequence<int, N>{}, f);
}

template <class Lanes, int B, bool EqualWeights, bool OneChannel>
void lockstepBandBlock(const LockstepRow<Lanes>& row, const LockstepParams& p, const int* n, int x0,
                       LockstepWork<Lanes>& work, ushort* plOut, ushort* prOut, float* costOut) {
    static_assert(B >= 1 && B <= kBandKernelMax, "a small band");
    using Vec = typename Lanes::Vec;
    using Mask = typename Lanes::Mask;
    using Elem = typename Lanes::Elem;
    constexpr int L = Lanes::kLanes;
    const int cn = row.cn;

    int kmax = 0;
    Elem nLane[L];
    for (int j = 0; j < L; ++j) {
        kmax = std::max(kmax, n[j]);
        nLane[j] = static_cast<Elem>(n[j]);
    }
    const Vec inf = Lanes::inf(), zero = Lanes::all(0), one = Lanes::all(1);
    const Vec w1 = Lanes::all(p.w1), w2 = Lanes::all(p.w2), w3 = Lanes::all(p.w3);
    const Vec T = Lanes::all(p.threshold);
    const Vec nv = Lanes::load(nLane);
    Vec J[B + 1];  // J[j]: j in every lane
    unrolled<B + 1>([&](auto j) { J[j] = Lanes::all(j); });

    const Elem* left0 = row.plane(0) + x0;
    const Elem* right0 = row.rightPlane(0) + x0;
    work.lefts.resize(static_cast<size_t>(cn));
    work.rights.resize(static_cast<size_t>(cn));
    for (int c = 1; c < cn; ++c) {
        work.lefts[static_cast<size_t>(c)] = row.plane(c) + x0;
        work.rights[static_cast<size_t>(c)] = row.rightPlane(c) + x0;
    }
    const Elem* const* lefts = work.lefts.data();
    const Elem* const* rights = work.rights.data();
    auto transition = [&](int l, int r) {
        Vec t = Lanes::absdiff(Lanes::load(left0 - l), Lanes::load(right0 + r));
        for (int c = 1; c < cn; ++c)
            t = Lanes::add(t, Lanes::absdiff(Lanes::load(lefts[c] - l), Lanes::load(rights[c] + r)));
        return t;
    };
    auto cell = [&](const Vec& a, const Vec& b, const Vec& c, const Vec& t) {  // lockstepBlock's
        if constexpr (EqualWeights)
            return Lanes::add(Lanes::min(Lanes::min(a, b), c), Lanes::mul(w1, t));
        else
            return Lanes::min(Lanes::min(Lanes::add(a, Lanes::mul(w1, t)), Lanes::add(b, Lanes::mul(w2, t))),
                              Lanes::add(c, Lanes::mul(w3, t)));
    };
    // the cells at the band's edge, whose neighbour of the same border is past it (+inf)
    auto edgeL = [&](const Vec& a, const Vec& c, const Vec& t) {  // (k, k-B): from (k-1, k-B), (k-1, k-B-1)
        if constexpr (EqualWeights) return Lanes::add(Lanes::min(a, c), Lanes::mul(w1, t));
        else return Lanes::min(Lanes::add(a, Lanes::mul(w1, t)), Lanes::add(c, Lanes::mul(w3, t)));
    };
    auto edgeR = [&](const Vec& b, const Vec& c, const Vec& t) {  // (k-B, k): from (k-B, k-1), (k-B-1, k-1)
        if constexpr (EqualWeights) return Lanes::add(Lanes::min(b, c), Lanes::mul(w1, t));
        else return Lanes::min(Lanes::add(b, Lanes::mul(w2, t)), Lanes::add(c, Lanes::mul(w3, t)));
    };

    // P[B + d]: the previous border's cell d = l - r, N the current one
    Vec P[2 * B + 1], N[2 * B + 1];
    unrolled<2 * B + 1>([&](auto i) { P[i] = N[i] = inf; });
    P[B] = Lanes::mul(w3, transition(0, 0));
    Vec resCost = P[B], resPL = zero, resPR = zero;
    Mask active = Lanes::lt(zero, nv) & Lanes::le(P[B], T);
    Vec kv = zero;
    // OneChannel: Lw[i] = L_{k-i}, Rw[i] = R_{k-i} at step k (before step B some
    // are the pixels past the pattern's start, read only for cells that are +inf)
    Vec Lw[B + 1], Rw[B + 1];
    if constexpr (OneChannel)
        unrolled<B + 1>([&](auto i) {
            Lw[i] = Lanes::load(left0 + static_cast<int>(i));
            Rw[i] = Lanes::load(right0 - static_cast<int>(i));
        });

    for (int k = 1; k <= kmax && Lanes::any(active); ++k) {
        if ((k & 63) == 0 && stopRequested(p.stop)) break;
        kv = Lanes::add(kv, one);
        if constexpr (OneChannel) {
            unrolled<B>([&](auto i) {  // i = 0..B-1: slot B-i from B-i-1
                Lw[B - i] = Lw[B - i - 1];
                Rw[B - i] = Rw[B - i - 1];
            });
            Lw[0] = Lanes::load(left0 - k);
            Rw[0] = Lanes::load(right0 + k);
        }
        auto t = [&](auto a, auto b) {  // t(k - a, k - b)
            if constexpr (OneChannel) return Lanes::absdiff(Lw[a], Rw[b]);
            else return transition(k - a, k - b);
        };
        // (k, k-j) from the edge in: j = B .. 1
        unrolled<B>([&](auto i) {
            constexpr int j = B - i;
            constexpr std::integral_constant<int, 0> z{};
            if constexpr (j == B) N[B + j] = edgeL(P[B + j - 1], P[B + j], t(z, std::integral_constant<int, j>{}));
            else N[B + j] = cell(P[B + j - 1], N[B + j + 1], P[B + j], t(z, std::integral_constant<int, j>{}));
        });
        // (k-j, k) from the edge in
        unrolled<B>([&](auto i) {
            constexpr int j = B - i;
            constexpr std::integral_constant<int, 0> z{};
            if constexpr (j == B) N[B - j] = edgeR(P[B + 1 - j], P[B - j], t(std::integral_constant<int, j>{}, z));
            else N[B - j] = cell(N[B - j - 1], P[B + 1 - j], P[B - j], t(std::integral_constant<int, j>{}, z));
        });
        constexpr std::integral_constant<int, 0> z{};
        N[B] = cell(N[B - 1], N[B + 1], P[B], t(z, z));

        // the cheapest border cell; ties to the first of (k,k), (k,k-1), (k-1,k), (k,k-2), ...
        Vec best = N[B], bpl = kv, bpr = kv;
        unrolled<B>([&](auto i) {
            constexpr int j = i + 1;
            const Vec kj = Lanes::sub(kv, J[j]);
            const Mask a = Lanes::lt(N[B + j], best);
            best = Lanes::select(a, N[B + j], best);
            bpl = Lanes::select(a, kv, bpl);
            bpr = Lanes::select(a, kj, bpr);
            const Mask b = Lanes::lt(N[B - j], best);
            best = Lanes::select(b, N[B - j], best);
            bpl = Lanes::select(b, kj, bpl);
            bpr = Lanes::select(b, kv, bpr);
        });
        resCost = Lanes::select(active, best, resCost);
        resPL = Lanes::select(active, bpl, resPL);
        resPR = Lanes::select(active, bpr, resPR);
        active = active & Lanes::le(best, T) & Lanes::lt(kv, nv);
        unrolled<2 * B + 1>([&](auto i) { P[i] = N[i]; });
    }

    Elem c[L], a[L], b[L];
    Lanes::store(c, resCost);
    Lanes::store(a, resPL);
    Lanes::store(b, resPR);
    for (int j = 0; j < L; ++j) {
        plOut[j] = static_cast<ushort>(a[j]);
        prOut[j] = static_cast<ushort>(b[j]);
        costOut[j] = static_cast<float>(c[j]);
    }
}

#endif  // DPSYM_HAVE_LOCKSTEP

}  // namespace detail
}  // namespace dpsym

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#endif
