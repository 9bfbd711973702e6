// PS3Luv: LogLuv's layout with the luminance stored through a square root instead of a log, so
// decoding needs no exp2 (one multiply), the variant used on PS3-era hardware where exp2 in the
// pixel shader was expensive.
//
// Packed word (little-endian uint32; bytes R, G, B, A in memory):
//   bits  0-7   uc = round((u' - u0) * 750)      chroma: the same CIE 1976 u'v' basis, gamut
//   bits  8-15  vc = round((v' - v0) * 600)      box and white-anchored offsets as hdr/logluv.h
//   bits 16-23  L >> 8
//   bits 24-31  L & 255
// with L = round(8192 * sqrt(Y)), clamped to [0, 65535]: sqrt(Y) in 16-bit fixed point with 3
// integer and 13 fraction bits, so Y in [0, (65535/8192)^2 = 63.998]. L = 0 is black (chroma
// bytes hold the D65 white). Decoding: s = L / 8192, Y = s * s.
// Choice of chroma basis: u'v' (not the original's rg ratios) so that PS3Luv and LogLuv differ
// only in the luminance curve, which is what the format study compares, and because u'v' is
// nearly perceptually uniform, so 8 bits band the same everywhere in the gamut.
//
// Encoding: channels clamped to [0, 2^70] (NaN -> 0); Y at or above 63.998 saturates (the
// chroma is kept). Error bound: |sqrt(Y') - sqrt(Y)| <= 2^-14, so
// |Y' - Y| <= 2^-14 * (2 sqrt(Y) + 2^-14): 0.012% relative at Y = 1 but 1.2% at Y = 1e-4 (dark
// values band; pre-exposure helps); u' within 1/1500, v' within 1/1200.
// Rounding follows the current rounding mode, which must be round-to-nearest (the default).
// No alpha blending and no filtering on the encoded values.
//
// The batched functions equal the scalar ones bit for bit (AVX2 when available). Safe on any
// input.
#pragma once

#include <cstdint>
#include <span>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"

namespace probekit {

inline constexpr float kPs3LuvMaxLuminance = (65535.0f / 8192.0f) * (65535.0f / 8192.0f);

std::uint32_t encode_ps3luv(const Vec3& rgb);
Vec3 decode_ps3luv(std::uint32_t packed);

// Batched: rgb.size() == 3 * packed.size() (asserted); caller-owned, non-overlapping buffers.
void encode_ps3luv(std::span<const float> rgb, std::span<std::uint32_t> packed,
                   KernelChoice kernels = KernelChoice::automatic);
void decode_ps3luv(std::span<const std::uint32_t> packed, std::span<float> rgb,
                   KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
