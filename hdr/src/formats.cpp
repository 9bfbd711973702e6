// The HDR format property table and the uniform codec dispatch.
#include "probekit/hdr/formats.h"

#include <array>

#include "probekit/hdr/7e3.h"
#include "probekit/hdr/logluv.h"
#include "probekit/hdr/ps3luv.h"
#include "probekit/hdr/r11g11b10f.h"
#include "probekit/hdr/rgb9e5.h"
#include "probekit/hdr/rgbe.h"
#include "probekit/hdr/rgbm.h"
#include "probekit/hdr/srgb.h"
#include "probekit/hdr/ward_logluv.h"
#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/half.h"

namespace probekit {
namespace {

constexpr std::array<HdrFormatInfo, kHdrFormatCount> kTable = {{
    {HdrFormat::srgb8, "srgb8", "sRGB8", "R8G8B8A8_UNORM_SRGB", 32, 1.0f, 3.0352698e-4f,
     "half a code in sRGB units (0.6% linear above 0.02)", Support::yes, Support::yes, 0, 1.0f / 64,
     "free (sRGB sampler and render-target conversion)",
     "no headroom above 1: the LDR baseline; colour must be tone-mapped before the write"},
    {HdrFormat::rgbm, "rgbm", "RGBM", "R8G8B8A8_UNORM (linear, range 6)", 32, 6.0f, 9.2272203e-5f,
     "half a step per channel, a step for the largest; step <= (max + range/255) / 255", Support::no, Support::limited,
     2, 1.0f / 16, "2 multiplies (M * range, then the colour)",
     "cheap decode, fixed range: darks of a bright pixel are coarse, nothing above the range"},
    {HdrFormat::rgbm_gamma, "rgbm-gamma", "RGBM gamma", "R8G8B8A8_UNORM (sqrt, range 6)", 32, 36.0f, 8.5141594e-9f,
     "the RGBM bound on sqrt(colour)", Support::no, Support::limited, 3, 1.0f / 16, "2 multiplies and a square (x * x)",
     "more range and better darks than linear RGBM for one more multiply"},
    {HdrFormat::logluv, "logluv", "LogLuv", "R8G8B8A8_UNORM", 32, 1.8446744e19f, 5.4283548e-20f,
     "luminance 0.068%, u' 1/1500, v' 1/1200", Support::no, Support::no, 14, 1.0f, "exp2, a divide and a 3x3 matrix",
     "2^128 range at uniform precision; no blending (particles, decals) and no filtering"},
    {HdrFormat::ward_logluv, "ward-logluv", "Ward LogLuv32", "R32_UINT", 32, 1.8446744e19f, 5.4430726e-20f,
     "luminance 0.135%, u'v' 1/820", Support::no, Support::no, 20, 1.0f,
     "integer unpack, exp2, a divide and a 3x3 matrix",
     "the TIFF file layout: coarser than the game variant and needs integer unpacking"},
    {HdrFormat::ps3luv, "ps3luv", "PS3Luv", "R8G8B8A8_UNORM", 32, kPs3LuvMaxLuminance, 1.4901161e-8f,
     "|dY| <= 2^-14 (2 sqrt(Y) + 2^-14); u' 1/1500, v' 1/1200", Support::no, Support::no, 10, 1.0f / 16,
     "a multiply and a square for Y, a divide and a 3x3 matrix (no exp2)",
     "LogLuv without exp2: fine highlights, banded darks unless pre-exposed; max 64"},
    {HdrFormat::r10g10b10_7e3, "7e3", "7e3", "R10G10B10_7E3_A2_FLOAT (Xbox 360)", 32, k7e3Max, 0x1p-9f,
     "1/256 relative above 0.25, 2^-10 absolute below", Support::yes, Support::yes, 0, 0.25f, "free (hardware)",
     "blendable and filterable, but only 3 stops of normal range below 31.875: needs pre-exposure"},
    {HdrFormat::r11g11b10f, "r11g11b10f", "R11G11B10F", "R11G11B10_FLOAT", 32, kFloat11Max, 0x1p-20f,
     "1/128 relative (R, G) and 1/64 (B) above 2^-14", Support::yes, Support::yes, 0, 1.0f, "free (hardware)",
     "the usual 32-bit HDR target: blendable, filterable, 2^30 range; blue has one bit less"},
    {HdrFormat::rgb9e5, "rgb9e5", "RGB9E5", "R9G9B9E5_SHAREDEXP", 32, kRgb9e5Max, 0x1p-24f,
     "max(r, g, b) / 512 per channel", Support::no, Support::yes, 0, 1.0f,
     "free when sampled; not a render target on most hardware",
     "best 32-bit precision for textures and probes; cannot be rendered or blended into"},
    {HdrFormat::rgba16f, "rgba16f", "RGBA16F", "R16G16B16A16_FLOAT", 64, 65504.0f, 0x1p-24f,
     "2^-11 relative above 2^-14", Support::yes, Support::yes, 0, 1.0f, "free (hardware)",
     "the reference: every property, at twice the bandwidth and memory"},
    {HdrFormat::rgbe, "rgbe", "RGBE", "R8G8B8A8_UNORM (Radiance .hdr pixels)", 32, 0x1.fffffep126f, 1e-32f,
     "max(r, g, b) / 256 per channel", Support::no, Support::no, 4, 1.0f,
     "an exp2 of the exponent byte and 3 multiplies",
     "the .hdr file format: huge range, 8-bit mantissas relative to the brightest channel"},
}};

// RGBA16F through the batched half conversion, in chunks (the words hold 4 halves per pixel).
void encode_rgba16f(std::span<const float> rgb, std::span<std::uint32_t> words, KernelChoice kernels) {
  constexpr std::size_t kChunk = 256;
  std::array<float, kChunk * 4> rgba{};
  std::array<std::uint16_t, kChunk * 4> halves{};
  const std::size_t pixels = rgb.size() / 3;
  for (std::size_t start = 0; start < pixels; start += kChunk) {
    const std::size_t n = pixels - start < kChunk ? pixels - start : kChunk;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < 3; ++c) rgba[4 * i + c] = rgb[3 * (start + i) + c];
      rgba[4 * i + 3] = 1.0f;
    }
    float_to_half_batch(std::span<const float>(rgba.data(), 4 * n), std::span<std::uint16_t>(halves.data(), 4 * n),
                        kernels);
    for (std::size_t i = 0; i < n; ++i) {
      words[2 * (start + i)] = halves[4 * i] | (static_cast<std::uint32_t>(halves[4 * i + 1]) << 16);
      words[2 * (start + i) + 1] = halves[4 * i + 2] | (static_cast<std::uint32_t>(halves[4 * i + 3]) << 16);
    }
  }
}

