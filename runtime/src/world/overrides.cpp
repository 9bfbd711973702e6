// Override lights into L2 SH. Directional, ambient and sphere lights use sh/lights.h. The
// rectangle is projected exactly: a uniform polygonal light's SH coefficients up to band 2 are
// its solid angle and the first and second moments of direction over the spherical polygon,
// which Stokes' theorem turns into sums over the edges (Arvo 1995, "Applications of irradiance
// tensors to the simulation of non-Lambertian phenomena"):
//   T0 = solid angle (Van Oosterom & Strackee's triangle formula),
//   T1 = int w dw     = 1/2 sum_e theta_e n_e,
//   T2 = int w w^T dw = 1/3 (T0 I + sum_e n_e m_e^T),  m_e = int_e w ds,
// where edge e runs from unit vertex a to b over the angle theta_e and n_e = unit(a x b) (the
// polygon wound so that n_e points into it). The derivation is in
// docs/probe-world.md.
#include "probekit/runtime/world/overrides.h"

#include <array>
#include <cmath>

#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/lights.h"

namespace probekit {

namespace {

struct DVec {
  double x = 0, y = 0, z = 0;
};
DVec to_d(const Vec3& v) { return {static_cast<double>(v.x), static_cast<double>(v.y), static_cast<double>(v.z)}; }
DVec operator+(const DVec& a, const DVec& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
DVec operator-(const DVec& a, const DVec& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
DVec operator*(const DVec& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double ddot(const DVec& a, const DVec& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
DVec dcross(const DVec& a, const DVec& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double dlen(const DVec& a) { return std::sqrt(ddot(a, a)); }

// The moments of the spherical polygon that the (planar, convex) polygon `v` subtends from the
// origin, wound so that unit(v_k x v_k+1) points to the polygon's side of each edge
// (counter-clockwise as seen from outside the unit sphere).
struct Moments {
  double t0 = 0;
  std::array<double, 3> t1{};
  std::array<std::array<double, 3>, 3> t2{};
};

Moments polygon_moments(const std::array<DVec, 4>& v) {
  Moments m;
  std::array<DVec, 4> u;
  for (std::size_t k = 0; k < 4; ++k) {
    const double l = dlen(v[k]);
    u[k] = v[k] * (1.0 / l);
  }
  // Solid angle: a fan of two spherical triangles, tan(omega / 2) = |a.(b x c)| / (1 + a.b + b.c + c.a).
  for (std::size_t k = 1; k + 1 < 4; ++k) {
    const DVec& a = u[0];
    const DVec& b = u[k];
    const DVec& c = u[k + 1];
    const double num = ddot(a, dcross(b, c));
    const double den = 1.0 + ddot(a, b) + ddot(b, c) + ddot(c, a);
    m.t0 += 2.0 * std::atan2(num, den);
  }
  double t2[3][3] = {};
  for (std::size_t k = 0; k < 4; ++k) {
    const DVec& a = u[k];
    const DVec& b = u[(k + 1) % 4];
    const DVec axb = dcross(a, b);
    const double s = dlen(axb);
    const double theta = std::atan2(s, ddot(a, b));
    if (!(s > 0.0)) continue;  // a degenerate edge subtends nothing
    const DVec n = axb * (1.0 / s);
    // m_e = int_0^theta (a cos t + q sin t) dt with q the unit tangent at a towards b.
    const DVec q = dcross(n, a);
    const DVec me = a * std::sin(theta) + q * (1.0 - std::cos(theta));
    const double nv[3] = {n.x, n.y, n.z};
    const double mv[3] = {me.x, me.y, me.z};
    for (std::size_t i = 0; i < 3; ++i) {
      m.t1[i] += 0.5 * theta * nv[i];
      for (std::size_t j = 0; j < 3; ++j) t2[i][j] += nv[i] * mv[j];
    }
  }
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      // The edge sum is symmetric in exact arithmetic; average away the rounding.
      m.t2[i][j] = ((i == j ? m.t0 : 0.0) + 0.5 * (t2[i][j] + t2[j][i])) / 3.0;
    }
  }
  return m;
}

// The 9 coefficients int Y_i over the polygon from its moments.
std::array<double, kShCoeffCount> sh_of_moments(const Moments& m) {
  const auto& t = m.t2;
  return {kShY00 * m.t0,
          -kShY1 * m.t1[1],
          kShY1 * m.t1[2],
          -kShY1 * m.t1[0],
          kShY2a * t[0][1],
          -kShY2a * t[1][2],
          kShY20 * (3.0 * t[2][2] - m.t0),
          -kShY2a * t[0][2],
          kShY22 * (t[0][0] - t[1][1])};
}

void add_uniform(RadianceSh& out, const std::array<double, kShCoeffCount>& y, const Vec3& radiance) {
  for (int i = 0; i < kShCoeffCount; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    out.ch[0][i] += static_cast<float>(y[iu] * static_cast<double>(radiance.x));
    out.ch[1][i] += static_cast<float>(y[iu] * static_cast<double>(radiance.y));
    out.ch[2][i] += static_cast<float>(y[iu] * static_cast<double>(radiance.z));
  }
}

}  // namespace

RadianceSh constant_override_sh(const LightingOverrides& overrides) {
  RadianceSh out;
  for (const auto& d : overrides.directional) out += sh_directional_light(d.direction, d.illuminance);
  for (const auto& a : overrides.ambient) out += sh_ambient_light(a.radiance);
  return out;
}

RadianceSh rect_light_sh(const RectLightOverride& r, const Vec3& p) {
  const DVec c = to_d(r.centre) - to_d(p);
  const DVec hu = to_d(r.half_u), hv = to_d(r.half_v);
  const DVec normal = dcross(hu, hv);
  const double side = -ddot(normal, c);  // > 0: p is on the side the normal points to
  RadianceSh out;
  if (!(side > 0.0) && !(r.two_sided && side < 0.0)) return out;  // behind a one-sided light, or on its plane
  // Corners c - u - v, c + u - v, c + u + v, c - u + v wind counter-clockwise around the normal
  // (seen from its tip). polygon_moments needs (a x b) to point into the polygon's side of the
  // edge, i.e. the winding seen from behind the light: so the front view takes them reversed.
  std::array<DVec, 4> v = {c - hu - hv, c + hu - hv, c + hu + hv, c - hu + hv};
  if (side > 0.0) std::swap(v[1], v[3]);
  add_uniform(out, sh_of_moments(polygon_moments(v)), r.radiance);
  return out;
}

RadianceSh sphere_light_sh(const SphereLightOverride& s, const Vec3& p) {
  const Vec3 to_centre = s.centre - p;
  const float d = length(to_centre);
  // sin a = r / d; inside the sphere (d <= r) the light is seen as from its surface: a hemisphere.
  const float sin_a = d > s.radius ? s.radius / d : 1.0f;
  const float cos_a = std::sqrt(std::max(0.0f, 1.0f - sin_a * sin_a));
  // 2 pi (1 - cos a), written so that small, distant lights do not cancel to zero.
  const float solid_angle = 2.0f * kPi * sin_a * sin_a / (1.0f + cos_a);
  return sh_spherical_light(normalize(to_centre), solid_angle, s.radiance);
}

RadianceSh area_override_sh(const LightingOverrides& overrides, const Vec3& p) {
  RadianceSh out;
  for (const auto& s : overrides.spheres) out += sphere_light_sh(s, p);
  for (const auto& r : overrides.rectangles) out += rect_light_sh(r, p);
  return out;
}

}  // namespace probekit
