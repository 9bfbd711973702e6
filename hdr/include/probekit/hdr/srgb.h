// sRGB 8-bit: the IEC 61966-2-1 transfer function and RGBA8 storage
// (DXGI_FORMAT_R8G8B8A8_UNORM_SRGB, GL_SRGB8_ALPHA8). The LDR baseline of the format study and
// the last step of the display pipeline (hdr/tonemap.h).
//
// Transfer (linear x in [0, 1] -> encoded V in [0, 1]):
//   V = 12.92 x                     for x <= 0.0031308
//   V = 1.055 x^(1/2.4) - 0.055     otherwise
// and its inverse x = V / 12.92 for V <= 0.04045, ((V + 0.055) / 1.055)^2.4 otherwise.
//
// Packed word (little-endian uint32, the bytes R, G, B, A in memory): R in bits 0-7, G 8-15,
// B 16-23, A 24-31. R, G, B hold round(255 V); A holds round(255 a), linear.
//
// Encoding: every channel is clamped to [0, 1] first (negatives, -0 and NaN -> 0; above 1 and
// +Inf -> 1: the format has no headroom). The code is exactly round(255 V(x)) as computed in
// double precision, for every float x: a table of 1665 buckets (7 mantissa bits per octave
// from 2^-13 to 1) gives the code at the bucket's start, and one compare against the next
// code's exact threshold finishes it (no pow at run time; each bucket holds at most one
// threshold, which the tests check).
// Decoding returns the float nearest to the exact linear value of each code (a 256-entry table).
// Error bound for x in [0, 1]: |V(decode(encode(x))) - V(x)| <= 0.5 / 255 in encoded units;
// linear relative error up to 2.6% at the darkest non-zero code, under 0.6% above 0.02.
//
// The batched functions equal the scalar ones bit for bit (AVX2 when available). Safe on any
// input; the tables are built on first use (thread-safe).
#pragma once

#include <cstdint>
#include <span>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"

namespace probekit {

// The continuous transfer functions in float (std::pow), no clamping beyond x < 0 -> 12.92 x.
float linear_to_srgb(float linear);
float srgb_to_linear(float encoded);

// One channel.
std::uint8_t linear_to_srgb8(float linear);
float srgb8_to_linear(std::uint8_t code);

std::uint32_t encode_srgb8(const Vec3& rgb, float alpha = 1.0f);
Vec3 decode_srgb8(std::uint32_t packed);
float decode_srgb8_alpha(std::uint32_t packed);  // bits 24-31 / 255

// Batched RGB (alpha written as 255): rgb.size() == 3 * packed.size() (asserted); caller-owned,
// non-overlapping buffers. Decoding ignores alpha.
void encode_srgb8(std::span<const float> rgb, std::span<std::uint32_t> packed,
                  KernelChoice kernels = KernelChoice::automatic);
void decode_srgb8(std::span<const std::uint32_t> packed, std::span<float> rgb,
                  KernelChoice kernels = KernelChoice::automatic);

// The smallest float x with linear_to_srgb8(x) >= code, for code in 1..255 (tests and the
// report's banding study use it).
float srgb8_threshold(int code);

}  // namespace probekit
