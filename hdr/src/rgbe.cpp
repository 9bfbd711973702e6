// RGBE (Radiance) encoding and decoding: scalar reference and batched entry points. Source:
// Greg Ward, Radiance's color.c (float2rgbe / rgbe2float with the +0.5 bin centre), rewritten
// with power-of-two scales so every step but the floor is exact.
#include "probekit/hdr/rgbe.h"

#include <bit>
#include <cmath>

#include "codec_batch.h"
#include "kernels.h"
#include "round.h"

namespace probekit {
namespace {

constexpr float kMaxInput = 0x1.fffffep126f;  // the largest float below 2^127
constexpr float kBlack = 1e-32f;              // Radiance's threshold

float clamp_in(float x) {
  const float c = x > 0.0f ? x : 0.0f;
  return c < kMaxInput ? c : kMaxInput;
}

}  // namespace

std::uint32_t encode_rgbe(const Vec3& rgb) {
  const float r = clamp_in(rgb.x), g = clamp_in(rgb.y), b = clamp_in(rgb.z);
  const float m = r > g ? (r > b ? r : b) : (g > b ? g : b);
  if (!(m >= kBlack)) return 0;
  // frexp's exponent from the bits: m in [2^(e-1), 2^e) with e = biased exponent - 126.
  const int e = static_cast<int>(std::bit_cast<std::uint32_t>(m) >> 23) - 126;          // -106..127
  const float scale = std::bit_cast<float>(static_cast<std::uint32_t>(135 - e) << 23);  // 2^(8-e)
  const auto rc = static_cast<std::uint32_t>(detail::floor_small(r * scale));
  const auto gc = static_cast<std::uint32_t>(detail::floor_small(g * scale));
  const auto bc = static_cast<std::uint32_t>(detail::floor_small(b * scale));
  return rc | (gc << 8) | (bc << 16) | (static_cast<std::uint32_t>(e + 128) << 24);
}

Vec3 decode_rgbe(std::uint32_t packed) {
  const std::uint32_t big_e = packed >> 24;
  if (big_e == 0) return {};
  // (code + 0.5) * 2^(E-136) = (2 code + 1) * 2^(E-137), as two normal powers of two so that the
  // first product is exact and the second rounds only into the denormals.
  const std::uint32_t half_e = big_e >> 1;                                     // 0..127
  const float s1 = std::bit_cast<float>((half_e + 127u - 68u) << 23);          // 2^(half_e - 68)
  const float s2 = std::bit_cast<float>((big_e - half_e + 127u - 69u) << 23);  // 2^(E - half_e - 69)
  const auto channel = [&](std::uint32_t code) { return (static_cast<float>(2u * code + 1u) * s1) * s2; };
  return {channel(packed & 0xffu), channel((packed >> 8) & 0xffu), channel((packed >> 16) & 0xffu)};
}

void encode_rgbe(std::span<const float> rgb, std::span<std::uint32_t> packed, KernelChoice kernels) {
  detail::encode_batch(
      rgb, packed, PROBEKIT_AVX2_KERNEL(detail::encode_rgbe_avx2), [](const Vec3& c) { return encode_rgbe(c); },
      kernels);
}

void decode_rgbe(std::span<const std::uint32_t> packed, std::span<float> rgb, KernelChoice kernels) {
  detail::decode_batch(
      packed, rgb, PROBEKIT_AVX2_KERNEL(detail::decode_rgbe_avx2), [](std::uint32_t p) { return decode_rgbe(p); },
      kernels);
}

}  // namespace probekit
