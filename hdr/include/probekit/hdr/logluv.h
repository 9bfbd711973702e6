// LogLuv in RGBA8: the 32-bit shader variant games use for HDR targets on hardware without
// blendable float formats (the "NAO32" of Heavenly Sword, Marco Salvi): log2 luminance in 16
// bits split across two 8-bit channels, and 8 + 8 bits of chroma.
//
// Colour space. Y = 0.2126 R + 0.7152 G + 0.0722 B (linear Rec.709, docs/conventions.md);
// chroma is CIE 1976 u' = 4X / (X + 15Y + 3Z), v' = 9Y / (X + 15Y + 3Z) with X, Z from the
// IEC 61966-2-1 RGB -> XYZ matrix (D65). Unlike the original shader's ad-hoc matrix, u'v' is
// perceptually near-uniform, and we spend the 8 bits on the box around the Rec.709 gamut only,
// where every non-negative RGB colour lies: steps of 1/750 in u' and 1/600 in v' (about twice
// as fine as Ward's 410 scale) from u0 = 0.120508 and v0 = 0.149990, offsets chosen so that
// the D65 white (R = G = B) is exactly a code: greys decode neutral instead of slightly tinted.
//
// Packed word (little-endian uint32; bytes R, G, B, A in memory):
//   bits  0-7   uc = round((u' - u0) * 750)      (u' in [0.1205, 0.4605])
//   bits  8-15  vc = round((v' - v0) * 600)      (v' in [0.1500, 0.5750])
//   bits 16-23  L >> 8    (high byte of the 16-bit luminance code)
//   bits 24-31  L & 255   (low byte)
// with L = round(512 * (log2 Y + 64)), clamped to [0, 65535]: Y from 2^-64 to 2^64 in steps of
// 1/512 stop. L = 0 means black (its chroma bytes hold the D65 white). In a shader:
// L = dot(texel.ba, float2(65280, 255)), Y = exp2(L / 512 - 64).
//
// Encoding: channels clamped to [0, 2^70] first (negatives, -0 and NaN -> 0, +Inf -> 2^70);
// Y below 2^-64 is black, Y at or above 2^64 saturates. log2 is a polynomial accurate to ~1e-7
// (not libm), so an input within that of a rounding boundary may round either way; the result
// is fixed by this definition on every platform.
// Decoding: Y = 2^(L/512 - 64) exactly (a 512-entry table), then X, Z from u', v', then RGB with
// the inverse matrix; negative channels (decoded chroma just outside the gamut) become 0.
// Error bound: luminance within 2^(1/1024) - 1 = 0.068% (relative), u' within 1/1500 and v'
// within 1/1200. Per channel this is under ~0.5% for unsaturated colours; a channel that is a
// small fraction of the luminance (saturated colours) has a larger relative error.
//
// Neither alpha blending nor bilinear filtering work on the encoded values (filtering the
// luminance's high and low bytes separately is wrong).
//
// The batched functions equal the scalar ones bit for bit (AVX2 when available). Safe on any
// input.
#pragma once

#include <cstdint>
#include <span>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"

namespace probekit {

std::uint32_t encode_logluv(const Vec3& rgb);
Vec3 decode_logluv(std::uint32_t packed);

// Batched: rgb.size() == 3 * packed.size() (asserted); caller-owned, non-overlapping buffers.
void encode_logluv(std::span<const float> rgb, std::span<std::uint32_t> packed,
                   KernelChoice kernels = KernelChoice::automatic);
void decode_logluv(std::span<const std::uint32_t> packed, std::span<float> rgb,
                   KernelChoice kernels = KernelChoice::automatic);

// CIE 1976 (u', v') of a linear Rec.709 colour, as the LogLuv codecs compute it (tests and the
// report measure chroma error with it). Black gives the D65 white.
void rgb_to_uv(const Vec3& rgb, float& u, float& v);

}  // namespace probekit
