// RGB9E5 (DXGI_FORMAT_R9G9B9E5_SHAREDEXP, GL_RGB9_E5): three 9-bit mantissas sharing one 5-bit
// exponent, the algorithm of the GL EXT_texture_shared_exponent specification.
//
// Packed word (little-endian uint32, DirectXMath's XMFLOAT3SE::v):
//   bits 0-8 R mantissa, bits 9-17 G mantissa, bits 18-26 B mantissa, bits 27-31 exponent e.
// Value of a channel = m * 2^(e - 24) (no implicit leading 1, no sign, no Inf or NaN).
// Range [0, 65408] (65408 = 511 * 2^7); the smallest non-zero value is 2^-24.
//
// Encoding (EXT_texture_shared_exponent, section "RGB9E5"):
//   1. each channel is clamped to [0, 65408]: negatives, -0 and NaN become 0, +Inf 65408;
//   2. the shared exponent is e' = max(-16, floor(log2(max channel))) + 16;
//   3. the max channel is rounded at quantum 2^(e'-24); if it rounds to 512 the exponent goes
//      up by one (e = e' + 1), otherwise e = e';
//   4. every channel is rounded at quantum 2^(e-24).
// Rounding is to nearest with ties to even, as DirectXMath's XMStoreFloat3SE does; the
// specification's literal floor(x + 0.5) rounds ties up and differs on exact ties only. This
// encoder is bit-exact with XMStoreFloat3SE, and decoding with XMLoadFloat3SE (docs/hdr.md says
// how this is checked).
// Error bound: every channel is within half a quantum, |decode(encode(x)) - x| <= 2^(e-25) <=
// max(r, g, b) / 512 (for inputs in range): small channels of a bright pixel lose precision.
// Rounding follows the current rounding mode, which must be round-to-nearest (the default).
//
// The batched functions equal the scalar ones bit for bit (AVX2 when available). Safe on any
// input.
#pragma once

#include <cstdint>
#include <span>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"

namespace probekit {

inline constexpr float kRgb9e5Max = 65408.0f;

std::uint32_t encode_rgb9e5(const Vec3& rgb);
Vec3 decode_rgb9e5(std::uint32_t packed);

// Batched: rgb.size() == 3 * packed.size() (asserted); caller-owned, non-overlapping buffers.
void encode_rgb9e5(std::span<const float> rgb, std::span<std::uint32_t> packed,
                   KernelChoice kernels = KernelChoice::automatic);
void decode_rgb9e5(std::span<const std::uint32_t> packed, std::span<float> rgb,
                   KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
