// RGBM (linear and gamma-2 variants) encoding and decoding: scalar reference and batched entry
// points. Source: Brian Karis, "RGBM color encoding" (2009), with the multiplier rounded up
// (ceil) so no channel needs a code above 255, and the channels then rounded to nearest.
#include "probekit/hdr/rgbm.h"

#include <cmath>

#include "codec_batch.h"
#include "kernels.h"
#include "probekit/runtime/core/assert.h"
#include "round.h"

namespace probekit {
namespace {

using detail::RgbmConstants;

RgbmConstants constants(float range, bool gamma) {
  PROBEKIT_ASSERT(range > 0.0f && range <= 65536.0f, "the RGBM range must be in (0, 65536]");
  return {gamma ? range * range : range, 255.0f / range, range / 65025.0f};
}

float clamp_in(float x, float hi) {
  const float c = x > 0.0f ? x : 0.0f;
  return c < hi ? c : hi;
}

float clamp_code(float x) {
  const float c = x > 0.0f ? x : 0.0f;
  return c < 255.0f ? c : 255.0f;
}

std::uint32_t encode(const RgbmConstants& k, bool gamma, const Vec3& rgb) {
  float r = clamp_in(rgb.x, k.max_input);
  float g = clamp_in(rgb.y, k.max_input);
  float b = clamp_in(rgb.z, k.max_input);
  if (gamma) {
    r = std::sqrt(r);
    g = std::sqrt(g);
    b = std::sqrt(b);
  }
  const float max_c = r > g ? (r > b ? r : b) : (g > b ? g : b);
  float m = detail::ceil_small(max_c * k.inv_mult_step);
  m = m > 1.0f ? m : 1.0f;
  m = m < 255.0f ? m : 255.0f;
  // The product above can round up across an integer; take m - 1 when its top code already
  // reaches max_c in the decoder's own arithmetic, so m is the smallest multiplier that works
  // and every decoded colour re-encodes to the same word.
  const float lower = m - 1.0f;
  if (lower >= 1.0f && 255.0f * (lower * k.decode_scale) >= max_c) m = lower;
  const float mult = m * k.decode_scale;
  // The largest channel must not decode below the previous multiplier's top (255 * (m - 1)
  // steps), or a brighter input could decode darker than a dimmer one: rounding to nearest at
  // the coarser multiplier m can land below it. One code up is always enough.
  const float previous_top = 255.0f * ((m - 1.0f) * k.decode_scale);
  const auto code = [&](float c) {
    float q = clamp_code(detail::round_small(c / mult));
    if (c == max_c && q * mult < previous_top) q += 1.0f;
    return static_cast<std::uint32_t>(q);
  };
  return code(r) | (code(g) << 8) | (code(b) << 16) | (static_cast<std::uint32_t>(m) << 24);
}

Vec3 decode(const RgbmConstants& k, bool gamma, std::uint32_t p) {
  const float mult = static_cast<float>(p >> 24) * k.decode_scale;
  Vec3 c{static_cast<float>(p & 0xffu) * mult, static_cast<float>((p >> 8) & 0xffu) * mult,
         static_cast<float>((p >> 16) & 0xffu) * mult};
  if (gamma) c = mul(c, c);
  return c;
}

void encode_batch(std::span<const float> rgb, std::span<std::uint32_t> packed, float range, bool gamma,
                  KernelChoice kernels) {
  const RgbmConstants k = constants(range, gamma);
  const auto kernel = PROBEKIT_AVX2_KERNEL([&](const float* in, std::uint32_t* out, std::size_t count) {
    return detail::encode_rgbm_avx2(in, out, count, k, gamma);
  });
  detail::encode_batch(
      rgb, packed, kernel, [&](const Vec3& c) { return encode(k, gamma, c); }, kernels);
}

void decode_batch(std::span<const std::uint32_t> packed, std::span<float> rgb, float range, bool gamma,
                  KernelChoice kernels) {
  const RgbmConstants k = constants(range, gamma);
  const auto kernel = PROBEKIT_AVX2_KERNEL([&](const std::uint32_t* in, float* out, std::size_t count) {
    return detail::decode_rgbm_avx2(in, out, count, k, gamma);
  });
  detail::decode_batch(
      packed, rgb, kernel, [&](std::uint32_t p) { return decode(k, gamma, p); }, kernels);
}

}  // namespace

std::uint32_t encode_rgbm(const Vec3& rgb, float range) { return encode(constants(range, false), false, rgb); }
Vec3 decode_rgbm(std::uint32_t packed, float range) { return decode(constants(range, false), false, packed); }
std::uint32_t encode_rgbm_gamma(const Vec3& rgb, float range) { return encode(constants(range, true), true, rgb); }
Vec3 decode_rgbm_gamma(std::uint32_t packed, float range) { return decode(constants(range, true), true, packed); }

void encode_rgbm(std::span<const float> rgb, std::span<std::uint32_t> packed, float range, KernelChoice kernels) {
  encode_batch(rgb, packed, range, false, kernels);
}
void decode_rgbm(std::span<const std::uint32_t> packed, std::span<float> rgb, float range, KernelChoice kernels) {
  decode_batch(packed, rgb, range, false, kernels);
}
void encode_rgbm_gamma(std::span<const float> rgb, std::span<std::uint32_t> packed, float range, KernelChoice kernels) {
  encode_batch(rgb, packed, range, true, kernels);
}
void decode_rgbm_gamma(std::span<const std::uint32_t> packed, std::span<float> rgb, float range, KernelChoice kernels) {
  decode_batch(packed, rgb, range, true, kernels);
}

}  // namespace probekit
