// 7e3: the Xbox 360 10-bit float render-target format, as DXGI's
// XBOX_DXGI_FORMAT_R10G10B10_7E3_A2_FLOAT (three 7e3 channels and a 2-bit alpha in 32 bits).
//
// One channel is 10 bits, unsigned, with no Inf or NaN: a 3-bit exponent e (bias 3) in bits
// 7-9 and a 7-bit mantissa m in bits 0-6:
//   e = 0   m * 2^-9                  (denormals: a fixed 2^-9 = 0.00195 step below 0.25)
//   e > 0   (1 + m / 128) * 2^(e-3)
// Range [0, 31.875]; smallest normal 0.25; smallest non-zero 2^-9. Only 3 stops of normal
// range: store pre-exposed colour (hdr/exposure.h) so the frame's average sits near 1.
//
// Packed word (little-endian uint32): R in bits 0-9, G in bits 10-19, B in bits 20-29, alpha in
// bits 30-31 (alpha a -> round(3a), clamped to [0, 3]; NaN -> 0).
//
// Encoding, per channel (the rules of DirectXTex's FloatTo7e3, the oracle):
//   - a finite x in [0, 31.875] becomes the nearest representable value, ties to even (exact
//     round-to-nearest-even, denormals included);
//   - x above 31.875, +Inf and +NaN saturate to 0x3FF (31.875); note that a +NaN therefore
//     becomes the brightest value, not black (DirectXTex's StoreScanline clamps NaN to 0 before
//     converting; sanitise with apply_pre_exposure in hdr/exposure.h if NaNs can reach the target);
//   - negative values, -0, -Inf and -NaN become 0.
// Error bound: |decode(encode(x)) - x| <= x / 256 for x in [0.25, 31.875], and <= 2^-10
// (half a denormal step) below 0.25.
//
// Relation to DirectXTex (FloatTo7e3 / FloatFrom7e3, the peer this codec follows): encoding
// is bit-exact except for denormal-range inputs just above a tie, which DirectXTex's
// truncating pre-shift rounds down because it drops sticky bits (0x3A800001 becomes 0 instead
// of 2^-9); here they round exactly, deliberately. Decoding is bit-exact with FloatFrom7e3 for
// all 1024 codes. docs/hdr.md says how both are checked, and how many oracle inputs differ
// from DirectXTex.
//
// The batched functions equal the scalar ones bit for bit (AVX2 when available). Safe on any
// input.
#pragma once

#include <cstdint>
#include <span>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"

namespace probekit {

inline constexpr float k7e3Max = 31.875f;

// One channel; the code is in bits 0-9.
std::uint32_t encode_7e3_channel(float value);
float decode_7e3_channel(std::uint32_t code);  // uses bits 0-9 only

std::uint32_t encode_7e3(const Vec3& rgb, float alpha = 1.0f);
Vec3 decode_7e3(std::uint32_t packed);
float decode_7e3_alpha(std::uint32_t packed);  // bits 30-31 / 3

// Batched RGB (alpha written as 3, i.e. 1.0): rgb.size() == 3 * packed.size() (asserted); the
// caller owns both buffers, which must not overlap. Decoding ignores alpha.
void encode_7e3(std::span<const float> rgb, std::span<std::uint32_t> packed,
                KernelChoice kernels = KernelChoice::automatic);
void decode_7e3(std::span<const std::uint32_t> packed, std::span<float> rgb,
                KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
