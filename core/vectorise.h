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
