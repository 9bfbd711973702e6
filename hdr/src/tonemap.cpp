// Tone mapping operators, their inverses, and the exposure -> tone map -> sRGB8 pipeline.
// Sources: Reinhard et al., "Photographic Tone Reproduction for Digital Images" (2002); John
// Hable, "Uncharted 2: HDR Lighting" (GDC 2010) and his filmicworlds.com posts; Krzysztof
// Narkowicz, "ACES Filmic Tone Mapping Curve" (2016); Stephen Hill's fit in MJP's BakingLab.
// The inverses solve each rational curve's quadratic in double precision.
#include "probekit/hdr/tonemap.h"

#include <array>
#include <cmath>
#include <limits>

#include "probekit/hdr/srgb.h"
#include "probekit/runtime/core/assert.h"

namespace probekit {
namespace {

float sanitize(float x) { return x > 0.0f ? x : 0.0f; }  // negatives and NaN -> 0
float saturate(float x) {
  const float c = x > 0.0f ? x : 0.0f;
  return c < 1.0f ? c : 1.0f;
}

// A root of a x^2 + b x + c = 0: (-b + s) / 2a with plus, (-b - s) / 2a without. Every inverse
// below has c / a <= 0 on its domain, so exactly one root is non-negative; the callers pick it.
double quadratic_root(double a, double b, double c, bool plus) {
  if (std::fabs(a) < 1e-300) return -c / b;
  const double disc = std::fmax(b * b - 4 * a * c, 0.0);
  const double s = std::sqrt(disc);
  return plus ? (-b + s) / (2 * a) : (-b - s) / (2 * a);
}

// Hable's constants in double, for the curve's evaluation and its inverse.
struct HableD {
  double a, b, c, d, e, f, white;
  explicit HableD(const HableParams& p)
      : a(static_cast<double>(p.a)),
        b(static_cast<double>(p.b)),
        c(static_cast<double>(p.c)),
        d(static_cast<double>(p.d)),
        e(static_cast<double>(p.e)),
        f(static_cast<double>(p.f)),
        white(static_cast<double>(p.white)) {}
};

double hable_partial(double x, const HableD& p) {
  return (x * (p.a * x + p.c * p.b) + p.d * p.e) / (x * (p.a * x + p.b) + p.d * p.f) - p.e / p.f;
}

// Hill's matrices (row-major, acting on column vectors) and their inverses.
constexpr double kAcesIn[3][3] = {
    {0.59719, 0.35458, 0.04823}, {0.07600, 0.90834, 0.01566}, {0.02840, 0.13383, 0.83777}};
constexpr double kAcesOut[3][3] = {
    {1.60475, -0.53108, -0.07367}, {-0.10208, 1.10813, -0.00605}, {-0.00327, -0.07276, 1.07602}};

struct Mat3d {
  double m[3][3];
};

Mat3d inverse(const double (&m)[3][3]) {
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  Mat3d out{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      out.m[r][c] = (m[r1][c1] * m[r2][c2] - m[r1][c2] * m[r2][c1]) / det;
    }
  }
  return out;
}

const Mat3d& aces_in_inverse() {
  static const Mat3d m = inverse(kAcesIn);
  return m;
}
const Mat3d& aces_out_inverse() {
  static const Mat3d m = inverse(kAcesOut);
  return m;
}

template <class M>
void apply(const M& m, const double (&v)[3], double (&out)[3]) {
  for (int r = 0; r < 3; ++r) out[r] = m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2];
}

float rrt_odt_fit(float v) {
  const float a = v * (v + 0.0245786f) - 0.000090537f;
  const float b = v * (0.983729f * v + 0.4329510f) + 0.238081f;
  return a / b;
}

double rrt_odt_fit_inverse(double y) {
  // y (0.983729 v^2 + 0.432951 v + 0.238081) = v^2 + 0.0245786 v - 0.000090537
  // For y < 1.0166, a < 0 < c: the non-negative root is the '-' one.
  const double a = 0.983729 * y - 1.0, b = 0.4329510 * y - 0.0245786, c = 0.238081 * y + 0.000090537;
  return quadratic_root(a, b, c, false);
}

}  // namespace

std::string_view to_string(ToneOperator op) {
  switch (op) {
    case ToneOperator::clamp: return "clamp";
    case ToneOperator::reinhard: return "reinhard";
    case ToneOperator::reinhard_white: return "reinhard-white";
    case ToneOperator::hable: return "hable";
    case ToneOperator::aces_narkowicz: return "aces-narkowicz";
    case ToneOperator::aces_hill: return "aces-hill";
  }
  return "?";
}

std::optional<ToneOperator> tone_operator_from_string(std::string_view name) {
  for (int i = 0; i < kToneOperatorCount; ++i) {
    if (to_string(static_cast<ToneOperator>(i)) == name) return static_cast<ToneOperator>(i);
  }
  return std::nullopt;
}

float reinhard(float x) {
  const float c = sanitize(x);
  return std::isinf(c) ? 1.0f : c / (1.0f + c);
}

float reinhard_inverse(float y) {
  const float c = saturate(y);
  return c < 1.0f ? c / (1.0f - c) : std::numeric_limits<float>::max();
}

float reinhard_white(float x, float white) {
  PROBEKIT_ASSERT(white > 0.0f, "white must be positive");
  const float c = sanitize(x);
  if (c >= white) return 1.0f;
  return saturate(c * (1.0f + c / (white * white)) / (1.0f + c));
}

float reinhard_white_inverse(float y, float white) {
  PROBEKIT_ASSERT(white > 0.0f, "white must be positive");
  const double c = static_cast<double>(saturate(y)), w = static_cast<double>(white), w2 = w * w;
  // x^2 / w^2 + (1 - y) x - y = 0
  return static_cast<float>(quadratic_root(1.0 / w2, 1.0 - c, -c, true));
}

