// RGBM in RGBA8: a colour stored as rgb * M * range, with an 8-bit shared multiplier M in alpha
// (Karis's RGBM as used for lightmaps and HDR targets on hardware without float formats).
//
// Packed word (little-endian uint32; bytes R, G, B, A in memory): R in bits 0-7, G 8-15,
// B 16-23, the multiplier code mc in bits 24-31. With step = range / 255 and
// kDecode = range / 65025:
//   linear variant:  value_c = code_c * (mc * kDecode)                  range [0, range]
//   gamma variant:   value_c = (code_c * (mc * kDecode))^2              range [0, range^2]
// The gamma variant stores sqrt(colour) (gamma 2.0, so decoding is one multiply and encoding
// one correctly rounded square root, where a gamma of 2.2 would need a pow; docs/hdr.md).
// The default range is 6 (linear max 6; gamma max 36).
//
// Encoding (linear; the gamma variant applies it to sqrt(x) with inputs first clamped to
// [0, range^2]):
//   1. every channel is clamped to [0, range]: negatives, -0 and NaN -> 0, above range and
//      +Inf -> range;
//   2. mc = ceil(max(r, g, b) * 255 / range), clamped to [1, 255] (mc = 0 would lose the
//      colour of black pixels for nothing: black encodes as (0, 0, 0, 1)); precisely, the
//      smallest mc whose code 255 decodes to at least max(r, g, b), so a decoded colour
//      re-encodes to the same word;
//   3. code_c = round(c / (mc * kDecode)), ties to even, clamped to [0, 255]; except that the
//      largest channel's code is raised by one where it would decode below the previous
//      multiplier's top, 255 * (mc - 1) * kDecode. Plain rounding at the coarser multiplier
//      can land there, and then a brighter input decodes darker than a dimmer one; with the
//      raise, decoding is monotonic.
// Error bound (linear variant, inputs in range): with the step s = mc * kDecode <=
// (max(r, g, b) + range / 255) / 255, every channel is within s / 2 of its input, except the
// largest channel in the raised case, within s. So the brightest channel is within ~0.4% plus
// range / 65025 absolute, and dark channels of a bright pixel are coarse.
// Gamma variant: the same bound e on the square roots q = sqrt(x), so |x' - x| <= e (2q + e).
// Rounding follows the current rounding mode, which must be round-to-nearest (the default).
//
// Alpha blending does not work on RGBM (alpha holds M) and bilinear filtering interpolates
// rgb and M separately, which is wrong where M changes between texels.
//
// The batched functions equal the scalar ones bit for bit (AVX2 when available). range must
// be in (0, 65536] (asserted). Safe on any pixel input.
#pragma once

#include <cstdint>
#include <span>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"

namespace probekit {

inline constexpr float kRgbmDefaultRange = 6.0f;

std::uint32_t encode_rgbm(const Vec3& rgb, float range = kRgbmDefaultRange);
Vec3 decode_rgbm(std::uint32_t packed, float range = kRgbmDefaultRange);
std::uint32_t encode_rgbm_gamma(const Vec3& rgb, float range = kRgbmDefaultRange);
Vec3 decode_rgbm_gamma(std::uint32_t packed, float range = kRgbmDefaultRange);

// Batched: rgb.size() == 3 * packed.size() (asserted); caller-owned, non-overlapping buffers.
void encode_rgbm(std::span<const float> rgb, std::span<std::uint32_t> packed, float range = kRgbmDefaultRange,
                 KernelChoice kernels = KernelChoice::automatic);
void decode_rgbm(std::span<const std::uint32_t> packed, std::span<float> rgb, float range = kRgbmDefaultRange,
                 KernelChoice kernels = KernelChoice::automatic);
void encode_rgbm_gamma(std::span<const float> rgb, std::span<std::uint32_t> packed, float range = kRgbmDefaultRange,
                       KernelChoice kernels = KernelChoice::automatic);
void decode_rgbm_gamma(std::span<const std::uint32_t> packed, std::span<float> rgb, float range = kRgbmDefaultRange,
                       KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
