// Test helpers for the HDR codec tests: the scalar reference of every format behind one
// signature, input generators with the edge values, and a switch between the SIMD and
// portable paths.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/hdr/7e3.h"
#include "probekit/hdr/formats.h"
#include "probekit/hdr/logluv.h"
#include "probekit/hdr/ps3luv.h"
#include "probekit/hdr/r11g11b10f.h"
#include "probekit/hdr/rgb9e5.h"
#include "probekit/hdr/rgbe.h"
#include "probekit/hdr/rgbm.h"
#include "probekit/hdr/srgb.h"
#include "probekit/hdr/ward_logluv.h"
#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/half.h"

namespace probekit::hdr_test {

inline std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }

// The scalar reference of a format as words (1 or 2 per pixel).
inline std::vector<std::uint32_t> scalar_encode(HdrFormat f, const Vec3& c) {
  switch (f) {
    case HdrFormat::srgb8: return {encode_srgb8(c)};
    case HdrFormat::rgbm: return {encode_rgbm(c)};
    case HdrFormat::rgbm_gamma: return {encode_rgbm_gamma(c)};
    case HdrFormat::logluv: return {encode_logluv(c)};
    case HdrFormat::ward_logluv: return {encode_ward_logluv(c)};
    case HdrFormat::ps3luv: return {encode_ps3luv(c)};
    case HdrFormat::r10g10b10_7e3: return {encode_7e3(c)};
    case HdrFormat::r11g11b10f: return {encode_r11g11b10f(c)};
    case HdrFormat::rgb9e5: return {encode_rgb9e5(c)};
    case HdrFormat::rgbe: return {encode_rgbe(c)};
    case HdrFormat::rgba16f:
      return {float_to_half(c.x) | (std::uint32_t{float_to_half(c.y)} << 16),
              float_to_half(c.z) | (std::uint32_t{float_to_half(1.0f)} << 16)};
  }
  return {};
}

inline Vec3 scalar_decode(HdrFormat f, const std::uint32_t* w) {
  switch (f) {
    case HdrFormat::srgb8: return decode_srgb8(w[0]);
    case HdrFormat::rgbm: return decode_rgbm(w[0]);
    case HdrFormat::rgbm_gamma: return decode_rgbm_gamma(w[0]);
    case HdrFormat::logluv: return decode_logluv(w[0]);
    case HdrFormat::ward_logluv: return decode_ward_logluv(w[0]);
    case HdrFormat::ps3luv: return decode_ps3luv(w[0]);
    case HdrFormat::r10g10b10_7e3: return decode_7e3(w[0]);
    case HdrFormat::r11g11b10f: return decode_r11g11b10f(w[0]);
    case HdrFormat::rgb9e5: return decode_rgb9e5(w[0]);
    case HdrFormat::rgbe: return decode_rgbe(w[0]);
    case HdrFormat::rgba16f:
      return {half_to_float(static_cast<std::uint16_t>(w[0] & 0xffff)),
              half_to_float(static_cast<std::uint16_t>(w[0] >> 16)),
              half_to_float(static_cast<std::uint16_t>(w[1] & 0xffff))};
  }
  return {};
}

inline Vec3 round_trip(HdrFormat f, const Vec3& c) { return scalar_decode(f, scalar_encode(f, c).data()); }

inline std::vector<HdrFormat> all_formats() {
  std::vector<HdrFormat> out;
  for (int i = 0; i < kHdrFormatCount; ++i) out.push_back(static_cast<HdrFormat>(i));
  return out;
}

inline std::string format_name(HdrFormat f) { return std::string(to_string(f)); }

// Values every codec must handle: signed zeros, NaNs with payloads, infinities, denormals,
// huge and negative numbers, and each format's limits and ties.
inline std::vector<float> edge_values() {
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> v = {0.0f,
                          -0.0f,
                          inf,
                          -inf,
                          std::numeric_limits<float>::quiet_NaN(),
                          std::bit_cast<float>(0x7f800001u),
                          std::bit_cast<float>(0xffc00000u),
                          std::bit_cast<float>(0x7fbfffffu),
                          std::numeric_limits<float>::denorm_min(),
                          std::numeric_limits<float>::min(),
                          std::numeric_limits<float>::max(),
                          -std::numeric_limits<float>::max(),
                          -1.0f,
                          -1e-30f,
                          1.0f,
                          0.5f,
                          0.25f,
                          1e-32f,
                          0x1p-64f,
                          0x1p64f,
                          0x1p-20f,
                          0x1p-21f,
                          0x1p-14f,
                          0x1p-9f,
                          0x1p-10f,
                          0x1p-24f,
                          0x1p-25f,
                          31.875f,
                          31.9375f,
                          32.0f,
                          63.998f,
                          64.0f,
                          65024.0f,
                          65280.0f,
                          64512.0f,
                          65408.0f,
                          65504.0f,
                          65520.0f,
                          6.0f,
                          36.0f,
                          1e6f,
                          1e30f,
                          0x1.fffffep126f,
                          0x1p127f,
                          0.0031308f,
                          0.04045f};
  std::vector<float> out;
  for (float x : v) {
    out.push_back(x);
    if (std::isfinite(x)) {
      out.push_back(std::nextafter(x, inf));
      out.push_back(std::nextafter(x, -inf));
    }
  }
  return out;
}

// Interleaved RGB test pixels: edge values in every channel arrangement, a log sweep of greys
// and coloured pixels, and random bit patterns. Deterministic.
inline std::vector<float> test_pixels(std::size_t random_count = 4000) {
  std::vector<float> rgb;
  const std::vector<float> edges = edge_values();
  for (float e : edges) {
    for (const Vec3& c : {Vec3{e, e, e}, Vec3{e, 0, 0}, Vec3{0, e, 0}, Vec3{0, 0, e}, Vec3{e, 1, 0.5f},
                          Vec3{0.5f, e, 1}, Vec3{1, 0.5f, e}}) {
      rgb.insert(rgb.end(), {c.x, c.y, c.z});
    }
  }
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (std::size_t i = 0; i < random_count; ++i) {
    const float y = std::exp2(-40.0f + 70.0f * unit(rng));
    rgb.insert(rgb.end(), {y, y * unit(rng), y * unit(rng)});
    std::uint32_t r[3] = {static_cast<std::uint32_t>(rng()), static_cast<std::uint32_t>(rng()),
                          static_cast<std::uint32_t>(rng())};
    rgb.insert(rgb.end(), {std::bit_cast<float>(r[0]), std::bit_cast<float>(r[1]), std::bit_cast<float>(r[2])});
  }
  for (int i = 0; i <= 4096; ++i) {
    const float y = std::exp2(-30.0f + 50.0f * static_cast<float>(i) / 4096.0f);
    rgb.insert(rgb.end(), {y, y, y});
  }
  rgb.insert(rgb.end(), {0.1f, 0.2f, 0.3f});  // 3 * (odd count): leaves a tail for the kernels
  return rgb;
}

// Runs body(kernels) with the SIMD kernels (where this CPU has them) and again with the portable
// ones; body passes kernels on to the functions it tests.
template <class Body>
void for_both_paths(Body body) {
  for (const KernelChoice kernels : {KernelChoice::automatic, KernelChoice::portable}) {
    SCOPED_TRACE(kernels == KernelChoice::portable ? "portable kernels" : "automatic kernels");
    body(kernels);
  }
}

inline float luminance_of(const Vec3& c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

}  // namespace probekit::hdr_test
