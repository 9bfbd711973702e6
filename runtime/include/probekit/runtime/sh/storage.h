// Storage encodings of one RGB L2 radiance probe (RadianceSh), with fixed byte layouts.
//
// The .probes file and GPU upload code store these bytes verbatim. All multi-byte values are
// little-endian regardless of the host. "Coefficient (c, i)" is channel c (0 = R, 1 = G, 2 = B),
// SH index i (0..8), i.e. RadianceSh::at(c, i); the order is channel-major like RadianceSh.
//
// ShEncoding::float32 (code 0), 108 bytes: lossless.
//   bytes [4 (9c + i), +4): coefficient (c, i) as IEEE binary32.
//
// ShEncoding::half (code 1), 54 bytes:
//   bytes [2 (9c + i), +2): coefficient (c, i) as IEEE binary16, round to nearest even.
//   Magnitudes above 65504 saturate to +-65504 and NaN is stored as 0 (a stored probe is always
//   finite). Error: relative 2^-11 (4.9e-4) per coefficient; absolute 2^-25 below 2^-14.
//
// ShEncoding::compact32 (code 2), 32 bytes: L0 in half, bands 1 and 2 as 8-bit fractions of L0.
//   bytes [0, 6):  h_c = half(c0_c) for c = R, G, B (2 bytes each; saturated as above).
//   byte 6:        k1, the band-1 range code (unsigned 0..255).
//   byte 7:        k2, the band-2 range code (unsigned 0..255).
//   bytes [8 + 8c + (i - 1)], i = 1..8: q(c, i), a signed 8-bit integer (two's complement),
//                  -127..127 (a stored -128 decodes as -127).
//   Decoding: c0_c = float(h_c); range_l = k_l / 255 * R_l with R_1 = sqrt(3), R_2 = sqrt(5);
//             coefficient (c, i) = q(c, i) / 127 * range_band(i) * c0_c.
//   Encoding: ratio = coefficient / c0_c (with c0_c the half-rounded value; 0 where |c0_c| is
//             below 2^-24 or not finite, so a black channel stores a black probe);
//             k_l = ceil(max |ratio| over band l and the three channels / R_l * 255), at least
//             1 when any ratio is non-zero, at most 255; q = round(ratio / range_l * 127).
//   Why these ranges: for a non-negative radiance field, c_lm / c_00 is the mean of
//   Y_lm / Y_00 over the light, so |c_1m / c_00| <= sqrt(3) and |c_2m / c_00| <= sqrt(5); any
//   non-negative environment fits, and the per-probe codes spend the 8 bits on the range the
//   probe actually uses. Ratios beyond R_l (only from negative light) are clamped.
//   Error bound: c0 has the half error (relative 2^-11 = 4.9e-4); bands 1 and 2 are stored
//   relative to the stored (half-rounded) c0, so their error does not include it:
//   |delta c_lm| <= range_l / 254 * |c0| (plus float rounding), for ratios within R_l.
//   docs/spherical-harmonics.md lists the irradiance errors of each encoding as measured on
//   real environments.
//
// Every function here is total: any input bytes decode to some RadianceSh without undefined
// behaviour (float32 bytes may decode to NaN/Inf: check sh_all_finite() on untrusted files).
// Nothing allocates; sizes are asserted (the caller provides the buffers).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "probekit/runtime/sh/types.h"

namespace probekit {

enum class ShEncoding : std::uint8_t {
  float32 = 0,    // 108 bytes, lossless
  half = 1,       // 54 bytes
  compact32 = 2,  // 32 bytes
};

inline constexpr std::size_t kShFloat32Bytes = 108;
inline constexpr std::size_t kShHalfBytes = 54;
inline constexpr std::size_t kShCompact32Bytes = 32;

// Bytes per probe of an encoding.
constexpr std::size_t sh_encoded_size(ShEncoding e) {
  switch (e) {
    case ShEncoding::float32: return kShFloat32Bytes;
    case ShEncoding::half: return kShHalfBytes;
    case ShEncoding::compact32: return kShCompact32Bytes;
  }
  return 0;
}

// The encoding with this code (the value stored in files), or nullopt for an unknown code.
// Safe on untrusted input.
constexpr std::optional<ShEncoding> sh_encoding_from_code(std::uint32_t code) {
  switch (code) {
    case 0: return ShEncoding::float32;
    case 1: return ShEncoding::half;
    case 2: return ShEncoding::compact32;
    default: return std::nullopt;
  }
}
// "float32", "half", "compact32".
const char* to_string(ShEncoding e);
// The encoding to_string names `name`, or nullopt for any other text.
std::optional<ShEncoding> sh_encoding_from_string(std::string_view name);

// Writes sh_encoded_size(e) bytes to out.data(); out.size() must be at least that (asserted).
void encode_sh(const RadianceSh& sh, ShEncoding e, std::span<std::uint8_t> out);
// Reads sh_encoded_size(e) bytes from in.data(); in.size() must be at least that (asserted).
RadianceSh decode_sh(ShEncoding e, std::span<const std::uint8_t> in);

// Fixed-size forms of the same.
std::array<std::uint8_t, kShFloat32Bytes> encode_sh_float32(const RadianceSh& sh);
std::array<std::uint8_t, kShHalfBytes> encode_sh_half(const RadianceSh& sh);
std::array<std::uint8_t, kShCompact32Bytes> encode_sh_compact32(const RadianceSh& sh);
RadianceSh decode_sh_float32(const std::array<std::uint8_t, kShFloat32Bytes>& bytes);
RadianceSh decode_sh_half(const std::array<std::uint8_t, kShHalfBytes>& bytes);
RadianceSh decode_sh_compact32(const std::array<std::uint8_t, kShCompact32Bytes>& bytes);

// Many probes at once: probe k is read from sh[k] and written to
// out[k * sh_encoded_size(e), +sh_encoded_size(e)). out.size() >= sh.size() * size (asserted).
void encode_sh_array(std::span<const RadianceSh> sh, ShEncoding e, std::span<std::uint8_t> out);
// The inverse: out.size() probes are read from in (in.size() >= out.size() * size, asserted).
void decode_sh_array(ShEncoding e, std::span<const std::uint8_t> in, std::span<RadianceSh> out);

// True when all 27 coefficients are finite (use it on probes read from untrusted files).
bool sh_all_finite(const RadianceSh& sh);

}  // namespace probekit
