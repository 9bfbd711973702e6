// Compiler hints the runtime and hdr sources use, spelled once for GCC, Clang and MSVC; other
// compilers get nothing (each hint only changes speed, never a result).
//
//   PROBEKIT_NOINLINE        keep a function out of line (so its callers' frames stay small)
//   PROBEKIT_FORCEINLINE     inline a function even where the compiler's heuristics would not
//                            (small SIMD helpers whose __m256 arguments must stay in registers)
//   PROBEKIT_UNROLL(n)       unroll the loop that follows n times (a statement-level pragma)
//   PROBEKIT_HAVE_SSE2       defined where SSE2 intrinsics (<emmintrin.h>) may be used without
//                            a run-time check: x86-64, or 32-bit x86 built for SSE2
#pragma once

#if defined(__GNUC__) || defined(__clang__)
#define PROBEKIT_NOINLINE __attribute__((noinline))
#define PROBEKIT_FORCEINLINE inline __attribute__((always_inline))
#elif defined(_MSC_VER)
#define PROBEKIT_NOINLINE __declspec(noinline)
#define PROBEKIT_FORCEINLINE __forceinline
#else
#define PROBEKIT_NOINLINE
#define PROBEKIT_FORCEINLINE inline
#endif

#define PROBEKIT_PRAGMA(text) _Pragma(#text)
#if defined(__clang__)
#define PROBEKIT_UNROLL(n) PROBEKIT_PRAGMA(unroll n)
#elif defined(__GNUC__)
#define PROBEKIT_UNROLL(n) PROBEKIT_PRAGMA(GCC unroll n)
#else
#define PROBEKIT_UNROLL(n)
#endif

#if defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2)
#define PROBEKIT_HAVE_SSE2 1
#endif