float hable(float x, const HableParams& params) {
  const double c = static_cast<double>(sanitize(x));
  if (std::isinf(c)) return 1.0f;
  const HableD p(params);
  return saturate(static_cast<float>(hable_partial(c, p) / hable_partial(p.white, p)));
}

float hable_inverse(float y, const HableParams& params) {
  // f(x) = k with k = y f(W) + E/F:  A (1 - k) x^2 + B (C - k) x + D (E - k F) = 0
  const HableD p(params);
  const double k = static_cast<double>(saturate(y)) * hable_partial(p.white, p) + p.e / p.f;
  const double a = p.a * (1.0 - k), b = p.b * (p.c - k), c = p.d * (p.e - k * p.f);
  // k <= f(W) + E/F < 1, so a > 0 and c <= 0: the non-negative root is the '+' one.
  return static_cast<float>(std::fmax(0.0, quadratic_root(a, b, c, true)));
}

float aces_narkowicz(float x) {
  const float c = sanitize(x);
  if (std::isinf(c)) return 1.0f;
  return saturate(c * (2.51f * c + 0.03f) / (c * (2.43f * c + 0.59f) + 0.14f));
}

float aces_narkowicz_inverse(float y) {
  // (2.51 - 2.43 y) x^2 + (0.03 - 0.59 y) x - 0.14 y = 0
  const double c = static_cast<double>(saturate(y));
  return static_cast<float>(quadratic_root(2.51 - 2.43 * c, 0.03 - 0.59 * c, -0.14 * c, true));
}

Vec3 aces_hill(const Vec3& rgb) {
  const Vec3 c{sanitize(rgb.x), sanitize(rgb.y), sanitize(rgb.z)};
  if (!is_finite(c)) return {1.0f, 1.0f, 1.0f};
  const auto row = [](const double(&m)[3], const Vec3& v) {
    return static_cast<float>(m[0]) * v.x + static_cast<float>(m[1]) * v.y + static_cast<float>(m[2]) * v.z;
  };
  const Vec3 v{rrt_odt_fit(row(kAcesIn[0], c)), rrt_odt_fit(row(kAcesIn[1], c)), rrt_odt_fit(row(kAcesIn[2], c))};
  return {saturate(row(kAcesOut[0], v)), saturate(row(kAcesOut[1], v)), saturate(row(kAcesOut[2], v))};
}

Vec3 aces_hill_inverse(const Vec3& display) {
  const double d[3] = {static_cast<double>(saturate(display.x)), static_cast<double>(saturate(display.y)),
                       static_cast<double>(saturate(display.z))};
  double v[3], w[3], x[3];
  apply(aces_out_inverse().m, d, v);
  for (double& e : v) e = rrt_odt_fit_inverse(e);
  for (int i = 0; i < 3; ++i) w[i] = v[i];
  apply(aces_in_inverse().m, w, x);
  return {static_cast<float>(x[0]), static_cast<float>(x[1]), static_cast<float>(x[2])};
}

Vec3 tonemap(const Vec3& rgb, const TonemapSettings& s) {
  const auto each = [&](auto f) { return Vec3{f(rgb.x), f(rgb.y), f(rgb.z)}; };
  switch (s.op) {
    case ToneOperator::clamp: return each(saturate);
    case ToneOperator::reinhard: return each(reinhard);
    case ToneOperator::reinhard_white: return each([&](float x) { return reinhard_white(x, s.white); });
    case ToneOperator::hable: return each([&](float x) { return hable(x, s.hable); });
    case ToneOperator::aces_narkowicz: return each(aces_narkowicz);
    case ToneOperator::aces_hill: return aces_hill(rgb);
  }
  return {};
}

Vec3 tonemap_inverse(const Vec3& d, const TonemapSettings& s) {
  const auto each = [&](auto f) { return Vec3{f(d.x), f(d.y), f(d.z)}; };
  switch (s.op) {
    case ToneOperator::clamp: return each(saturate);
    case ToneOperator::reinhard: return each(reinhard_inverse);
    case ToneOperator::reinhard_white: return each([&](float y) { return reinhard_white_inverse(y, s.white); });
    case ToneOperator::hable: return each([&](float y) { return hable_inverse(y, s.hable); });
    case ToneOperator::aces_narkowicz: return each(aces_narkowicz_inverse);
    case ToneOperator::aces_hill: return aces_hill_inverse(d);
  }
  return {};
}

std::uint32_t tonemap_to_srgb8(const Vec3& rgb, float exposure, const TonemapSettings& settings) {
  return encode_srgb8(tonemap(rgb * exposure, settings));
}

void tonemap_to_srgb8(std::span<const float> rgb, float exposure, const TonemapSettings& settings,
                      std::span<std::uint32_t> out, KernelChoice kernels) {
  PROBEKIT_ASSERT(rgb.size() == out.size() * 3, "rgb needs three floats per output");
  // Tone map a chunk into a small buffer, then encode it with the batched sRGB8 encoder.
  constexpr std::size_t kChunk = 512;
  std::array<float, kChunk * 3> mapped{};
  for (std::size_t start = 0; start < out.size(); start += kChunk) {
    const std::size_t n = out.size() - start < kChunk ? out.size() - start : kChunk;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = 3 * (start + i);
      const Vec3 t = tonemap(Vec3{rgb[k], rgb[k + 1], rgb[k + 2]} * exposure, settings);
      mapped[3 * i] = t.x;
      mapped[3 * i + 1] = t.y;
      mapped[3 * i + 2] = t.z;
    }
    encode_srgb8(std::span<const float>(mapped.data(), 3 * n), out.subspan(start, n), kernels);
  }
}

}  // namespace probekit
