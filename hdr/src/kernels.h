// Private: the AVX2/F16C HDR codec kernels (hdr_*_avx2.cpp) and the constants they share with
// the scalar references in hdr_*.cpp.
//
// Every kernel processes the largest multiple of 8 pixels (or values) not above count and
// returns how many it did; codec_batch.h calls them and finishes the tail with the scalar
// reference. Call a kernel only when cpu_features().avx2 (or .f16c for the half ones) is true.
// The results equal the scalar reference bit for bit; hdr/tests check it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace probekit::detail {

// sRGB: bucket tables (see hdr/src/srgb.cpp). base/threshold have kSrgbBuckets entries.
inline constexpr std::uint32_t kSrgbBucketFirstBits = 0x39000000u;  // 2^-13
inline constexpr int kSrgbBucketShift = 16;                         // 7 mantissa bits per bucket
inline constexpr int kSrgbBuckets = 13 * 128 + 1;                   // 2^-13 .. 1.0 inclusive
std::size_t encode_srgb8_avx2(const float* rgb, std::uint32_t* out, std::size_t count, const std::int32_t* base,
                              const float* threshold);
std::size_t decode_srgb8_avx2(const std::uint32_t* in, float* rgb, std::size_t count, const float* table256);

// RGBM. mult_step = range / 255 (the multiplier's step), inv_mult_step = 255 / range,
// decode_scale = range / (255 * 255): value = code * (m * decode_scale).
struct RgbmConstants {
  float max_input;      // inputs (after the gamma square root, if any) are clamped to [0, max_input]
  float inv_mult_step;  // 255 / range
  float decode_scale;   // range / 65025
};
std::size_t encode_rgbm_avx2(const float* rgb, std::uint32_t* out, std::size_t count, const RgbmConstants& k,
                             bool gamma);
std::size_t decode_rgbm_avx2(const std::uint32_t* in, float* rgb, std::size_t count, const RgbmConstants& k,
                             bool gamma);

// LogLuv family (LogLuv, Ward LogLuv32, PS3Luv): colour space and chroma constants shared by the
// scalar references and the kernels. Built once from the double-precision matrices in
// hdr/src/logluv.cpp.
struct LuvConstants {
  float y[3];                           // luminance Y from linear Rec.709 RGB (DESIGN.md's weights)
  float u[3];                           // 4X
  float v[3];                           // 9Y
  float d[3];                           // X + 15Y + 3Z, so u' = 4X / d and v' = 9Y / d (CIE 1976)
  float rgb_from_xyz[9];                // row-major inverse of the RGB -> XYZ matrix
  float u0, v0;                         // LogLuv / PS3Luv chroma offsets (see below)
  std::uint32_t logluv_neutral_chroma;  // u and v codes of the D65 white (bits 0-15), for black
  std::uint32_t ward_neutral_chroma;    // Ward's ue << 8 | ve of the D65 white
};
const LuvConstants& luv_constants();

// Chroma quantisation of LogLuv and PS3Luv: the u'v' box around the Rec.709 gamut, 255 steps
// of 1/750 in u' and 1/600 in v' from the offsets LuvConstants::u0 and v0 (about 0.1205 and
// 0.1500, placed so that the D65 white falls exactly on a code and greys decode neutral).
inline constexpr float kLuvUScale = 750.0f;
inline constexpr float kLuvUStep = 1.0f / 750.0f;
inline constexpr float kLuvVScale = 600.0f;
inline constexpr float kLuvVStep = 1.0f / 600.0f;
// Ward's 8-bit u'v' scale (libtiff UVSCALE): ue = floor(410 u'), decoded at the bin centre.
inline constexpr float kWardUvScale = 410.0f;
inline constexpr float kWardUvStep = 1.0f / 410.0f;
// Channels are clamped to [0, 2^70] before the colour transform: it keeps X + 15Y + 3Z finite,
// and stays above every channel a decoded word can hold (luminance saturates at 2^64, and a
// saturated blue has B = Y / 0.0722 < 2^68), so every decodable colour re-encodes.
inline constexpr float kLuvMaxInput = 0x1p70f;
// log2 on [sqrt(1/2), sqrt(2)) as 2/ln2 * atanh(t), t = (m - 1) / (m + 1): odd series to t^9,
// |error| < 2e-9 before float rounding (|t| <= 0.1716).
inline constexpr float kLog2C1 = 2.8853900817779268f;
inline constexpr float kLog2C3 = 0.96179669392597560f;
inline constexpr float kLog2C5 = 0.57707801635558536f;
inline constexpr float kLog2C7 = 0.41219858311113240f;
inline constexpr float kLog2C9 = 0.32059889797532520f;
inline constexpr float kSqrt2 = 1.41421356f;

std::size_t encode_logluv_avx2(const float* rgb, std::uint32_t* out, std::size_t count);
std::size_t decode_logluv_avx2(const std::uint32_t* in, float* rgb, std::size_t count, const float* exp2_table512);
std::size_t encode_ward_logluv_avx2(const float* rgb, std::uint32_t* out, std::size_t count);
std::size_t decode_ward_logluv_avx2(const std::uint32_t* in, float* rgb, std::size_t count, const float* exp2_table256);
std::size_t encode_ps3luv_avx2(const float* rgb, std::uint32_t* out, std::size_t count);
std::size_t decode_ps3luv_avx2(const std::uint32_t* in, float* rgb, std::size_t count);

// Small floats and shared exponents.
std::size_t encode_7e3_avx2(const float* rgb, std::uint32_t* out, std::size_t count);
std::size_t decode_7e3_avx2(const std::uint32_t* in, float* rgb, std::size_t count);
std::size_t encode_r11g11b10f_avx2(const float* rgb, std::uint32_t* out, std::size_t count);
std::size_t decode_r11g11b10f_avx2(const std::uint32_t* in, float* rgb, std::size_t count);
std::size_t encode_rgb9e5_avx2(const float* rgb, std::uint32_t* out, std::size_t count);
std::size_t decode_rgb9e5_avx2(const std::uint32_t* in, float* rgb, std::size_t count);
std::size_t encode_rgbe_avx2(const float* rgb, std::uint32_t* out, std::size_t count);
std::size_t decode_rgbe_avx2(const std::uint32_t* in, float* rgb, std::size_t count);

}  // namespace probekit::detail
