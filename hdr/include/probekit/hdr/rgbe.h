// RGBE: Greg Ward's Radiance shared-exponent format (the pixels of a .hdr file), as a 32-bit
// render-target or texture encoding.
//
// Packed word (little-endian uint32; bytes R, G, B, E in memory, as in a .hdr scanline): R in
// bits 0-7, G 8-15, B 16-23, the exponent byte E in bits 24-31.
// Encoding (Radiance's float2rgbe): with M = max(r, g, b) and e the integer with
// M in [2^(e-1), 2^e) (frexp), E = e + 128 and code_c = floor(c * 2^(8-e)) (so the largest
// channel's code is in [128, 255]). Channels are clamped to [0, 2^127) first (negatives, -0 and
// NaN -> 0; +Inf -> the largest float below 2^127, so E fits a byte); M below 1e-32 (Radiance's
// threshold) encodes as black, (0, 0, 0, 0). The scale 2^(8-e) is a power of two, so the
// products are exact and the floor is the only rounding.
// Decoding, with Radiance's +0.5 offset (the centre of each bin): E = 0 gives black; otherwise
// c = (code_c + 0.5) * 2^(E - 136), computed exactly (rounded only where it is a float denormal).
// Note that a channel with code 0 then decodes to half a step, not 0 (pure red gets a faint G
// and B), as Radiance does. stb_image and io/hdr.h decode m * 2^(E-136) instead.
// Error bound: every channel within half a step, |decode(encode(x))_c - x_c| <= 2^(e-9) <=
// max(r, g, b) / 256.
//
// Alpha blending and filtering do not work on RGBE (the exponent byte is not linear).
//
// The batched functions equal the scalar ones bit for bit (AVX2 when available). Safe on any
// input.
#pragma once

#include <cstdint>
#include <span>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"

namespace probekit {

std::uint32_t encode_rgbe(const Vec3& rgb);
Vec3 decode_rgbe(std::uint32_t packed);

// Batched: rgb.size() == 3 * packed.size() (asserted); caller-owned, non-overlapping buffers.
void encode_rgbe(std::span<const float> rgb, std::span<std::uint32_t> packed,
                 KernelChoice kernels = KernelChoice::automatic);
void decode_rgbe(std::span<const std::uint32_t> packed, std::span<float> rgb,
                 KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
