// The HDR render-target formats side by side: their properties as data (printed by
// `probekit hdr formats`, used by `probekit hdr report`) and one uniform encode/decode interface
// over the codecs in hdr/*.h and core/half.h.
//
// Storage of the uniform interface: words_per_pixel(format) little-endian uint32 words per
// pixel, the same words the codec's own header documents (1 for every 32-bit format; 2 for
// RGBA16F: R | G << 16, then B | A << 16, with A = 1.0). Encoding writes alpha as opaque where
// the format has an alpha channel; RGBM and RGBE use the default settings of their headers
// (range 6).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "probekit/runtime/core/cpu_features.h"

namespace probekit {

enum class HdrFormat : int {
  srgb8,          // hdr/srgb.h: RGBA8 sRGB, the LDR baseline
  rgbm,           // hdr/rgbm.h: RGBM, linear, range 6
  rgbm_gamma,     // hdr/rgbm.h: RGBM of sqrt(colour), range 6 (36 linear)
  logluv,         // hdr/logluv.h: 16-bit log2 luminance + u'v', RGBA8
  ward_logluv,    // hdr/ward_logluv.h: Ward's LogLuv32
  ps3luv,         // hdr/ps3luv.h: sqrt luminance in 3.13 fixed point + u'v'
  r10g10b10_7e3,  // hdr/7e3.h: Xbox 360 R10G10B10_7E3_A2
  r11g11b10f,     // hdr/r11g11b10f.h
  rgb9e5,         // hdr/rgb9e5.h: shared exponent
  rgba16f,        // core/half.h: RGBA16F (64 bits per pixel, the reference HDR target)
  rgbe,           // hdr/rgbe.h: Radiance RGBE
};
inline constexpr int kHdrFormatCount = 11;

// How well the hardware can alpha-blend into a target of this format.
enum class Support : int {
  yes,      // native blending / filtering of the decoded values
  limited,  // works approximately (see the notes)
  no,       // the encoded values cannot be blended or filtered meaningfully
};

struct HdrFormatInfo {
  HdrFormat format;
  std::string_view name;     // short, for command lines and file names: "r11g11b10f"
  std::string_view title;    // for tables and charts, short: "R11G11B10F"
  std::string_view storage;  // the API format it lives in
  int bits_per_pixel;
  float max_value;             // largest decodable channel value (linear)
  float min_positive;          // smallest positive decodable channel value (linear)
  std::string_view precision;  // the error bound of the codec's header, in words
  Support alpha_blending;
  Support bilinear_filtering;
  int decode_alu;                // approximate shader instructions to decode (0: free in hardware)
  float preferred_average;       // where pre-exposure should store the frame's average luminance
                                 // (PreExposureSettings::expected_exposure) for the least display
                                 // error, as measured on real images (docs/hdr.md,
                                 // "Pre-exposure"); 1 where it does not matter
  std::string_view decode_note;  // what the decode costs, in words
  std::string_view notes;        // one line on where it wins or loses
};

// All formats, in HdrFormat order.
std::span<const HdrFormatInfo> hdr_format_table();
const HdrFormatInfo& hdr_format_info(HdrFormat format);
// The table's short name ("r11g11b10f"), and back (case-sensitive) or nullopt.
std::string_view to_string(HdrFormat format);
std::optional<HdrFormat> hdr_format_from_string(std::string_view name);
std::string_view to_string(Support support);

std::size_t words_per_pixel(HdrFormat format);

// Uniform codec. rgb: 3 floats per pixel, interleaved; words: words_per_pixel(format) per pixel.
// Sizes must match (asserted); caller-owned, non-overlapping buffers. Bit-identical to the
// format's own batched functions. Safe on any input.
void hdr_encode(HdrFormat format, std::span<const float> rgb, std::span<std::uint32_t> words,
                KernelChoice kernels = KernelChoice::automatic);
void hdr_decode(HdrFormat format, std::span<const std::uint32_t> words, std::span<float> rgb,
                KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
