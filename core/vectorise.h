// Row kernels that must vectorise. GCC honours __restrict only on a function's parameters, and
// inlines or clones a function with one caller into it, where the caller's lambda captures may
// alias the kernel's stores and its loops stay scalar. FLOORBENCH_KERNEL keeps such a function out
// of GCC's interprocedural passes (noipa); Clang, which has no noipa, gets noinline.
#pragma once

#if defined(__clang__)
#define FLOORBENCH_KERNEL [[gnu::noinline]]
#else
#define FLOORBENCH_KERNEL [[gnu::noipa]]
#endif

#include <cmath>

namespace floorbench {

// std::round (halves away from zero) without its libm call, which GCC does not inline into a
// per-pixel loop: trunc, then a step away from zero when the part dropped (x - trunc(x), exact) is
// a half or more. The same value as std::round for every double, NaN and infinities too.
inline double RoundHalfAway(double x) {
  const double t = std::trunc(x);
  return std::abs(x - t) >= 0.5 ? t + (x < 0 ? -1.0 : 1.0) : t;
}

}  // namespace floorbench
