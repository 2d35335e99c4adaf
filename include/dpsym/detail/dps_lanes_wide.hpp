// Wider lanes for the lockstep kernel on x86_64 with GCC: AVX2 (16 int16 /
// 4 double lanes) and AVX-512BW (32 / 8), chosen at run time from the CPU,
// with no -m flags. The lanes are GCC vector types; the functions that
// run them carry __attribute__((target(...), flatten)), so the whole kernel
// is inlined into them and compiled for that instruction set, while every
// other function (and every inline function shared with the rest of the
// program) stays baseline: nothing AVX can leak into code a CPU without AVX
// runs. Other compilers and targets use the 128-bit kernel only.
#ifndef DPSYM_DETAIL_DPS_LANES_WIDE_HPP
#define DPSYM_DETAIL_DPS_LANES_WIDE_HPP

#include <cstdint>
#include <cstring>
#include <limits>

#include "dps_lockstep.hpp"

// Built into dpsym's Python module, programs and tests (meson defines
// DPSYM_WIDE_KERNELS and -Wno-psabi, since GCC notes the AVX calling
// convention of these always-inlined functions); a C++ consumer may define it
// too, else it gets the 128-bit kernel of its own flags.
#if defined(DPSYM_WIDE_KERNELS) && DPSYM_HAVE_LOCKSTEP && defined(__GNUC__) && !defined(__clang__) && \
    defined(__x86_64__)
#define DPSYM_HAVE_WIDE_LANES 1
#else
#define DPSYM_HAVE_WIDE_LANES 0
#endif

#if DPSYM_HAVE_WIDE_LANES
#include <immintrin.h>  // the __v16hi / __v32hi types of the saturating-add builtins

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // vectors pass by value only inside the flattened kernels

// Always inlined: these run only inside the flattened AVX kernels, and an
// out-of-line copy would be baseline code with an AVX calling convention.
#define DPSYM_LANE __attribute__((always_inline))

namespace dpsym {
namespace detail {

// GCC vector types of T, Bytes wide (an attribute on a dependent size would
// be dropped inside a template: one specialisation per type). Aligned to
// their size explicitly: baseline code (which allocates them) would
// otherwise assume 16 where the AVX code assumes 32 or 64.
template <class T, int Bytes>
struct GccVec;
#define DPSYM_GCC_VEC(T, B) \
    template <>             \
    struct GccVec<T, B> {   \
        typedef T type __attribute__((vector_size(B), aligned(B))); \
    };
DPSYM_GCC_VEC(std::int16_t, 32)
DPSYM_GCC_VEC(std::int16_t, 64)
DPSYM_GCC_VEC(std::uint64_t, 32)
DPSYM_GCC_VEC(std::uint64_t, 64)
DPSYM_GCC_VEC(double, 32)
DPSYM_GCC_VEC(double, 64)
DPSYM_GCC_VEC(std::int64_t, 32)
DPSYM_GCC_VEC(std::int64_t, 64)
#undef DPSYM_GCC_VEC

// Saturating int16 lanes, Bytes wide (the 16-bit mode of dps_lockstep.hpp):
// costs in 0..kCost16Limit, every operation one native signed instruction.
template <int Bytes>
struct WideI16 {
    using Vec = typename GccVec<std::int16_t, Bytes>::type;
    using Mask = Vec;
    using Elem = short;
    static constexpr int kLanes = Bytes / 2;
    DPSYM_LANE static Vec all(double v) { return Vec{} + static_cast<std::int16_t>(v); }
    DPSYM_LANE static Vec inf() { return all(kCost16Limit); }
    DPSYM_LANE static Vec load(const Elem* p) {
        Vec v;
        std::memcpy(&v, p, sizeof v);
        return v;
    }
    DPSYM_LANE static Vec absdiff(Vec a, Vec b) {  // pixels 0..255: a - b cannot overflow
        const Vec d = a - b;
        return d < 0 ? -d : d;
    }
    DPSYM_LANE static Vec add(Vec a, Vec b) {  // min(a + b, 32767) for a, b >= 0 (GCC has no generic form)
        if constexpr (Bytes == 32)
            return (Vec)__builtin_ia32_paddsw256((__v16hi)a, (__v16hi)b);
        else
            return (Vec)__builtin_ia32_paddsw512_mask((__v32hi)a, (__v32hi)b, (__v32hi)a, (__mmask32)-1);
    }
    DPSYM_LANE static Vec sub(Vec a, Vec b) { return a - b; }  // a >= b here
    DPSYM_LANE static Vec mul(Vec w, Vec t) { return w * t; }  // w*t < 32767: exact
    DPSYM_LANE static Vec min(Vec a, Vec b) { return a < b ? a : b; }
    DPSYM_LANE static Mask lt(Vec a, Vec b) { return a < b; }
    DPSYM_LANE static Mask le(Vec a, Vec b) { return a <= b; }
    DPSYM_LANE static Vec select(Mask m, Vec a, Vec b) { return m ? a : b; }
    DPSYM_LANE static bool any(Mask m) {
        using Words = typename GccVec<std::uint64_t, Bytes>::type;
        const Words w = (Words)m;
        std::uint64_t o = 0;
        for (int i = 0; i < Bytes / 8; ++i) o |= w[i];
        return o != 0;
    }
    DPSYM_LANE static void store(Elem* p, Vec v) { std::memcpy(p, &v, sizeof v); }
};

// Double lanes, Bytes wide: the scalar kernel's arithmetic.
template <int Bytes>
struct WideF64 {
    using Vec = typename GccVec<double, Bytes>::type;
    using Mask = typename GccVec<std::int64_t, Bytes>::type;
    using Elem = double;
    static constexpr int kLanes = Bytes / 8;
    DPSYM_LANE static Vec all(double v) { return Vec{} + v; }
    DPSYM_LANE static Vec inf() { return all(std::numeric_limits<double>::infinity()); }
    DPSYM_LANE static Vec load(const Elem* p) {
        Vec v;
        std::memcpy(&v, p, sizeof v);
        return v;
    }
    DPSYM_LANE static Vec absdiff(Vec a, Vec b) {  // |a - b| by clearing the sign bit, exactly std::abs
        const Mask m = (Mask)(a - b) & (Mask{} + INT64_MAX);
        return (Vec)m;
    }
    DPSYM_LANE static Vec add(Vec a, Vec b) { return a + b; }
    DPSYM_LANE static Vec sub(Vec a, Vec b) { return a - b; }
    DPSYM_LANE static Vec mul(Vec w, Vec t) {
        Vec p = w * t;
        __asm__("" : "+v"(p));  // rounded here: no fused multiply-add with the next addition
        return p;
    }
    DPSYM_LANE static Vec min(Vec a, Vec b) { return a < b ? a : b; }
    DPSYM_LANE static Mask lt(Vec a, Vec b) { return a < b; }
    DPSYM_LANE static Mask le(Vec a, Vec b) { return a <= b; }
    DPSYM_LANE static Vec select(Mask m, Vec a, Vec b) { return m ? a : b; }
    DPSYM_LANE static bool any(Mask m) {
        std::int64_t o = 0;
        for (int i = 0; i < kLanes; ++i) o |= m[i];
        return o != 0;
    }
    DPSYM_LANE static void store(Elem* p, Vec v) { std::memcpy(p, &v, sizeof v); }
};

}  // namespace detail
}  // namespace dpsym

#undef DPSYM_LANE
#pragma GCC diagnostic pop
#endif  // DPSYM_HAVE_WIDE_LANES

#endif
