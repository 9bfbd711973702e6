// R11G11B10F (DXGI_FORMAT_R11G11B10_FLOAT, GL_R11F_G11F_B10F): three unsigned small floats in
// 32 bits, the usual 32-bit HDR render target.
//
// Layout of the packed word (bit 0 is the least significant; in memory it is one little-endian
// uint32, DirectXMath's XMFLOAT3PK::v):
//   bits  0-5   R mantissa    bits  6-10  R exponent      (float11)
//   bits 11-16  G mantissa    bits 17-21  G exponent      (float11)
//   bits 22-26  B mantissa    bits 27-31  B exponent      (float10)
// Each channel has a 5-bit exponent e (bias 15), an M-bit mantissa m (M = 6 for R and G, 5 for
// B) and no sign bit:
//   e = 0            m * 2^(-14-M)             (denormals; 2^-20 steps for float11, 2^-19 float10)
//   0 < e < 31       (1 + m / 2^M) * 2^(e-15)
//   e = 31, m = 0    +Inf
//   e = 31, m != 0   NaN
// Range: float11 max finite 65024, float10 64512; smallest normal 2^-14; smallest non-zero
// 2^-20 (float11) and 2^-19 (float10).
//
// Encoding, per channel (the clamp rules of XMStoreFloat3PK):
//   - a finite x >= 0 becomes the representable value nearest to x, ties to even (exact
//     round-to-nearest-even, denormals included);
//   - a finite x above the largest finite value (including x that would round up to 2^16)
//     saturates to the largest finite value, never Inf;
//   - +Inf becomes Inf (e = 31, m = 0); every NaN (either sign, any payload) becomes the
//     all-ones NaN code (0x7FF for R and G, 0x3FF for B);
//   - negative values, -0 and -Inf become 0.
// Error bound: for x in [2^-14, max finite] |decode(encode(x)) - x| <= 2^-(M+1) * x, i.e. 1/128
// (float11) and 1/64 (float10) relative; below 2^-14 the absolute error is at most half a
// denormal step, 2^-21 (float11) or 2^-20 (float10).
//
// Relation to DirectXMath (docs/hdr.md says how it is checked): encoding is bit-exact with
// XMStoreFloat3PK for every input except where DirectXMath itself departs from exact rounding,
// and there we deliberately give the exact result instead:
//   (a) R/G: XMStoreFloat3PK flushes inputs in (2^-21, 2^-20) to 0 (explicit I < 0x35800000
//       test); exact rounding gives the smallest denormal 2^-20 above the tie 2^-21.
//   (b) B below 2^-45: its denormal path shifts by 32 or more, which is undefined behaviour and
//       gives garbage on x86 (1e-14 -> 4.39e-5); the correct result is 0.
//   (c) its denormal path truncates before rounding, losing sticky bits, so inputs just above a
//       tie round down; exact rounding rounds them up.
// Reproducing (b) would make dark blue pixels flicker; (a) and (c) change 1 code in the dimmest
// 2^-20 of the range. docs/hdr.md says how this is checked and lists how many oracle inputs
// each of (a), (b) and (c) touches.
// Decoding is bit-exact with XMLoadFloat3PK for every code, NaN bit patterns included (e = 31
// gives 0x7F800000 | m << 17 in all three channels, DirectXMath's choice).
//
// The batched functions equal the scalar ones bit for bit; they use AVX2 when cpu_features()
// reports it. Safe on any input: every float and every uint32 has a defined result.
#pragma once

#include <cstdint>
#include <span>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"

namespace probekit {

inline constexpr float kFloat11Max = 65024.0f;
inline constexpr float kFloat10Max = 64512.0f;

// One channel. The result is in the low 11 (float11) or 10 (float10) bits.
std::uint32_t encode_float11(float value);
std::uint32_t encode_float10(float value);
float decode_float11(std::uint32_t code);  // uses bits 0-10 only
float decode_float10(std::uint32_t code);  // uses bits 0-9 only

std::uint32_t encode_r11g11b10f(const Vec3& rgb);
Vec3 decode_r11g11b10f(std::uint32_t packed);

// Batched: rgb holds 3 floats per pixel (R, G, B interleaved); rgb.size() == 3 * packed.size()
// (asserted). The caller owns both buffers; they must not overlap.
void encode_r11g11b10f(std::span<const float> rgb, std::span<std::uint32_t> packed,
                       KernelChoice kernels = KernelChoice::automatic);
void decode_r11g11b10f(std::span<const std::uint32_t> packed, std::span<float> rgb,
                       KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
