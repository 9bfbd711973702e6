// Ward's LogLuv32 encoding and decoding: scalar reference and batched entry points.
// Source: Greg Ward Larson, "LogLuv encoding for full-gamut, high-dynamic range images",
// Journal of Graphics Tools 3(1), 1998, and the SGILOG format description in libtiff.
#include "probekit/hdr/ward_logluv.h"

#include <array>
#include <bit>
#include <cmath>

#include "codec_batch.h"
#include "kernels.h"
#include "luv.h"
#include "round.h"

namespace probekit {
namespace {

using detail::LuvConstants;

// 2^((i + 0.5)/256) for i in 0..255: the bin centres.
const std::array<float, 256>& exp2_table() {
  static const std::array<float, 256> t = [] {
    std::array<float, 256> out{};
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] = static_cast<float>(std::exp2((static_cast<double>(i) + 0.5) / 256.0));
    }
    return out;
  }();
  return t;
}

std::uint32_t encode(const LuvConstants& k, const Vec3& rgb) {
  const detail::LuvSums s = detail::luv_sums(k, rgb);
  int e = 0;
  const float p = detail::log2_split(s.y, e);
  int le = (e + 64) * 256 + static_cast<int>(detail::floor_small(p * 256.0f));
  le = le > 0 ? le : 0;
  le = le < 32767 ? le : 32767;
  std::uint32_t chroma = k.ward_neutral_chroma;
  if (le != 0) {
    const float u = s.u / s.d, v = s.v / s.d;
    chroma = (detail::floor_code(u * detail::kWardUvScale, 255.0f) << 8) |
             detail::floor_code(v * detail::kWardUvScale, 255.0f);
  }
  return (static_cast<std::uint32_t>(le) << 16) | chroma;
}

Vec3 decode(const LuvConstants& k, const std::array<float, 256>& t, std::uint32_t p) {
  const std::uint32_t le = (p >> 16) & 0x7fffu;
  if (le == 0) return {};
  const std::uint32_t y_bits = std::bit_cast<std::uint32_t>(t[le & 255u]) + ((le >> 8) << 23) - (64u << 23);
  const float u = (static_cast<float>((p >> 8) & 0xffu) + 0.5f) * detail::kWardUvStep;
  const float v = (static_cast<float>(p & 0xffu) + 0.5f) * detail::kWardUvStep;
  const Vec3 c = detail::rgb_from_y_uv(k, std::bit_cast<float>(y_bits), u, v);
  return (p >> 31) != 0 ? -c : c;
}

}  // namespace

std::uint32_t encode_ward_logluv(const Vec3& rgb) { return encode(detail::luv_constants(), rgb); }
Vec3 decode_ward_logluv(std::uint32_t packed) { return decode(detail::luv_constants(), exp2_table(), packed); }

void encode_ward_logluv(std::span<const float> rgb, std::span<std::uint32_t> packed, KernelChoice kernels) {
  const LuvConstants& k = detail::luv_constants();
  detail::encode_batch(
      rgb, packed, PROBEKIT_AVX2_KERNEL(detail::encode_ward_logluv_avx2), [&](const Vec3& c) { return encode(k, c); },
      kernels);
}

void decode_ward_logluv(std::span<const std::uint32_t> packed, std::span<float> rgb, KernelChoice kernels) {
  const LuvConstants& k = detail::luv_constants();
  const auto& t = exp2_table();
  const auto kernel = PROBEKIT_AVX2_KERNEL([&](const std::uint32_t* in, float* out, std::size_t count) {
    return detail::decode_ward_logluv_avx2(in, out, count, t.data());
  });
  detail::decode_batch(
      packed, rgb, kernel, [&](std::uint32_t p) { return decode(k, t, p); }, kernels);
}

}  // namespace probekit
