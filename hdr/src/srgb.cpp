// sRGB 8-bit encoding (IEC 61966-2-1) with exact rounding from tables, and decoding.
// The bucket + threshold scheme: a float's exponent and top 7 mantissa bits select a bucket in
// which the code can only take two values; one compare with the exact threshold picks it.
#include "probekit/hdr/srgb.h"

#include <array>
#include <bit>
#include <cmath>
#include <limits>

#include "codec_batch.h"
#include "kernels.h"
#include "probekit/runtime/core/assert.h"
#include "round.h"

namespace probekit {
namespace {

using detail::kSrgbBucketFirstBits;
using detail::kSrgbBuckets;
using detail::kSrgbBucketShift;

double oetf(double x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055; }
double eotf(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

// The definition: round(255 V(x)) in double, for x already in [0, 1].
int exact_code(float x) {
  const double v = std::floor(255.0 * oetf(static_cast<double>(x)) + 0.5);
  return v < 0.0 ? 0 : (v > 255.0 ? 255 : static_cast<int>(v));
}

struct SrgbTables {
  std::array<std::int32_t, kSrgbBuckets> base{};
  std::array<float, kSrgbBuckets> threshold{};
  std::array<float, 257> code_threshold{};  // [c]: smallest float with code >= c; [256] = +Inf
  std::array<float, 256> decode{};
};

SrgbTables build_tables() {
  SrgbTables t;
  t.code_threshold[0] = 0.0f;
  for (int c = 1; c <= 255; ++c) {
    // Binary search over the bit patterns of [0, 1] (monotonic in x).
    std::uint32_t lo = 0, hi = 0x3f800000u;
    while (lo < hi) {
      const std::uint32_t mid = lo + (hi - lo) / 2;
      if (exact_code(std::bit_cast<float>(mid)) >= c)
        hi = mid;
      else
        lo = mid + 1;
    }
    t.code_threshold[static_cast<std::size_t>(c)] = std::bit_cast<float>(lo);
  }
  t.code_threshold[256] = std::numeric_limits<float>::infinity();
  for (int b = 0; b < kSrgbBuckets; ++b) {
    const float first =
        std::bit_cast<float>(kSrgbBucketFirstBits + (static_cast<std::uint32_t>(b) << kSrgbBucketShift));
    const int code = exact_code(first);
    t.base[static_cast<std::size_t>(b)] = code;
    t.threshold[static_cast<std::size_t>(b)] = t.code_threshold[static_cast<std::size_t>(code + 1)];
  }
  for (int c = 0; c < 256; ++c) t.decode[static_cast<std::size_t>(c)] = static_cast<float>(eotf(c / 255.0));
  return t;
}

const SrgbTables& tables() {
  static const SrgbTables t = build_tables();
  return t;
}

std::uint32_t encode_channel(const SrgbTables& t, float x) {
  float c = x > 0.0f ? x : 0.0f;
  c = c < 1.0f ? c : 1.0f;
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(c);
  const std::size_t bucket = bits > kSrgbBucketFirstBits ? (bits - kSrgbBucketFirstBits) >> kSrgbBucketShift : 0;
  return static_cast<std::uint32_t>(t.base[bucket] + (c >= t.threshold[bucket] ? 1 : 0));
}

std::uint32_t encode_pixel(const SrgbTables& t, const Vec3& rgb, std::uint32_t alpha8) {
  return encode_channel(t, rgb.x) | (encode_channel(t, rgb.y) << 8) | (encode_channel(t, rgb.z) << 16) | (alpha8 << 24);
}

}  // namespace

float linear_to_srgb(float x) { return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f; }

float srgb_to_linear(float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); }

std::uint8_t linear_to_srgb8(float linear) { return static_cast<std::uint8_t>(encode_channel(tables(), linear)); }
float srgb8_to_linear(std::uint8_t code) { return tables().decode[code]; }

float srgb8_threshold(int code) {
  PROBEKIT_ASSERT(code >= 1 && code <= 255, "code must be in [1, 255]");
  return tables().code_threshold[static_cast<std::size_t>(code)];
}

std::uint32_t encode_srgb8(const Vec3& rgb, float alpha) {
  float a = alpha > 0.0f ? alpha : 0.0f;
  a = a < 1.0f ? a : 1.0f;
  return encode_pixel(tables(), rgb, static_cast<std::uint32_t>(detail::round_small(a * 255.0f)));
}

Vec3 decode_srgb8(std::uint32_t packed) {
  const auto& d = tables().decode;
  return {d[packed & 0xffu], d[(packed >> 8) & 0xffu], d[(packed >> 16) & 0xffu]};
}

float decode_srgb8_alpha(std::uint32_t packed) { return static_cast<float>(packed >> 24) / 255.0f; }

void encode_srgb8(std::span<const float> rgb, std::span<std::uint32_t> packed, KernelChoice kernels) {
  const SrgbTables& t = tables();
  const auto kernel = PROBEKIT_AVX2_KERNEL([&](const float* in, std::uint32_t* out, std::size_t count) {
    return detail::encode_srgb8_avx2(in, out, count, t.base.data(), t.threshold.data());
  });
  detail::encode_batch(
      rgb, packed, kernel, [&](const Vec3& c) { return encode_pixel(t, c, 255u); }, kernels);
}

void decode_srgb8(std::span<const std::uint32_t> packed, std::span<float> rgb, KernelChoice kernels) {
  const auto& d = tables().decode;
  const auto kernel = PROBEKIT_AVX2_KERNEL([&](const std::uint32_t* in, float* out, std::size_t count) {
    return detail::decode_srgb8_avx2(in, out, count, d.data());
  });
  detail::decode_batch(
      packed, rgb, kernel,
      [&](std::uint32_t p) {
        return Vec3{d[p & 0xffu], d[(p >> 8) & 0xffu], d[(p >> 16) & 0xffu]};
      },
      kernels);
}

}  // namespace probekit
