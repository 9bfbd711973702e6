// Monte Carlo sampling helpers for the baker: orthonormal frames, cosine-weighted hemisphere,
// uniform sphere, triangle and spherical-rectangle sampling, the power heuristic for multiple
// importance sampling, and the ray-origin offset that keeps secondary rays from re-hitting
// their own surface.
//
// Sources: Duff et al., "Building an Orthonormal Basis, Revisited" (JCGT 2017) for the frame;
// Malley's method (cosine hemisphere = uniform disc lifted), Pharr, Jakob and Humphreys, PBRT 3
// section 13.6; Turk's square-root parameterisation for triangles (Graphics Gems 1990);
// Veach's power heuristic with beta = 2 (thesis 1997, section 9.2); Urena, Fajardo and King,
// "An Area-Preserving Parametrization for Spherical Rectangles" (EGSR 2013); Wachter and Binder,
// "A Fast and Robust Method for Avoiding Self-Intersection" (Ray Tracing Gems, 2019, ch. 6).
//
// All functions are pure and header-only; inputs in [0, 1) come from Rng::next_float().
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "probekit/bake/rng.h"
#include "probekit/runtime/core/math.h"

namespace probekit::bake {

// Tangent t and bitangent b with (t, b, n) right-handed and orthonormal, for unit n.
struct Frame {
  Vec3 t, b, n;
  Vec3 to_world(const Vec3& local) const { return t * local.x + b * local.y + n * local.z; }
};

inline Frame frame_from_normal(const Vec3& n) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float b = n.x * n.y * a;
  return {{1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x}, {b, sign + n.y * n.y * a, -n.y}, n};
}

