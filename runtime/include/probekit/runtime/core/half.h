// IEEE 754 binary16 ("half", 16F) conversion: scalar reference and batched (F16C) paths.
//
// Layout: sign in bit 15, exponent in bits 10-14 (bias 15), mantissa in bits 0-9. Max finite
// 65504, smallest normal 2^-14, smallest denormal 2^-24.
//
// float_to_half rounds to nearest even, overflows to +-Inf (65520 and above), keeps denormals,
// and is bit-exact with Imath::half (software path) for every input including NaN payloads:
// a NaN keeps its top 10 payload bits and gets payload 1 if those are all zero (0x7F800001 ->
// 0x7C01). DirectXMath's XMConvertFloatToHalf and F16C hardware instead always set the quiet
// bit (0x7F800001 -> 0x7E00); they agree with us on every other input (docs/hdr.md says how
// this is checked against both libraries).
// half_to_float is exact; NaNs keep their payload unquieted (0x7C01 -> 0x7F802000), as Imath.
// Error bound: |half_to_float(float_to_half(x)) - x| <= 2^-11 |x| for 2^-14 <= |x| <= 65504,
// and <= 2^-25 below 2^-14.
//
// The batched functions are per value (not per pixel) and equal the scalar ones bit for bit:
// with F16C (kernel_features(kernels).f16c) they convert 8 values per instruction and redo NaN lanes with
// the scalar code, since the instruction quiets NaNs. The caller owns both buffers (same size,
// asserted; no overlap). Safe on any input.
#pragma once

#include <cstdint>
#include <span>

#include "probekit/runtime/core/cpu_features.h"

namespace probekit {

std::uint16_t float_to_half(float value);
float half_to_float(std::uint16_t bits);

void float_to_half_batch(std::span<const float> in, std::span<std::uint16_t> out,
                         KernelChoice kernels = KernelChoice::automatic);
void half_to_float_batch(std::span<const std::uint16_t> in, std::span<float> out,
                         KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
