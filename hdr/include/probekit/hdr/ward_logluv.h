// Ward's 32-bit LogLuv (the TIFF SGILOG "LogLuv32" encoding), for comparison with the game
// variant in hdr/logluv.h.
//
// Packed word (uint32): bit 31 the sign of Y, bits 16-30 the 15-bit log luminance Le, bits 8-15
// ue, bits 0-7 ve, where (as libtiff's tif_luv.c without dithering)
//   Le = floor(256 * (log2 Y + 64)), clamped to [0, 32767]    Y from 2^-64 to 2^64, 1/256 stop
//   ue = floor(410 u'), ve = floor(410 v'), clamped to [0, 255]  (u', v' as in hdr/logluv.h)
// and decoding takes the centre of each bin:
//   Y = 2^((Le + 0.5) / 256 - 64) (Le = 0 is black), u' = (ue + 0.5) / 410, v' = (ve + 0.5) / 410.
// The encoder clamps negative channels to 0 (as every codec here), so it never sets the sign
// bit; the decoder honours it by negating the decoded colour.
// Encoding: channels clamped to [0, 2^70] (NaN -> 0, +Inf -> 2^70); black stores the D65 white's
// chroma. log2 is the same ~1e-7 polynomial as hdr/logluv.h.
// Error bound: luminance within 2^(1/512) - 1 = 0.135%, u' and v' within 1/820.
// No alpha blending and no filtering on the encoded words.
//
// The batched functions equal the scalar ones bit for bit (AVX2 when available). Safe on any
// input.
#pragma once

#include <cstdint>
#include <span>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"

namespace probekit {

std::uint32_t encode_ward_logluv(const Vec3& rgb);
Vec3 decode_ward_logluv(std::uint32_t packed);

// Batched: rgb.size() == 3 * packed.size() (asserted); caller-owned, non-overlapping buffers.
void encode_ward_logluv(std::span<const float> rgb, std::span<std::uint32_t> packed,
                        KernelChoice kernels = KernelChoice::automatic);
void decode_ward_logluv(std::span<const std::uint32_t> packed, std::span<float> rgb,
                        KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
