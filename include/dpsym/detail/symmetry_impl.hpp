// Implementation of symmetry.hpp: the search-space mask, the row driver of
// the DPS kernel (detail/dps_kernel.hpp) and the cv::Algorithm.
// Included at the end of symmetry.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_SYMMETRY_IMPL_HPP
#define DPSYM_DETAIL_SYMMETRY_IMPL_HPP

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "../symmetry.hpp"
#include "costs_impl.hpp"
#include "dps_kernel.hpp"
#include "dps_lanes_wide.hpp"
#include "dps_lockstep.hpp"
#include "errors.hpp"
#include "../stop.hpp"

namespace dpsym {

namespace detail {

// The mask of the parameters, evaluated cell by cell.
inline CellMask cellMask(const SymmetryParams& p) {
    CellMask m;
    m.kind = p.mask == MaskType::None ? CellMask::None
             : p.mask == MaskType::Band ? CellMask::Band
             : p.mask == MaskType::Sector ? CellMask::Sector
                                         : CellMask::Custom;
    m.band = p.band;
    m.sector = p.sector;
    m.custom = p.customMask;
    return m;
}

// w + 0.0: a weight of -0 (valid: >= 0) is +0 in every kernel, else costs of
// -0 on one kernel and +0 on another (found by fuzz_symmetry).
inline double weight(double w) { return w + 0.0; }

// The largest effective radius any pixel of a row of width W can have.
inline int maxEffectiveRadius(const SymmetryParams& p, int W) {
    return p.border == Border::Wrap ? std::min(p.maxRadius, W / 2)
                                    : std::min(p.maxRadius, (W - 1) / 2);
}

// n = min(R, x, W-1-x) for clip, min(R, floor(W/2)) for wrap.
inline int effectiveRadius(const SymmetryParams& p, int x, int W) {
    return p.border == Border::Wrap ? std::min(p.maxRadius, W / 2)
                                    : std::min({p.maxRadius, x, W - 1 - x});
}

// Which kernel runs: the numeric mode (scalar reference, lockstep on 16-bit
// or double lanes) and the lane width. DPSYM_KERNEL in the environment:
// "scalar" (the reference), "simd128", "avx2" or "avx512" (that width, an
// error where the CPU or build has none), "auto" or unset (the widest there
// is, AVX-512 only by name for now).
enum class Kernel { Scalar, LockstepDouble, Lockstep16 };
enum class Simd { Scalar, V128, Avx2, Avx512 };

inline const char* simdName(Simd s) {
    switch (s) {
        case Simd::Scalar: return "scalar";
        case Simd::V128: return "simd128";
        case Simd::Avx2: return "avx2";
        case Simd::Avx512: return "avx512";
    }
    return "?";
}

inline bool simdAvailable(Simd s) {
    switch (s) {
        case Simd::Scalar: return true;
        case Simd::V128: return DPSYM_HAVE_LOCKSTEP;
#if DPSYM_HAVE_WIDE_LANES
        case Simd::Avx2: return __builtin_cpu_supports("avx2");
        case Simd::Avx512: return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw");
#endif
        default: return false;
    }
}

// The widths this program can run here, narrowest first.
inline std::vector<Simd> availableSimd() {
    std::vector<Simd> out;
    for (Simd s : {Simd::Scalar, Simd::V128, Simd::Avx2, Simd::Avx512})
        if (simdAvailable(s)) out.push_back(s);
    return out;
}

inline std::string availableKernelList() {
    std::string a;
    for (Simd s : availableSimd()) a += std::string(a.empty() ? "" : ", ") + simdName(s);
    return a;
}

inline Simd simdLevel() {
    const char* e = std::getenv("DPSYM_KERNEL");
    const std::string want = e ? e : "";
    if (want.empty() || want == "auto") {
        // AVX-512 is built and tested where a CPU has it, but has not yet run
        // on one of ours: until it has, "auto" stops at AVX2 (opt in by name)
        for (Simd s : {Simd::Avx2, Simd::V128})
            if (simdAvailable(s)) return s;
        return Simd::Scalar;
    }
    for (Simd s : {Simd::Scalar, Simd::V128, Simd::Avx2, Simd::Avx512}) {
        if (want != simdName(s)) continue;
        if (!simdAvailable(s))
            DPSYM_FAIL(cv::Error::StsBadArg, "DPSYM_KERNEL=%s: not available on this CPU or build (available: %s)",
                       e, availableKernelList().c_str());
        return s;
    }
    DPSYM_FAIL(cv::Error::StsBadArg,
               "DPSYM_KERNEL must be 'scalar' or 'auto' (or unset), or a lane width: 'simd128', 'avx2', "
               "'avx512'; got '%s'", e);
}

// Condition (a) of the 16-bit mode (dps_lockstep.hpp) for a custom mask M:
// every valid cell (l, r) of B_k, k = max(l, r) < n, has a valid successor in
// B_{k+1}: (l+1, r+1), or (k+1, r) when l = k, or (l, k+1) when r = k.
inline bool everyCellHasASuccessor(const cv::Mat& M, int n) {
    for (int l = 0; l < n; ++l) {
        const uchar* row = M.ptr<uchar>(l);
        const uchar* next = M.ptr<uchar>(l + 1);
        for (int r = 0; r < n; ++r) {
            if (!row[r] && (l || r)) continue;  // invalid ((0,0) is always valid)
            const int k = std::max(l, r);
            if (!next[r + 1] && !(l == k && next[r]) && !(r == k && row[r + 1])) return false;
        }
    }
    return true;
}

// The numeric mode for `simd` (simdLevel(): read once per call) on the cost
// image (depth, cn channels; docs/costs.md); nmax is the largest effective
// radius of the image's pixels. t_max, the largest transition, is 255 cn for
// 8-bit pixels and cn for census bits; under census t(0,0) need not be 0, so
// a path to B_n has 2n + 1 terms instead of 2n.
inline Kernel chooseKernel(const SymmetryParams& p, int depth, int cn, Simd simd, int nmax) {
    if (simd == Simd::Scalar) return Kernel::Scalar;
    const bool census = p.cost == MatchingCost::Census;
    const double wmax = std::max({p.w1, p.w2, p.w3}), tmax = (census ? 1.0 : 255.0) * cn;
    const bool integral = p.w1 == std::floor(p.w1) && p.w2 == std::floor(p.w2) && p.w3 == std::floor(p.w3);
    if (depth != CV_8U || !integral || !(p.threshold + wmax * tmax < kCost16Limit)) return Kernel::LockstepDouble;
    // none, band, sector: the diagonal successor is always valid (condition (a))
    if (p.mask != MaskType::Custom) return Kernel::Lockstep16;
    // custom: (b), no cell can saturate; else (a), checked on the mask
    if ((2.0 * nmax + (census ? 1 : 0)) * wmax * tmax < kCost16Limit || everyCellHasASuccessor(p.customMask, nmax))
        return Kernel::Lockstep16;
    return Kernel::LockstepDouble;
}
inline Kernel chooseKernel(const SymmetryParams& p, int depth, int cn, int nmax) {
    return chooseKernel(p, depth, cn, simdLevel(), nmax);
}
// depth and cn of the input image (the cost image's follow from them).
inline Kernel chooseKernel(const SymmetryParams& p, int depth, int cn) {
    const int costDepth = p.cost == MatchingCost::Absolute ? depth : CV_8U;
    return chooseKernel(p, costDepth, costChannels(p, cn), p.maxRadius);
}

// The envelopes of the lockstep kernel, k = 0..n (dps_lockstep.hpp): Dl[k]
// the farthest j with (k', k'-j) valid at some step k' <= k, Dr[k] the same
// for (k'-j, k'). Under none, band and sector the valid cells of step k are
// exactly |l - r| <= D[k] (the predicate of CellMask::valid): Dl = Dr = D.
inline void stepEnvelopes(const CellMask& m, int n, std::vector<int>& Dl, std::vector<int>& Dr) {
    Dl.assign(static_cast<size_t>(n) + 1, 0);
    Dr.assign(Dl.size(), 0);
    for (int k = 1; k <= n; ++k) {
        int l = 0, r = 0;
        if (m.kind == CellMask::Custom) {
            for (int j = k; j > 0 && !l; --j) l = m.valid(k, k - j) ? j : 0;
            for (int j = k; j > 0 && !r; --j) r = m.valid(k - j, k) ? j : 0;
        } else {
            l = m.kind == CellMask::Band ? std::min(m.band, k) : k;
            while (l > 0 && !m.valid(k, k - l)) --l;  // sector: the largest d <= s*k
            r = l;
        }
        Dl[k] = std::max(l, Dl[k - 1]);  // envelopes: s*k grows with k anyway
        Dr[k] = std::max(r, Dr[k - 1]);
    }
}

// What every row of one image shares: the cost image, its right-side
// channel permutation and, under end_at_saturation, each pixel's radius.
struct CostRows {
    cv::Mat image;
    std::vector<int> right;
    cv::Mat radius;  // CV_32SC1, or empty: effectiveRadius
    bool identity = true;
    int n(const SymmetryParams& p, int y, int x) const {
        return radius.empty() ? effectiveRadius(p, x, image.cols) : radius.at<int>(y, x);
    }
};

inline void scalarRows(const CostRows& cr, const SymmetryParams& p, const std::atomic<bool>* stop, cv::Mat& PL,
                       cv::Mat& PR, cv::Mat& cost) {
    const cv::Mat& src = cr.image;
    const int W = src.cols, cn = src.channels();
    const CellMask mask = cellMask(p);
    const DpsWeights weights{weight(p.w1), weight(p.w2), weight(p.w3), p.threshold};

    cv::parallel_for_(cv::Range(0, src.rows), [&](const cv::Range& rows) {
        DpsSolver solver(weights, mask, stop);
        cv::Mat row;  // the current row as doubles
        std::vector<double> L, R;
        for (int y = rows.start; y < rows.end; ++y) {
            src.row(y).convertTo(row, CV_64F);
            const double* I = row.ptr<double>();
            for (int x = 0; x < W && !stopRequested(stop); ++x) {
                const int n = cr.n(p, y, x);
                L.resize(static_cast<size_t>(n + 1) * cn);
                R.resize(L.size());
                // L_i = I[x - i], R_i = I[x + i]; modulo W under wrap.
                for (int i = 0; i <= n; ++i) {
                    const int xl = ((x - i) % W + W) % W, xr = (x + i) % W;
                    std::copy_n(I + xl * cn, cn, &L[static_cast<size_t>(i) * cn]);
                    if (cr.identity) std::copy_n(I + xr * cn, cn, &R[static_cast<size_t>(i) * cn]);
                    else  // right channel c reads channel right[c] (census: the mirrored bit)
                        for (int c = 0; c < cn; ++c)
                            R[static_cast<size_t>(i * cn + c)] = I[xr * cn + cr.right[static_cast<size_t>(c)]];
                }
                const DpsPixel px = solver.solve(L.data(), R.data(), cn, n);
                PL.at<ushort>(y, x) = static_cast<ushort>(px.pl);
                PR.at<ushort>(y, x) = static_cast<ushort>(px.pr);
                cost.at<float>(y, x) = static_cast<float>(px.cost);
            }
        }
    });
}

#if DPSYM_HAVE_LOCKSTEP
// Row y of src into the kernel's padded planes.
template <class Lanes, class Src>
void fillLockstepPlanes(const Src* line, int W, int cn, bool wrap, LockstepRow<Lanes>& row) {
    using Elem = typename Lanes::Elem;
    for (int c = 0; c < cn; ++c) {
        Elem* out = row.planes.data() + static_cast<size_t>(c) * row.stride;
        Elem* mid = out + row.pad;
        for (int x = 0; x < W; ++x) mid[x] = static_cast<Elem>(line[x * cn + c]);
        // the pads: the row continued circularly under wrap, zeros under clip
        const int right = row.stride - row.pad - W;
        for (int i = 1; i <= row.pad; ++i) mid[-i] = wrap ? mid[((-i) % W + W) % W] : Elem(0);
        for (int i = 0; i < right; ++i) mid[W + i] = wrap ? mid[i % W] : Elem(0);
    }
}

// Row y of src into the kernel's padded planes.
template <class Lanes>
void fillLockstepRow(const cv::Mat& src, int y, bool wrap, LockstepRow<Lanes>& row) {
    const int W = src.cols, cn = src.channels();
    switch (src.depth()) {
        case CV_8U: return fillLockstepPlanes(src.ptr<uchar>(y), W, cn, wrap, row);
        case CV_16U: return fillLockstepPlanes(src.ptr<ushort>(y), W, cn, wrap, row);
        default: return fillLockstepPlanes(src.ptr<float>(y), W, cn, wrap, row);
    }
}

// What every row of one image shares.
struct LockstepJob {
    const CostRows& cr;
    const cv::Mat& src;
    const SymmetryParams& p;
    LockstepParams lp;
    int nmax;
    std::vector<int> n;  // the effective radius of each column (every row's, unless cr.radius is set)
    cv::Mat &PL, &PR, &cost;
};

// Rows y0 .. y1-1 on lanes of one kind, with one block kernel: Band = 0,
// lockstepBlock<Lanes, Equal, Custom>; Band = B >= 1, the band kernel
// lockstepBandBlock<Lanes, B, Equal, OneChannel>. Each combination is its own
// function (the wide ones flattened on their own: one kernel per function
// keeps each compiled, and register-allocated, as the only thing there).
template <class Lanes, int Band, bool Equal, bool Custom, bool OneChannel>
void lockstepRange(const LockstepJob& job, int y0, int y1) {
    constexpr int L = Lanes::kLanes;
    const int W = job.src.cols, cn = job.src.channels();
    const int blocks = (W + L - 1) / L;
    LockstepRow<Lanes> row;
    row.W = W;
    row.cn = cn;
    row.pad = std::max(job.nmax, 0) + L;
    row.stride = blocks * L + 2 * row.pad;
    row.planes.resize(static_cast<size_t>(row.stride) * cn);
    row.right = job.cr.right;
    LockstepWork<Lanes> work;
    const bool perRow = !job.cr.radius.empty();  // saturation cuts the radii pixel by pixel
    ushort pl[L], pr[L];
    float c[L];
    int n[L];
    for (int y = y0; y < y1; ++y) {
        fillLockstepRow(job.src, y, job.lp.wrap, row);
        for (int b = 0; b < blocks && !stopRequested(job.lp.stop); ++b) {
            const int x0 = b * L;
            for (int j = 0; j < L; ++j) n[j] = x0 + j < W ? (perRow ? job.cr.n(job.p, y, x0 + j) : job.n[x0 + j]) : 0;
            if constexpr (Band == 0) lockstepBlock<Lanes, Equal, Custom>(row, job.lp, n, x0, work, pl, pr, c);
            else lockstepBandBlock<Lanes, Band, Equal, OneChannel>(row, job.lp, n, x0, work, pl, pr, c);
            const int m = std::min(L, W - x0);
            std::copy_n(pl, m, job.PL.ptr<ushort>(y) + x0);
            std::copy_n(pr, m, job.PR.ptr<ushort>(y) + x0);
            std::copy_n(c, m, job.cost.ptr<float>(y) + x0);
        }
    }
}

// The lockstepRange functions of one lane type: run<Band, Equal, Custom, OneChannel>.
struct Range128I16 {
    static constexpr bool kBand = true;  // the band kernel runs on these lanes
    template <int B, bool E, bool C, bool O>
    static void run(const LockstepJob& j, int a, int b) {
        lockstepRange<Twice<LanesI16>, B, E, C, O>(j, a, b);
    }
};
struct Range128F64 {
    static constexpr bool kBand = false;  // the band kernel is for the 16-bit mode
    template <int B, bool E, bool C, bool O>
    static void run(const LockstepJob& j, int a, int b) {
        lockstepRange<Twice<LanesF64>, B, E, C, O>(j, a, b);
    }
};
#if DPSYM_HAVE_WIDE_LANES
// The same compiled for AVX2 / AVX-512BW: flatten inlines the whole kernel
// here, so only these functions use those instructions (dps_lanes_wide.hpp).
struct RangeAvx2I16 {
    static constexpr bool kBand = true;  // the band kernel runs on these lanes
    template <int B, bool E, bool C, bool O>
    __attribute__((target("avx2"), flatten)) static void run(const LockstepJob& j, int a, int b) {
        lockstepRange<Twice<WideI16<32>>, B, E, C, O>(j, a, b);
    }
};
struct RangeAvx2F64 {
    static constexpr bool kBand = false;  // the band kernel is for the 16-bit mode
    template <int B, bool E, bool C, bool O>
    __attribute__((target("avx2"), flatten)) static void run(const LockstepJob& j, int a, int b) {
        lockstepRange<Twice<WideF64<32>>, B, E, C, O>(j, a, b);
    }
};
struct RangeAvx512I16 {
    // not the band kernel: GCC 12 compiles it for these lanes into code 3x slower than
    // lockstepBlock's (docs/choices.md "Small bands")
    static constexpr bool kBand = false;
    template <int B, bool E, bool C, bool O>
    __attribute__((target("avx512f,avx512bw"), flatten)) static void run(const LockstepJob& j, int a, int b) {
        lockstepRange<Twice<WideI16<64>>, B, E, C, O>(j, a, b);
    }
};
struct RangeAvx512F64 {
    static constexpr bool kBand = false;  // the band kernel is for the 16-bit mode
    template <int B, bool E, bool C, bool O>
    __attribute__((target("avx512f,avx512bw"), flatten)) static void run(const LockstepJob& j, int a, int b) {
        lockstepRange<Twice<WideF64<64>>, B, E, C, O>(j, a, b);
    }
};
#endif

using LockstepRangeFn = void (*)(const LockstepJob&, int, int);

// The general kernel of R's lanes.
template <class R>
LockstepRangeFn generalRange(bool equal, bool custom) {
    if (custom) return equal ? R::template run<0, true, true, false> : R::template run<0, false, true, false>;
    return equal ? R::template run<0, true, false, false> : R::template run<0, false, false, false>;
}

// The band kernel of R's lanes for band B.. kBandKernelMax (band is one of them), equal weights, one
// channel (each instantiation is a large flattened function: a sanitizer build took 7 minutes a file with
// the 16 of bands 1..4, both weight kinds and both channel kinds per lane type)
template <class R, int B = 1>
LockstepRangeFn bandRange(int band) {
    if constexpr (B < kBandKernelMax)
        if (band != B) return bandRange<R, B + 1>(band);
    return R::template run<B, true, false, true>;
}

// The band kernel (16-bit lanes, R::kBand) where the band mask's band is 1..kBandKernelMax, else the
// general one.
template <class R>
LockstepRangeFn rangeOf(const LockstepJob& job) {
    const bool equal = job.lp.w1 == job.lp.w2 && job.lp.w2 == job.lp.w3;
    const bool custom = !job.lp.custom.empty();
    if constexpr (R::kBand) {
        if (job.p.mask == MaskType::Band && !custom && equal && job.src.channels() == 1 && job.p.band >= 1 &&
            job.p.band <= kBandKernelMax)
            return bandRange<R>(job.p.band);
    }
    return generalRange<R>(equal, custom);
}

inline LockstepRangeFn lockstepFunction(Kernel k, Simd s, const LockstepJob& job) {
    const bool i16 = k == Kernel::Lockstep16;
#if DPSYM_HAVE_WIDE_LANES
    if (s == Simd::Avx512) return i16 ? rangeOf<RangeAvx512I16>(job) : rangeOf<RangeAvx512F64>(job);
    if (s == Simd::Avx2) return i16 ? rangeOf<RangeAvx2I16>(job) : rangeOf<RangeAvx2F64>(job);
#endif
    (void)s;
    return i16 ? rangeOf<Range128I16>(job) : rangeOf<Range128F64>(job);
}

inline void lockstepRows(const CostRows& cr, const SymmetryParams& p, Kernel k, Simd simd,
                         const std::atomic<bool>* stop, cv::Mat& PL, cv::Mat& PR, cv::Mat& cost) {
    const cv::Mat& src = cr.image;
    const int nmax = std::max(maxEffectiveRadius(p, src.cols), 0);
    LockstepParams lp{weight(p.w1), weight(p.w2), weight(p.w3), p.threshold, p.maxRadius, p.border == Border::Wrap,
                      {}, {}, {}, stop};
    stepEnvelopes(cellMask(p), nmax, lp.Dl, lp.Dr);
    if (p.mask == MaskType::Custom) lp.custom = p.customMask;  // shared, read only
    std::vector<int> n(static_cast<size_t>(src.cols));  // the radii of a row, unless saturation cuts them per pixel
    for (int x = 0; x < src.cols; ++x) n[x] = effectiveRadius(p, x, src.cols);
    LockstepJob job{cr, src, p, std::move(lp), nmax, std::move(n), PL, PR, cost};
    const LockstepRangeFn run = lockstepFunction(k, simd, job);
    cv::parallel_for_(cv::Range(0, src.rows), [&](const cv::Range& rows) { run(job, rows.start, rows.end); });
}
#endif

// The cost image of `rows` (patterns along rows) and what goes with it.
inline CostRows costRows(const cv::Mat& rows, const SymmetryParams& p) {
    CostRows cr;
    cr.image = costImageOfRows(rows, p);
    cr.right = rightChannels(p, rows.channels());
    cr.identity = p.cost != MatchingCost::Census;
    cr.radius = saturationRadius(rows, p);
    return cr;
}

// DPS of every pixel of `src` (patterns along rows), rows in parallel.
// src is validated; the outputs are allocated by the caller. Throws Stopped
// when this thread's StopScope (stop.hpp) is asked to stop, before or during.
inline void symmetryRows(const cv::Mat& src, const SymmetryParams& p, cv::Mat& PL, cv::Mat& PR,
                         cv::Mat& cost) {
    const std::atomic<bool>* stop = currentStop();  // the worker threads get it from here
    throwIfStopped(stop, "dpsym::computeSymmetry");
    const CostRows cr = costRows(src, p);
    const Simd simd = simdLevel();
    const Kernel k = chooseKernel(p, cr.image.depth(), cr.image.channels(), simd,
                                  std::max(maxEffectiveRadius(p, src.cols), 0));
    bool done = false;
#if DPSYM_HAVE_LOCKSTEP
    if (k != Kernel::Scalar) {
        lockstepRows(cr, p, k, simd, stop, PL, PR, cost);
        done = true;
    }
#endif
    if (!done) scalarRows(cr, p, stop, PL, PR, cost);
    throwIfStopped(stop, "dpsym::computeSymmetry");
}

}  // namespace detail

inline std::vector<std::string> availableKernels() {
    std::vector<std::string> out;
    for (detail::Simd s : detail::availableSimd()) out.push_back(detail::simdName(s));
    return out;
}

inline void computeCostImage(cv::InputArray src, cv::OutputArray dst, const SymmetryParams& params) {
    const cv::Mat img = src.getMat();
    detail::checkImage(img, "src");
    params.validate();
    // computed on the pattern image (patterns along its rows), as computeSymmetry does
    const bool transposed = params.orientation == Orientation::Horizontal;
    cv::Mat rows;
    if (transposed) cv::transpose(img, rows);
    else rows = img;
    const cv::Mat q = detail::costImageOfRows(rows, params);
    if (transposed) {
        cv::Mat t;
        if (q.channels() <= 4) {
            cv::transpose(q, t);
        } else {  // cv::transpose takes at most 4 channels of bytes: transpose pixels as a 2-D array of bytes
            t.create(q.cols, q.rows, q.type());
            const size_t px = q.elemSize();
            for (int y = 0; y < q.rows; ++y)
                for (int x = 0; x < q.cols; ++x) std::memcpy(t.ptr(x, y), q.ptr(y, x), px);
        }
        t.copyTo(dst);
    } else if (q.data == img.data) {
        img.copyTo(dst);
    } else {
        q.copyTo(dst);
    }
}

inline void computeSymmetry(cv::InputArray src, cv::OutputArray S, const SymmetryParams& params, cv::OutputArray PL,
                            cv::OutputArray PR, cv::OutputArray cost) {
    const cv::Mat img = src.getMat();
    detail::checkImage(img, "src");
    params.validate();
    {  // costs that could overflow are refused (detail::checkCostBound)
        const int n = std::max(detail::maxEffectiveRadius(params, params.orientation == Orientation::Horizontal
                                                                      ? img.rows : img.cols), 0);
        const double wmax = std::max({params.w1, params.w2, params.w3});
        double range = img.depth() == CV_8U ? 255.0 : img.depth() == CV_16U ? 65535.0 : 2.0 * FLT_MAX;
        if (img.depth() == CV_32F && !((2.0 * n + 1.0) * wmax * range * img.channels() < DBL_MAX)) {
            double lo, hi;  // the image's own range, only when the type's could overflow
            cv::minMaxLoc(img.reshape(1), &lo, &hi);
            range = hi - lo;
        }
        detail::checkCostBound(wmax, range, img.channels(), n);
    }

    // Horizontal axes are vertical axes of the transposed image.
    const bool transposed = params.orientation == Orientation::Horizontal;
    cv::Mat rows;  // a fresh Mat: transposing into one sharing img's data would overwrite src
    if (transposed) cv::transpose(img, rows);
    else rows = img;

    // Untransposed, the kernel writes straight into the caller's outputs,
    // except into one that shares memory with src (not relying on the kernels
    // reading each row before they write its results).
    const uchar* srcBegin = img.datastart;
    const uchar* srcEnd = img.dataend;
    auto target = [&](cv::OutputArray out, int type) {
        if (transposed || !out.needed() || out.kind() != cv::_InputArray::MAT) return cv::Mat(rows.size(), type);
        out.create(img.size(), type);
        cv::Mat m = out.getMat();
        const bool shared = m.datastart < srcEnd && srcBegin < m.dataend;
        return shared ? cv::Mat(rows.size(), type) : m;
    };
    cv::Mat pl = target(PL, CV_16UC1), pr = target(PR, CV_16UC1), c = target(cost, CV_32FC1);
    detail::symmetryRows(rows, params, pl, pr, c);

    auto emit = [&](const cv::Mat& m, cv::OutputArray out) {
        if (!out.needed()) return;
        if (transposed) {
            out.create(img.size(), m.type());
            cv::Mat dst = out.getMat();
            cv::transpose(m, dst);
        } else if (out.kind() != cv::_InputArray::MAT || out.getMat().data != m.data) {
            m.copyTo(out);
        }
    };
    emit(pl, PL);
    emit(pr, PR);
    emit(c, cost);
    if (!S.needed()) return;
    if (transposed) {
        cv::Mat s;
        cv::add(pl, pr, s);  // <= 2 * kMaxRadiusLimit, no saturation
        emit(s, S);
    } else {
        cv::add(pl, pr, S);  // after the kernel: S may share memory with src
    }
}


namespace detail {

class SymmetryDetectorImpl final : public SymmetryDetector {
public:
    explicit SymmetryDetectorImpl(const SymmetryParams& p) : params_(p) { params_.validate(); }

    void compute(cv::InputArray src, cv::OutputArray S, cv::OutputArray PL, cv::OutputArray PR,
                 cv::OutputArray cost) override {
        computeSymmetry(src, S, params_, PL, PR, cost);
    }
    SymmetryParams getParams() const override { return params_; }
    void setParams(const SymmetryParams& p) override {
        p.validate();
        params_ = p;
    }
    void read(const cv::FileNode& fn) override {
        SymmetryParams p = params_;
        p.read(fn);
        setParams(p);
    }
    void write(cv::FileStorage& fs) const override {
        writeFormat(fs);
        params_.write(fs);
    }
    cv::String getDefaultName() const override { return "dpsym.SymmetryDetector"; }

private:
    SymmetryParams params_;
};

}  // namespace detail

inline cv::Ptr<SymmetryDetector> SymmetryDetector::create(const SymmetryParams& params) {
    return cv::makePtr<detail::SymmetryDetectorImpl>(params);
}

}  // namespace dpsym

#endif
