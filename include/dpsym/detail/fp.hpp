// Floating-point rules every kernel follows so that results do not depend on
// the platform or on the flags a consumer compiles the headers with.
//
// Contraction: a compiler may fuse `c + w * t` into one fused multiply-add
// (one rounding instead of two). GCC does so by default on aarch64 (and on
// x86_64 whenever FMA is enabled, e.g. -march=native), clang within one
// expression. A fused sum can differ from the separately rounded one in the
// last bit, which is enough to break a tie or to move a cost across the
// threshold T. The contract (docs/choices.md) is "every product rounded to
// double, then added": `rounded(w * t)` pins the product so that no compiler
// or flag can fuse it, at the cost of nothing at run time (an empty asm that
// claims to change the register the product is in).
#ifndef DPSYM_DETAIL_FP_HPP
#define DPSYM_DETAIL_FP_HPP

#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "dpsym needs IEEE floating point (it relies on infinities and on the order of roundings): compile the files that include dpsym headers without -ffast-math / -ffinite-math-only"
#endif

namespace dpsym {
namespace detail {

// x, rounded to double where it stands: no later addition can fuse with it.
inline double rounded(double x) {
#if defined(__GNUC__) && (defined(__x86_64__) || (defined(__i386__) && defined(__SSE2_MATH__)))
    __asm__("" : "+x"(x));
#elif defined(__GNUC__) && (defined(__aarch64__) || defined(__arm__))
    __asm__("" : "+w"(x));
#elif defined(__GNUC__)
    __asm__("" : "+m"(x));  // other targets: through memory, still exact
#else
    volatile double v = x;  // MSVC contracts only under /fp:contract or /fp:fast
    x = v;
#endif
    return x;
}

// The same for a SIMD register (an __m128d, a float64x2_t, ...).
template <class Reg>
inline void roundedInPlace(Reg& r) {
#if defined(__GNUC__) && (defined(__x86_64__) || (defined(__i386__) && defined(__SSE2_MATH__)))
    __asm__("" : "+x"(r));
#elif defined(__GNUC__) && (defined(__aarch64__) || defined(__arm__))
    __asm__("" : "+w"(r));
#elif defined(__GNUC__)
    __asm__("" : "+m"(r));
#else
    volatile Reg v = r;
    r = v;
#endif
}

}  // namespace detail
}  // namespace dpsym

#endif
