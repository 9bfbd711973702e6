// RGB9E5 shared-exponent encoding and decoding: scalar reference and batched entry points.
// Source: GL EXT_texture_shared_exponent (the encoding algorithm), with round-half-to-even as
// DirectXMath's XMStoreFloat3SE.
#include "probekit/hdr/rgb9e5.h"

#include <bit>
#include <cmath>

#include "codec_batch.h"
#include "kernels.h"
#include "round.h"

namespace probekit {
namespace {

// Clamp to [0, 65408] with NaN -> 0 (written as the AVX2 max/min so both paths agree).
float clamp_channel(float x) {
  const float c = x > 0.0f ? x : 0.0f;
  return c < kRgb9e5Max ? c : kRgb9e5Max;
}

// 2^k for k in [-126, 127], built from the exponent bits (exact, no libm).
float pow2(int k) { return std::bit_cast<float>(static_cast<std::uint32_t>(k + 127) << 23); }

}  // namespace

std::uint32_t encode_rgb9e5(const Vec3& rgb) {
  const float r = clamp_channel(rgb.x);
  const float g = clamp_channel(rgb.y);
  const float b = clamp_channel(rgb.z);
  const float max_c = r > g ? (r > b ? r : b) : (g > b ? g : b);

  // floor(log2(max_c)) from the exponent field; zero and float denormals give -127, below the
  // -16 floor anyway.
  int exp_floor = static_cast<int>(std::bit_cast<std::uint32_t>(max_c) >> 23) - 127;
  exp_floor = exp_floor > -16 ? exp_floor : -16;
  int exp_shared = exp_floor + 16;      // 0..31
  float scale = pow2(24 - exp_shared);  // 1 / quantum; exact multiplications below
  if (detail::round_small(max_c * scale) == 512.0f) {
    ++exp_shared;
    scale *= 0.5f;
  }
  const auto rm = static_cast<std::uint32_t>(detail::round_small(r * scale));
  const auto gm = static_cast<std::uint32_t>(detail::round_small(g * scale));
  const auto bm = static_cast<std::uint32_t>(detail::round_small(b * scale));
  return rm | (gm << 9) | (bm << 18) | (static_cast<std::uint32_t>(exp_shared) << 27);
}

Vec3 decode_rgb9e5(std::uint32_t packed) {
  const float quantum = pow2(static_cast<int>(packed >> 27) - 24);
  return {static_cast<float>(packed & 0x1ffu) * quantum, static_cast<float>((packed >> 9) & 0x1ffu) * quantum,
          static_cast<float>((packed >> 18) & 0x1ffu) * quantum};
}

void encode_rgb9e5(std::span<const float> rgb, std::span<std::uint32_t> packed, KernelChoice kernels) {
  detail::encode_batch(
      rgb, packed, PROBEKIT_AVX2_KERNEL(detail::encode_rgb9e5_avx2), [](const Vec3& c) { return encode_rgb9e5(c); },
      kernels);
}

void decode_rgb9e5(std::span<const std::uint32_t> packed, std::span<float> rgb, KernelChoice kernels) {
  detail::decode_batch(
      packed, rgb, PROBEKIT_AVX2_KERNEL(detail::decode_rgb9e5_avx2), [](std::uint32_t p) { return decode_rgb9e5(p); },
      kernels);
}

}  // namespace probekit
