// Analytic lights in L2 SH: zonal coefficients of caps and hemispheres, rotated to their axis
// by the addition theorem (c_lm = sqrt(4 pi / (2l+1)) z_l Y_lm(axis)); the delta light is the
// limit. See sh/lights.h for the units.
#include "probekit/runtime/sh/lights.h"

#include <algorithm>
#include <cmath>

#include "probekit/runtime/sh/basis.h"

namespace probekit {
namespace {

constexpr double kFourPi = 4.0 * kPiD;

// Zonal coefficients of the indicator of the cap {w : w.axis >= cos a} (radiance 1 inside):
// z_l = 2 pi int_{cos a}^{1} Y_l0(t) dt.
void cap_zonal(double cos_a, double z[3]) {
  const double c = cos_a;
  z[0] = 2.0 * kPiD * kShY00 * (1.0 - c);
  z[1] = 2.0 * kPiD * kShY1 * 0.5 * (1.0 - c * c);
  // int (3t^2 - 1)/2 dt = (t^3 - t)/2; Y20 here is sqrt(5/(4pi)) P2 = 2 kShY20 P2.
  z[2] = 2.0 * kPiD * (2.0 * kShY20) * (0.0 - 0.5 * (c * c * c - c));
}

RadianceSh coloured(const Sh9& shape, const Vec3& colour) {
  RadianceSh sh;
  sh.ch[0] = shape * colour.x;
  sh.ch[1] = shape * colour.y;
  sh.ch[2] = shape * colour.z;
  return sh;
}

Vec3 unit_or_up(const Vec3& d) {
  const Vec3 n = normalize(d);
  return (std::isfinite(n.x) && dot(n, n) > 0.5f) ? n : Vec3{0, 1, 0};
}

}  // namespace

Sh9 sh_from_zonal(double z0, double z1, double z2, const Vec3& axis) {
  const Vec3 a = unit_or_up(axis);
  const auto y = sh_basis_double(static_cast<double>(a.x), static_cast<double>(a.y), static_cast<double>(a.z));
  const double scale[3] = {std::sqrt(kFourPi) * z0, std::sqrt(kFourPi / 3.0) * z1, std::sqrt(kFourPi / 5.0) * z2};
  Sh9 out;
  for (int i = 0; i < kShCoeffCount; ++i) {
    const int band = i == 0 ? 0 : (i < 4 ? 1 : 2);
    out[i] = static_cast<float>(scale[band] * y[static_cast<std::size_t>(i)]);
  }
  return out;
}

RadianceSh sh_directional_light(const Vec3& direction, const Vec3& irradiance) {
  const Vec3 d = unit_or_up(direction);
  return coloured(sh_basis(d), irradiance);
}

RadianceSh sh_spherical_light(const Vec3& direction, float solid_angle, const Vec3& radiance) {
  const double omega = std::clamp(static_cast<double>(solid_angle), 0.0, kFourPi);
  if (!(omega > 0.0)) return {};
  const double cos_a = 1.0 - omega / (2.0 * kPiD);
  double z[3];
  cap_zonal(cos_a, z);
  return coloured(sh_from_zonal(z[0], z[1], z[2], direction), radiance);
}

RadianceSh sh_spherical_light_from_irradiance(const Vec3& direction, float solid_angle, const Vec3& irradiance) {
  const double omega = std::clamp(static_cast<double>(solid_angle), 0.0, 2.0 * kPiD);
  if (!(omega > 0.0)) return sh_directional_light(direction, irradiance);
  const double cos_a = 1.0 - omega / (2.0 * kPiD);
  const double sin2 = 1.0 - cos_a * cos_a;
  // Divide the cap's zonal coefficients by the irradiance of unit radiance (pi sin^2 a) in
  // double, so tiny caps converge to the delta light without losing precision.
  double z[3];
  cap_zonal(cos_a, z);
  const double inv = 1.0 / (kPiD * sin2);
  return coloured(sh_from_zonal(z[0] * inv, z[1] * inv, z[2] * inv, direction), irradiance);
}

RadianceSh sh_ambient_light(const Vec3& radiance) {
  Sh9 shape;
  shape[0] = static_cast<float>(kFourPi * kShY00);  // 2 sqrt(pi)
  return coloured(shape, radiance);
}

RadianceSh sh_hemisphere_light(const Vec3& up, const Vec3& sky_radiance, const Vec3& ground_radiance) {
  // Upper hemisphere cap (cos a = 0): z = (2 pi Y00, pi Y1, 0); the lower one mirrors band 1.
  double upper[3];
  cap_zonal(0.0, upper);
  const Sh9 sky = sh_from_zonal(upper[0], upper[1], upper[2], up);
  const Sh9 ground = sh_from_zonal(upper[0], -upper[1], upper[2], up);
  RadianceSh sh;
  sh.ch[0] = sky * sky_radiance.x + ground * ground_radiance.x;
  sh.ch[1] = sky * sky_radiance.y + ground * ground_radiance.y;
  sh.ch[2] = sky * sky_radiance.z + ground * ground_radiance.z;
  return sh;
}

}  // namespace probekit
