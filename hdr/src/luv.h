// Private: scalar steps shared by the LogLuv, Ward LogLuv32 and PS3Luv references. Portable
// translation units only (never include from an *_avx2.cpp: these are inline functions with
// external linkage). Each step is written in the exact operation order of its AVX2 twin in
// hdr/src/luv_avx2.h, so the two paths round identically.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

#include "kernels.h"
#include "probekit/runtime/core/math.h"
#include "round.h"

namespace probekit::detail {

inline float luv_clamp_input(float x) {
  const float c = x > 0.0f ? x : 0.0f;  // NaN -> 0
  return c < kLuvMaxInput ? c : kLuvMaxInput;
}

struct LuvSums {
  float y, u, v, d;  // Y, 4X, 9Y, X + 15Y + 3Z
};

inline float dot3(const float* k, float r, float g, float b) { return (k[0] * r + k[1] * g) + k[2] * b; }

inline LuvSums luv_sums(const LuvConstants& k, const Vec3& rgb) {
  const float r = luv_clamp_input(rgb.x), g = luv_clamp_input(rgb.y), b = luv_clamp_input(rgb.z);
  return {dot3(k.y, r, g, b), dot3(k.u, r, g, b), dot3(k.v, r, g, b), dot3(k.d, r, g, b)};
}

// Splits y > 0 into e + log2(m) with m in [sqrt(1/2), sqrt(2)); returns log2(m) in [-0.5, 0.5).
// For y = 0 or a float denormal e is -127 or so, far below every format's range.
inline float log2_split(float y, int& e) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(y);
  e = static_cast<int>(bits >> 23) - 127;
  float m = std::bit_cast<float>((bits & 0x7fffffu) | 0x3f800000u);
  if (m > kSqrt2) {
    m = m * 0.5f;
    e += 1;
  }
  const float t = (m - 1.0f) / (m + 1.0f);
  const float t2 = t * t;
  return t * (kLog2C1 + t2 * (kLog2C3 + t2 * (kLog2C5 + t2 * (kLog2C7 + t2 * kLog2C9))));
}

inline std::uint32_t round_code(float x, float hi) {
  float c = round_small(x);
  c = c > 0.0f ? c : 0.0f;
  c = c < hi ? c : hi;
  return static_cast<std::uint32_t>(c);
}

inline std::uint32_t floor_code(float x, float hi) {
  float c = floor_small(x);
  c = c > 0.0f ? c : 0.0f;
  c = c < hi ? c : hi;
  return static_cast<std::uint32_t>(c);
}

// LogLuv / PS3Luv chroma: u code in bits 0-7, v code in bits 8-15.
inline std::uint32_t luv_chroma_code(const LuvConstants& k, const LuvSums& s) {
  const float u = s.u / s.d;
  const float v = s.v / s.d;
  return round_code((u - k.u0) * kLuvUScale, 255.0f) | (round_code((v - k.v0) * kLuvVScale, 255.0f) << 8);
}

// Y and (u', v') -> linear RGB, negatives clamped to 0.
inline Vec3 rgb_from_y_uv(const LuvConstants& k, float y, float u, float v) {
  const float a = y / (4.0f * v);
  const float x = (9.0f * u) * a;
  const float z = ((12.0f - 3.0f * u) - 20.0f * v) * a;
  const float* m = k.rgb_from_xyz;
  const float r = dot3(m, x, y, z), g = dot3(m + 3, x, y, z), b = dot3(m + 6, x, y, z);
  return {r > 0.0f ? r : 0.0f, g > 0.0f ? g : 0.0f, b > 0.0f ? b : 0.0f};
}

inline Vec3 rgb_from_y_luv_chroma(const LuvConstants& k, float y, std::uint32_t chroma) {
  const float u = static_cast<float>(chroma & 0xffu) * kLuvUStep + k.u0;
  const float v = static_cast<float>((chroma >> 8) & 0xffu) * kLuvVStep + k.v0;
  return rgb_from_y_uv(k, y, u, v);
}

}  // namespace probekit::detail