void decode_rgba16f(std::span<const std::uint32_t> words, std::span<float> rgb, KernelChoice kernels) {
  constexpr std::size_t kChunk = 256;
  std::array<std::uint16_t, kChunk * 4> halves{};
  std::array<float, kChunk * 4> rgba{};
  const std::size_t pixels = rgb.size() / 3;
  for (std::size_t start = 0; start < pixels; start += kChunk) {
    const std::size_t n = pixels - start < kChunk ? pixels - start : kChunk;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t w0 = words[2 * (start + i)], w1 = words[2 * (start + i) + 1];
      halves[4 * i] = static_cast<std::uint16_t>(w0 & 0xffffu);
      halves[4 * i + 1] = static_cast<std::uint16_t>(w0 >> 16);
      halves[4 * i + 2] = static_cast<std::uint16_t>(w1 & 0xffffu);
      halves[4 * i + 3] = static_cast<std::uint16_t>(w1 >> 16);
    }
    half_to_float_batch(std::span<const std::uint16_t>(halves.data(), 4 * n), std::span<float>(rgba.data(), 4 * n),
                        kernels);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < 3; ++c) rgb[3 * (start + i) + c] = rgba[4 * i + c];
    }
  }
}

}  // namespace

std::span<const HdrFormatInfo> hdr_format_table() { return kTable; }

