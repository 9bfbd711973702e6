// PS3Luv encoding and decoding: scalar reference and batched entry points. The luminance is
// sqrt(Y) in 3.13 fixed point; chroma as LogLuv (hdr/src/luv.h).
#include "probekit/hdr/ps3luv.h"

#include <cassert>
#include <cmath>

#include "kernels.h"
#include "luv.h"
#include "probekit/runtime/core/cpu_features.h"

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

void encode_ps3luv(std::span<const float> rgb, std::span<std::uint32_t> packed, [[maybe_unused]] KernelChoice kernels) {
  assert(rgb.size() == packed.size() * 3);
  const LuvConstants& k = detail::luv_constants();
  std::size_t done = 0;
#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
  if (kernel_features(kernels).avx2) done = detail::encode_ps3luv_avx2(rgb.data(), packed.data(), packed.size());
#endif
  for (std::size_t i = done; i < packed.size(); ++i) packed[i] = encode(k, Vec3{rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]});
}

void decode_ps3luv(std::span<const std::uint32_t> packed, std::span<float> rgb, [[maybe_unused]] KernelChoice kernels) {
  assert(rgb.size() == packed.size() * 3);
  const LuvConstants& k = detail::luv_constants();
  std::size_t done = 0;
#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
  if (kernel_features(kernels).avx2) done = detail::decode_ps3luv_avx2(packed.data(), rgb.data(), packed.size());
#endif
  for (std::size_t i = done; i < packed.size(); ++i) {
    const Vec3 c = decode(k, packed[i]);
    rgb[3 * i] = c.x;
    rgb[3 * i + 1] = c.y;
    rgb[3 * i + 2] = c.z;
  }
}

}  // namespace probekit
