// Cube-map geometry: texel directions, exact solid angles (corner atan formula), and the
// inverse mapping from a direction to its face and texel.
#include "probekit/runtime/sh/cubemap.h"

#include <algorithm>
#include <cmath>

#include "probekit/runtime/core/assert.h"

namespace probekit {
namespace {

// Solid angle subtended by the face rectangle [0, s] x [0, t] at distance 1, signed by the
// quadrant: the building block of the corner formula.
double corner(double s, double t) { return std::atan2(s * t, std::sqrt(s * s + t * t + 1.0)); }

}  // namespace

Vec3 cube_texel_direction(CubeLayout layout, int face, int x, int y, int size) {
  PROBEKIT_ASSERT(face >= 0 && face < 6 && size > 0 && x >= 0 && x < size && y >= 0 && y < size,
                  "texel outside the cube map");
  const CubeFaceAxes& f = cube_face_axes(layout, face);
  const double u = cube_texel_coord(x, size), v = cube_texel_coord(y, size);
  const auto axis = [u, v](float a, float b, float c) {
    return static_cast<double>(a) * u + static_cast<double>(b) * v + static_cast<double>(c);
  };
  const double px = axis(f.a.x, f.b.x, f.c.x);
  const double py = axis(f.a.y, f.b.y, f.c.y);
  const double pz = axis(f.a.z, f.b.z, f.c.z);
  const double inv = 1.0 / std::sqrt(px * px + py * py + pz * pz);
  return {static_cast<float>(px * inv), static_cast<float>(py * inv), static_cast<float>(pz * inv)};
}

double cube_texel_solid_angle(int x, int y, int size) {
  PROBEKIT_ASSERT(size > 0 && x >= 0 && x < size && y >= 0 && y < size, "texel outside the face");
  const double n = size;
  const double x0 = 2.0 * x / n - 1.0, x1 = 2.0 * (x + 1) / n - 1.0;
  const double y0 = 2.0 * y / n - 1.0, y1 = 2.0 * (y + 1) / n - 1.0;
  return corner(x0, y0) - corner(x0, y1) - corner(x1, y0) + corner(x1, y1);
}

CubeTexel cube_direction_to_texel(CubeLayout layout, const Vec3& d, int size) {
  PROBEKIT_ASSERT(size > 0, "the face size must be positive");
  CubeTexel out;
  float best = -1.0f;
  for (int f = 0; f < kCubeFaceCount; ++f) {
    const float along = dot(cube_face_axes(layout, f).c, d);
    if (along > best) {
      best = along;
      out.face = f;
    }
  }
  if (!(best > 0.0f) || !std::isfinite(best)) {  // zero or non-finite direction
    out.face = 0;
    out.x = out.y = size / 2;
    return out;
  }
  const CubeFaceAxes& f = cube_face_axes(layout, out.face);
  const float inv = 1.0f / best;
  out.u = std::clamp(dot(f.a, d) * inv, -1.0f, 1.0f);
  out.v = std::clamp(dot(f.b, d) * inv, -1.0f, 1.0f);
  const auto texel = [size](float c) {
    const int i = static_cast<int>(std::floor((c + 1.0f) * 0.5f * static_cast<float>(size)));
    return std::clamp(i, 0, size - 1);
  };
  out.x = texel(out.u);
  out.y = texel(out.v);
  return out;
}

}  // namespace probekit
