// Latitude-longitude mapping (see sh/latlong.h for the convention and its sources).
#include "probekit/runtime/sh/latlong.h"

#include <cmath>

#include "probekit/runtime/core/assert.h"

namespace probekit {

Vec3 latlong_direction(double u, double v) {
  const double theta = kPiD * v;
  const double phi = 2.0 * kPiD * u - kPiD;
  const double st = std::sin(theta);
  return {static_cast<float>(st * std::cos(phi)), static_cast<float>(std::cos(theta)),
          static_cast<float>(st * std::sin(phi))};
}

Vec3 latlong_pixel_direction(int i, int j, int width, int height) {
  PROBEKIT_ASSERT(width > 0 && height > 0, "the map needs a positive size");
  return latlong_direction((i + 0.5) / width, (j + 0.5) / height);
}

double latlong_pixel_solid_angle(int j, int width, int height) {
  PROBEKIT_ASSERT(width > 0 && height > 0, "the map needs a positive size");
  // cos(a) - cos(b) = 2 sin((a+b)/2) sin((b-a)/2): no cancellation for thin rows.
  const double mid = kPiD * (j + 0.5) / height;
  const double half_step = 0.5 * kPiD / height;
  return (2.0 * kPiD / width) * 2.0 * std::sin(mid) * std::sin(half_step);
}

LatLongUv latlong_uv(const Vec3& d) {
  const double x = static_cast<double>(d.x), y = static_cast<double>(d.y), z = static_cast<double>(d.z);
  const double len = std::sqrt(x * x + y * y + z * z);
  if (!(len > 0.0) || !std::isfinite(len)) return {0.5, 0.5};
  double u = 0.5 + std::atan2(z, x) / (2.0 * kPiD);
  if (u >= 1.0) u -= 1.0;
  double cy = y / len;
  cy = cy > 1.0 ? 1.0 : (cy < -1.0 ? -1.0 : cy);
  return {u, std::acos(cy) / kPiD};
}

}  // namespace probekit