const HdrFormatInfo& hdr_format_info(HdrFormat format) {
  const auto i = static_cast<std::size_t>(format);
  PROBEKIT_ASSERT(i < kTable.size(), "unknown HdrFormat");
  return kTable[i];
}

std::string_view to_string(HdrFormat format) { return hdr_format_info(format).name; }

std::optional<HdrFormat> hdr_format_from_string(std::string_view name) {
  for (const HdrFormatInfo& info : kTable) {
    if (info.name == name) return info.format;
  }
  return std::nullopt;
}

std::string_view to_string(Support support) {
  switch (support) {
    case Support::yes: return "yes";
    case Support::limited: return "limited";
    case Support::no: return "no";
  }
  return "?";
}

std::size_t words_per_pixel(HdrFormat format) { return format == HdrFormat::rgba16f ? 2 : 1; }

void hdr_encode(HdrFormat format, std::span<const float> rgb, std::span<std::uint32_t> words, KernelChoice kernels) {
  PROBEKIT_ASSERT(rgb.size() % 3 == 0 && words.size() == rgb.size() / 3 * words_per_pixel(format),
                  "words must hold words_per_pixel(format) per rgb pixel");
  switch (format) {
    case HdrFormat::srgb8: encode_srgb8(rgb, words, kernels); return;
    case HdrFormat::rgbm: encode_rgbm(rgb, words, kRgbmDefaultRange, kernels); return;
    case HdrFormat::rgbm_gamma: encode_rgbm_gamma(rgb, words, kRgbmDefaultRange, kernels); return;
    case HdrFormat::logluv: encode_logluv(rgb, words, kernels); return;
    case HdrFormat::ward_logluv: encode_ward_logluv(rgb, words, kernels); return;
    case HdrFormat::ps3luv: encode_ps3luv(rgb, words, kernels); return;
    case HdrFormat::r10g10b10_7e3: encode_7e3(rgb, words, kernels); return;
    case HdrFormat::r11g11b10f: encode_r11g11b10f(rgb, words, kernels); return;
    case HdrFormat::rgb9e5: encode_rgb9e5(rgb, words, kernels); return;
    case HdrFormat::rgba16f: encode_rgba16f(rgb, words, kernels); return;
    case HdrFormat::rgbe: encode_rgbe(rgb, words, kernels); return;
  }
  PROBEKIT_ASSERT(false, "unknown HdrFormat");
}

void hdr_decode(HdrFormat format, std::span<const std::uint32_t> words, std::span<float> rgb, KernelChoice kernels) {
  PROBEKIT_ASSERT(rgb.size() % 3 == 0 && words.size() == rgb.size() / 3 * words_per_pixel(format),
                  "words must hold words_per_pixel(format) per rgb pixel");
  switch (format) {
    case HdrFormat::srgb8: decode_srgb8(words, rgb, kernels); return;
    case HdrFormat::rgbm: decode_rgbm(words, rgb, kRgbmDefaultRange, kernels); return;
    case HdrFormat::rgbm_gamma: decode_rgbm_gamma(words, rgb, kRgbmDefaultRange, kernels); return;
    case HdrFormat::logluv: decode_logluv(words, rgb, kernels); return;
    case HdrFormat::ward_logluv: decode_ward_logluv(words, rgb, kernels); return;
    case HdrFormat::ps3luv: decode_ps3luv(words, rgb, kernels); return;
    case HdrFormat::r10g10b10_7e3: decode_7e3(words, rgb, kernels); return;
    case HdrFormat::r11g11b10f: decode_r11g11b10f(words, rgb, kernels); return;
    case HdrFormat::rgb9e5: decode_rgb9e5(words, rgb, kernels); return;
    case HdrFormat::rgba16f: decode_rgba16f(words, rgb, kernels); return;
    case HdrFormat::rgbe: decode_rgbe(words, rgb, kernels); return;
  }
  PROBEKIT_ASSERT(false, "unknown HdrFormat");
}

}  // namespace probekit
