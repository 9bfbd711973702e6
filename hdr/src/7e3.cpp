// 7e3 (Xbox 360 R10G10B10_7E3_A2) encoding and decoding: scalar reference and batched entry
// points. Sources: the Xbox 360 render-target format as documented by DirectXTex
// (FloatTo7e3/FloatFrom7e3, whose clamp rules we follow, with exact rounding).
#include "probekit/hdr/7e3.h"

#include <bit>
#include <cmath>

#include "codec_batch.h"
#include "kernels.h"
#include "round.h"

namespace probekit {

std::uint32_t encode_7e3_channel(float value) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(value);
  if ((bits & 0x80000000u) != 0) return 0;  // negative, -0, -Inf, -NaN
  if (!(value <= k7e3Max)) return 0x3ffu;   // above the range, +Inf, +NaN
  if (value < 0.25f) {
    // Adding 2^14 makes the float unit place 2^-9 (the denormal step): the addition rounds to
    // the nearest step, ties to even. Code 128 is the smallest normal (e = 1, m = 0).
    return std::bit_cast<std::uint32_t>(value + 16384.0f) - std::bit_cast<std::uint32_t>(16384.0f);
  }
  // Normal: exponent 127 -> 3 (subtract 124 << 23), drop 16 mantissa bits rounding to even.
  // 31.875 itself is exact, so the carry never leaves the 10 bits.
  const std::uint32_t rounded = bits + 0x7fffu + ((bits >> 16) & 1u);
  return (rounded - (124u << 23)) >> 16;
}

float decode_7e3_channel(std::uint32_t code) {
  code &= 0x3ffu;
  if ((code >> 7) == 0) return static_cast<float>(code) * 0x1p-9f;
  return std::bit_cast<float>((code << 16) + (124u << 23));
}

std::uint32_t encode_7e3(const Vec3& rgb, float alpha) {
  const float a = alpha > 0.0f ? (alpha < 1.0f ? alpha : 1.0f) : 0.0f;
  const auto a2 = static_cast<std::uint32_t>(detail::round_small(a * 3.0f));
  return encode_7e3_channel(rgb.x) | (encode_7e3_channel(rgb.y) << 10) | (encode_7e3_channel(rgb.z) << 20) | (a2 << 30);
}

Vec3 decode_7e3(std::uint32_t packed) {
  return {decode_7e3_channel(packed), decode_7e3_channel(packed >> 10), decode_7e3_channel(packed >> 20)};
}

float decode_7e3_alpha(std::uint32_t packed) { return static_cast<float>(packed >> 30) / 3.0f; }

void encode_7e3(std::span<const float> rgb, std::span<std::uint32_t> packed, KernelChoice kernels) {
  detail::encode_batch(
      rgb, packed, PROBEKIT_AVX2_KERNEL(detail::encode_7e3_avx2), [](const Vec3& c) { return encode_7e3(c); }, kernels);
}

void decode_7e3(std::span<const std::uint32_t> packed, std::span<float> rgb, KernelChoice kernels) {
  detail::decode_batch(
      packed, rgb, PROBEKIT_AVX2_KERNEL(detail::decode_7e3_avx2), [](std::uint32_t p) { return decode_7e3(p); },
      kernels);
}

}  // namespace probekit
