// PS3Luv encoding and decoding: scalar reference and batched entry points. The luminance is
// sqrt(Y) in 3.13 fixed point; chroma as LogLuv (hdr/src/luv.h).
#include "probekit/hdr/ps3luv.h"

#include <cmath>

#include "codec_batch.h"
#include "kernels.h"
#include "luv.h"

namespace probekit {
namespace {

using detail::LuvConstants;

std::uint32_t encode(const LuvConstants& k, const Vec3& rgb) {
  const detail::LuvSums s = detail::luv_sums(k, rgb);
  float root = std::sqrt(s.y);
  root = root < 8.0f ? root : 8.0f;  // keeps 8192 * root inside the integer conversion
  const std::uint32_t l = detail::round_code(root * 8192.0f, 65535.0f);
  const std::uint32_t chroma = l == 0 ? k.logluv_neutral_chroma : detail::luv_chroma_code(k, s);
  return chroma | ((l >> 8) << 16) | ((l & 0xffu) << 24);
}

Vec3 decode(const LuvConstants& k, std::uint32_t p) {
  const std::uint32_t l = ((p >> 8) & 0xff00u) | (p >> 24);
  if (l == 0) return {};
  const float root = static_cast<float>(l) * (1.0f / 8192.0f);
  return detail::rgb_from_y_luv_chroma(k, root * root, p);
}

}  // namespace

std::uint32_t encode_ps3luv(const Vec3& rgb) { return encode(detail::luv_constants(), rgb); }
Vec3 decode_ps3luv(std::uint32_t packed) { return decode(detail::luv_constants(), packed); }

void encode_ps3luv(std::span<const float> rgb, std::span<std::uint32_t> packed, KernelChoice kernels) {
  const LuvConstants& k = detail::luv_constants();
  detail::encode_batch(
      rgb, packed, PROBEKIT_AVX2_KERNEL(detail::encode_ps3luv_avx2), [&](const Vec3& c) { return encode(k, c); },
      kernels);
}

void decode_ps3luv(std::span<const std::uint32_t> packed, std::span<float> rgb, KernelChoice kernels) {
  const LuvConstants& k = detail::luv_constants();
  detail::decode_batch(
      packed, rgb, PROBEKIT_AVX2_KERNEL(detail::decode_ps3luv_avx2), [&](std::uint32_t p) { return decode(k, p); },
      kernels);
}

}  // namespace probekit
