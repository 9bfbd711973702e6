// Latitude-longitude (equirectangular) mapping, the one of docs/conventions.md (three.js,
// Blender, the Khronos glTF Sample Viewer):
//   pixel (i, j) of a W x H image, i the column from the left, j the row from the top (row 0 is
//   +Y, up): u = (i + 0.5)/W, v = (j + 0.5)/H, theta = pi v (polar angle from +Y),
//   phi = 2 pi u - pi, d = (sin theta cos phi, cos theta, sin theta sin phi).
//   Inverse: u = 0.5 + atan2(d.z, d.x) / (2 pi), v = acos(d.y) / pi.
//   u = 0 is -X, u = 1/4 is -Z, the centre u = 1/2 is +X, u = 3/4 is +Z.
// Texel weights are exact solid angles: (2 pi / W)(cos(pi j / H) - cos(pi (j + 1) / H)).
// Pure functions, no allocation, safe for any input.
#pragma once

#include "probekit/runtime/core/math.h"

namespace probekit {

// Direction for continuous image coordinates u, v in [0, 1].
Vec3 latlong_direction(double u, double v);

// Unit direction through the centre of pixel (i, j) of a width x height map.
Vec3 latlong_pixel_direction(int i, int j, int width, int height);

// Exact solid angle (steradians) of one pixel in row j; all rows sum to 4 pi.
double latlong_pixel_solid_angle(int j, int width, int height);

struct LatLongUv {
  double u = 0.0, v = 0.0;  // u in [0, 1), v in [0, 1]
};
// Image coordinates of a direction (need not be unit length; zero/non-finite give u = v = 0.5).
LatLongUv latlong_uv(const Vec3& d);

}  // namespace probekit