// Cosine-weighted direction around +Z (local frame); pdf = cos(theta) / pi.
inline Vec3 sample_cosine_hemisphere(float u1, float u2) {
  const float r = std::sqrt(u1);
  const float phi = 2.0f * kPi * u2;
  const float z = std::sqrt(std::fmax(0.0f, 1.0f - u1));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// The same distribution without trigonometry: a uniform point of the unit disc by rejection
// from the square (accepted with probability pi / 4, so 2.5 numbers on average), lifted to the
// hemisphere (Malley's method). Faster than the sine and cosine of the mapping above.
inline Vec3 sample_cosine_hemisphere(Rng& rng) {
  for (;;) {
    const float x = 2.0f * rng.next_float() - 1.0f;
    const float y = 2.0f * rng.next_float() - 1.0f;
    const float r2 = x * x + y * y;
    if (r2 < 1.0f) return {x, y, std::sqrt(1.0f - r2)};
  }
}

// Uniform direction on the unit sphere; pdf = 1 / (4 pi).
inline Vec3 sample_uniform_sphere(float u1, float u2) {
  const float z = 1.0f - 2.0f * u1;
  const float r = std::sqrt(std::fmax(0.0f, 1.0f - z * z));
  const float phi = 2.0f * kPi * u2;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// Barycentric weights (b1, b2) of a uniform point on a triangle: p = (1-b1-b2) p0 + b1 p1 + b2 p2.
struct Barycentric {
  float b1 = 0.0f, b2 = 0.0f;
};
inline Barycentric sample_uniform_triangle(float u1, float u2) {
  const float s = std::sqrt(u1);
  return {s * (1.0f - u2), s * u2};
}

// Uniform sampling of the solid angle a rectangle subtends from a point (Urena, Fajardo and King,
// "An Area-Preserving Parametrization for Spherical Rectangles", EGSR 2013). The rectangle is
// given in a frame centred on the viewpoint: it spans [x0, x1] x [y0, y1] in the plane z = z0
// (z0 != 0). sample() maps (u, v) in [0, 1)^2 to a point (x, y) of the rectangle such that the
// directions towards the points are uniform over the subtended solid angle, area-preserving, so
// a stratified (u, v) grid gives stratified directions. Double precision throughout: for small
// rectangles the solid angle is a small difference of angles near pi.
class SphericalRectangle {
 public:
  SphericalRectangle(double x0, double x1, double y0, double y1, double z0) {
    // Work with the plane below the viewpoint (z0 < 0), as the method's derivation does.
    z0_ = z0 < 0.0 ? z0 : -z0;
    x0_ = x0;
    x1_ = x1;
    y0_ = y0;
    y1_ = y1;
    const auto cross_n = [](double ax, double ay, double az, double bx, double by, double bz, double out[3]) {
      out[0] = ay * bz - az * by;
      out[1] = az * bx - ax * bz;
      out[2] = ax * by - ay * bx;
      const double len = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
      for (int i = 0; i < 3; ++i) out[i] /= len;
    };
    // Unit normals of the planes through the viewpoint and each edge, going around.
    double n0[3], n1[3], n2[3], n3[3];
    cross_n(x0, y0, z0_, x1, y0, z0_, n0);
    cross_n(x1, y0, z0_, x1, y1, z0_, n1);
    cross_n(x1, y1, z0_, x0, y1, z0_, n2);
    cross_n(x0, y1, z0_, x0, y0, z0_, n3);
    const auto dot3 = [](const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    const auto angle = [&](const double* a, const double* b) { return std::acos(std::clamp(-dot3(a, b), -1.0, 1.0)); };
    const double g0 = angle(n0, n1), g1 = angle(n1, n2), g2 = angle(n2, n3), g3 = angle(n3, n0);
    b0_ = n0[2];
    b1_ = n2[2];
    k_ = 2.0 * kPiD - g2 - g3;
    solid_angle_ = g0 + g1 - k_;
  }

  // The solid angle of the rectangle (the sum of its interior angles minus 2 pi).
  double solid_angle() const { return solid_angle_; }

  // The point of the rectangle for (u, v) in [0, 1]^2.
  void sample(double u, double v, double& x, double& y) const {
    // u picks the slice x = xu by its share of the solid angle ...
    const double au = u * solid_angle_ + k_;
    const double fu = (std::cos(au) * b0_ - b1_) / std::sin(au);
    const double cu = std::clamp(std::copysign(1.0, fu) / std::sqrt(fu * fu + b0_ * b0_), -1.0, 1.0);
    x = std::clamp(-(cu * z0_) / std::max(std::sqrt(1.0 - cu * cu), 1e-300), x0_, x1_);
    // ... and v the point along that slice, uniform in the sine of its elevation.
    const double d = std::sqrt(x * x + z0_ * z0_);
    const double h0 = y0_ / std::sqrt(d * d + y0_ * y0_);
    const double h1 = y1_ / std::sqrt(d * d + y1_ * y1_);
    const double hv = h0 + v * (h1 - h0);
    const double hv2 = hv * hv;
    y = hv2 < 1.0 - 1e-12 ? std::clamp(hv * d / std::sqrt(1.0 - hv2), y0_, y1_) : y1_;
  }

 private:
  double x0_ = 0, x1_ = 0, y0_ = 0, y1_ = 0, z0_ = -1;
  double b0_ = 0, b1_ = 0, k_ = 0, solid_angle_ = 0;
};

// Veach's power heuristic (beta = 2) for two strategies with one sample each.
inline float power_heuristic(float pdf_a, float pdf_b) {
  const float a = pdf_a * pdf_a;
  const float b = pdf_b * pdf_b;
  return a + b > 0.0f ? a / (a + b) : 0.0f;
}

// The origin for a ray leaving surface point p on the side the unit normal n points to.
// Moves p by a few units in the last place of each coordinate (integer offsets, so the step
// scales with |p| and is safe far from the origin) and by a small absolute step near zero,
// where float spacing becomes tiny. Rays from this origin can use tnear = 0.
inline Vec3 offset_ray_origin(const Vec3& p, const Vec3& n) {
  constexpr float kOriginRegion = 1.0f / 32.0f;
  constexpr float kFloatScale = 1.0f / 65536.0f;
  constexpr float kIntScale = 256.0f;
  Vec3 out;
  for (int a = 0; a < 3; ++a) {
    const auto offset = static_cast<std::int32_t>(kIntScale * n[a]);
    const auto bits = std::bit_cast<std::int32_t>(p[a]);
    const float moved = std::bit_cast<float>(bits + (p[a] < 0.0f ? -offset : offset));
    out[a] = std::fabs(p[a]) < kOriginRegion ? p[a] + kFloatScale * n[a] : moved;
  }
  return out;
}

// Luminance of linear Rec.709 RGB (../shared/DESIGN.md).
constexpr float luminance(const Vec3& rgb) { return 0.2126f * rgb.x + 0.7152f * rgb.y + 0.0722f * rgb.z; }
constexpr float max_component(const Vec3& v) { return v.x > v.y ? (v.x > v.z ? v.x : v.z) : (v.y > v.z ? v.y : v.z); }

}  // namespace probekit::bake
