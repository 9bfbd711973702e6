// probekit runtime, area core: the small types and rules every other area builds on.
//
// Including this header is enough to use the area; it includes every core header below.
//
// What is here, in reading order
//   core/math.h          Vec3, Mat3 (row-major, v' = M v), Quat (x, y, z, w, as glTF), kPi.
//   core/error.h         Error (file, element, message, ErrorKind) and Result<T> / Status: how
//                        every reader reports bad data.
//   core/bytes.h         range_fits, checked_mul_add, strided_extent, checked_subspan and the
//                        little-endian load_le / store_le: the one checked-range helper every
//                        binary reader and writer uses.
//   core/half.h          IEEE binary16: float_to_half / half_to_float, and batched forms.
//   core/cpu_features.h  cpu_features(): which SIMD kernels this build and this CPU allow;
//                        KernelChoice, to ask a call for the portable path.
//   core/assert.h        PROBEKIT_ASSERT: the check of a caller's preconditions.
//   core/compiler.h      PROBEKIT_NOINLINE, PROBEKIT_FORCEINLINE, PROBEKIT_UNROLL: the compiler
//                        hints the kernels use, spelled for GCC, Clang and MSVC.
//   core/version.h       version_string(): the linked library's "MAJOR.MINOR.PATCH", and the
//                        PROBEKIT_VERSION_* macros of the headers (generated from the build).
//
// Main entry points
//   Result<T>::ok() / value() / error()   a value or an Error; [[nodiscard]].
//   Error::to_string()                    "file: element: message", what the CLI prints.
//   to_string(ErrorKind), error_kind_from_string()   kind names and back.
//   range_fits(offset, length, size)      the overflow-free bounds test for untrusted offsets.
//   float_to_half(), half_to_float()      one value; *_batch() for spans.
//   cpu_features()                        AVX2+FMA and F16C, as the build and the CPU allow.
//   kernel_features(KernelChoice)         the same, or none for KernelChoice::portable.
//
// Who allocates
//   Nothing in core allocates except Error (its strings) and what a Result holds. The batched
//   half conversions write into the caller's spans.
//
// Untrusted data and caller contracts
//   - Safe on any input: every bytes.h function (all arithmetic in 64 bits with explicit
//     overflow tests; no out-of-range pointer is ever formed), float_to_half / half_to_float
//     for every float and every 16-bit pattern, error_kind_from_string for any text.
//   - Caller contracts: the two spans of a batched half conversion have the same size
//     (asserted) and do not overlap; load_le / store_le need sizeof(T) valid bytes at p (check
//     the range with range_fits or checked_subspan first).
//   - The rule for the whole runtime: a caller's programming mistake (wrong sizes, a null
//     pointer, a world that fails validate_world) is an assert; bad bytes in data are an Error
//     in a Result. No exception leaves the runtime for bad data.
//   - Asserts (PROBEKIT_ASSERT) are on where NDEBUG is not defined or PROBEKIT_ENABLE_ASSERTS
//     is (the PROBEKIT_ASSERTS CMake option: on in the ci, debug and asan presets, so the tests
//     run every check; off in release, where the conditions are not evaluated). A failed check
//     prints file, line and message and aborts.
//
// Thread safety
//   Everything here is a pure function or plain data. cpu_features() detects the CPU once, on
//   first use (a function-local static, so the first call may come from any thread).
//
// SIMD dispatch (the same for every area and for probekit::hdr)
//   On x86-64, with a compiler that accepts the AVX2 flags and PROBEKIT_SIMD on (the default),
//   the build adds AVX2/FMA/F16C kernels (the *_avx2.cpp files, cmake/ProbekitSimd.cmake). They
//   run only where cpu_features() reports the CPU has them; elsewhere the portable code serves
//   every call. Builds without the kernels report no features. Each batched function says how
//   its two paths compare: most are equal bit for bit (the half batches redo NaN lanes in scalar
//   code, since F16C quiets NaNs), a few equal to float rounding (FMA).
//   Every batched function with a kernel takes a last KernelChoice argument (automatic by
//   default); KernelChoice::portable forces the portable path for that call, which is how the
//   tests compare the two. A WorldLookup takes it when it is built. The library reads no
//   environment variable.
//
// Units and conventions (docs/conventions.md)
//   glTF's frame: right-handed, +Y up, metres; cameras look down -Z. Matrices are row-major and
//   multiply column vectors. Colour is linear Rec.709, scene-referred. Files are little-endian.
//   binary16 keeps denormals, rounds to nearest even and overflows to +-Inf from 65520; its NaN
//   rules and error bound are in core/half.h, its relation to Imath and DirectXMath in
//   docs/hdr.md.
#pragma once

#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/bytes.h"
#include "probekit/runtime/core/compiler.h"
#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/core/half.h"
#include "probekit/runtime/core/math.h"
#include "probekit/runtime/core/version.h"
