// LogLuv (RGBA8 shader variant) encoding and decoding, and the colour-space constants shared
// with Ward's LogLuv32 and PS3Luv. Sources: Greg Ward Larson, "The LogLuv Encoding for Full
// Gamut, High Dynamic Range Images" (1998) for the u'v' + log-luminance idea; Marco Salvi's
// NAO32 (Heavenly Sword) for the 16-bit luminance split across two 8-bit channels.
#include "probekit/hdr/logluv.h"

#include <array>
#include <bit>
#include <cmath>

#include "codec_batch.h"
#include "kernels.h"
#include "luv.h"
#include "round.h"

namespace probekit {
namespace detail {
namespace {

// IEC 61966-2-1 RGB -> XYZ, with DESIGN.md's luminance row.
constexpr double kXyzFromRgb[3][3] = {{0.4124, 0.3576, 0.1805}, {0.2126, 0.7152, 0.0722}, {0.0193, 0.1192, 0.9505}};

LuvConstants build_luv_constants() {
  const auto& m = kXyzFromRgb;
  LuvConstants k{};
  for (int c = 0; c < 3; ++c) {
    k.y[c] = static_cast<float>(m[1][c]);
    k.u[c] = static_cast<float>(4.0 * m[0][c]);
    k.v[c] = static_cast<float>(9.0 * m[1][c]);
    k.d[c] = static_cast<float>(m[0][c] + 15.0 * m[1][c] + 3.0 * m[2][c]);
  }
  // Inverse by cofactors, in double.
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      // inverse[r][c] = cofactor[c][r] / det
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      const double cof = m[r1][c1] * m[r2][c2] - m[r1][c2] * m[r2][c1];
      k.rgb_from_xyz[3 * r + c] = static_cast<float>(cof / det);
    }
  }
  // The chroma box: 1/750 and 1/600 steps whose grid passes exactly through the D65 white
  // (R = G = B), about 0.12 and 0.15 below it in u' and v' (the Rec.709 gamut spans u' 0.125 to
  // 0.451 and v' 0.158 to 0.563, so every non-negative colour is inside).
  const double dw =
      m[0][0] + m[0][1] + m[0][2] + 15.0 * (m[1][0] + m[1][1] + m[1][2]) + 3.0 * (m[2][0] + m[2][1] + m[2][2]);
  const double uw = 4.0 * (m[0][0] + m[0][1] + m[0][2]) / dw, vw = 9.0 * (m[1][0] + m[1][1] + m[1][2]) / dw;
  k.u0 = static_cast<float>(uw - std::round((uw - 0.12) * 750.0) / 750.0);
  k.v0 = static_cast<float>(vw - std::round((vw - 0.15) * 600.0) / 600.0);
  // The chroma of the D65 white, stored with black pixels.
  const LuvSums white = luv_sums(k, Vec3{1.0f, 1.0f, 1.0f});
  k.logluv_neutral_chroma = luv_chroma_code(k, white);
  const float u = white.u / white.d, v = white.v / white.d;
  k.ward_neutral_chroma = (floor_code(u * kWardUvScale, 255.0f) << 8) | floor_code(v * kWardUvScale, 255.0f);
  return k;
}

}  // namespace

const LuvConstants& luv_constants() {
  static const LuvConstants k = build_luv_constants();
  return k;
}

}  // namespace detail

namespace {

using detail::LuvConstants;

// 2^(i/512) for i in 0..511, each the float nearest the exact value.
const std::array<float, 512>& exp2_table() {
  static const std::array<float, 512> t = [] {
    std::array<float, 512> out{};
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<float>(std::exp2(static_cast<double>(i) / 512.0));
    return out;
  }();
  return t;
}

std::uint32_t encode(const LuvConstants& k, const Vec3& rgb) {
  const detail::LuvSums s = detail::luv_sums(k, rgb);
  int e = 0;
  const float p = detail::log2_split(s.y, e);
  int l = (e + 64) * 512 + static_cast<int>(detail::round_small(p * 512.0f));
  l = l > 0 ? l : 0;
  l = l < 65535 ? l : 65535;
  const std::uint32_t chroma = l == 0 ? k.logluv_neutral_chroma : detail::luv_chroma_code(k, s);
  const auto lu = static_cast<std::uint32_t>(l);
  return chroma | ((lu >> 8) << 16) | ((lu & 0xffu) << 24);
}

Vec3 decode(const LuvConstants& k, const std::array<float, 512>& t, std::uint32_t p) {
  const std::uint32_t l = ((p >> 8) & 0xff00u) | (p >> 24);
  if (l == 0) return {};
  const std::uint32_t y_bits = std::bit_cast<std::uint32_t>(t[l & 511u]) + ((l >> 9) << 23) - (64u << 23);
  return detail::rgb_from_y_luv_chroma(k, std::bit_cast<float>(y_bits), p);
}

}  // namespace

std::uint32_t encode_logluv(const Vec3& rgb) { return encode(detail::luv_constants(), rgb); }
Vec3 decode_logluv(std::uint32_t packed) { return decode(detail::luv_constants(), exp2_table(), packed); }

void rgb_to_uv(const Vec3& rgb, float& u, float& v) {
  const LuvConstants& k = detail::luv_constants();
  detail::LuvSums s = detail::luv_sums(k, rgb);
  if (!(s.d > 0.0f)) s = detail::luv_sums(k, Vec3{1.0f, 1.0f, 1.0f});
  u = s.u / s.d;
  v = s.v / s.d;
}

void encode_logluv(std::span<const float> rgb, std::span<std::uint32_t> packed, KernelChoice kernels) {
  const LuvConstants& k = detail::luv_constants();
  detail::encode_batch(
      rgb, packed, PROBEKIT_AVX2_KERNEL(detail::encode_logluv_avx2), [&](const Vec3& c) { return encode(k, c); },
      kernels);
}

void decode_logluv(std::span<const std::uint32_t> packed, std::span<float> rgb, KernelChoice kernels) {
  const LuvConstants& k = detail::luv_constants();
  const auto& t = exp2_table();
  const auto kernel = PROBEKIT_AVX2_KERNEL([&](const std::uint32_t* in, float* out, std::size_t count) {
    return detail::decode_logluv_avx2(in, out, count, t.data());
  });
  detail::decode_batch(
      packed, rgb, kernel, [&](std::uint32_t p) { return decode(k, t, p); }, kernels);
}

}  // namespace probekit
