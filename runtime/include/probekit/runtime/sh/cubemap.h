// Cube-map geometry: face directions, exact texel solid angles, direction -> texel.
//
// Face order and orientation (docs/conventions.md, the OpenGL/Direct3D convention DirectXMath
// and Filament use), CubeLayout::gl:
//   faces +X, -X, +Y, -Y, +Z, -Z; texel (x, y) of an N x N face, row 0 at the top, has
//   u = 2(x + 0.5)/N - 1, v = 2(y + 0.5)/N - 1 and points along
//   +X: (1, -v, -u)  -X: (-1, -v, u)  +Y: (u, 1, v)  -Y: (u, -1, -v)  +Z: (u, -v, 1)  -Z: (-u, -v, -1)
// CubeLayout::openexr is OpenEXR's envmap cube (Imf::CubeMap; faces +X, -X, +Y, -Y, +Z, -Z of
// the OpenEXR frame, each unmirrored seen from inside: +X(1,-v,u) -X(-1,-v,-u) +Y(u,1,-v)
// -Y(u,-1,v) +Z(-u,-v,1) -Z(u,-v,-1)), turned into the glTF frame by d = (z, y, -x)_exr, with
// texel centres as above (docs/spherical-harmonics.md, "Projection").
//
// Every face point is A u + B v + C for three signed unit axes A, B, C (the face's CubeFaceAxes).
// All functions are pure, allocate nothing and are safe for any input; a texel index outside
// the face is a caller error (asserted).
#pragma once

#include <array>
#include <cstddef>

#include "probekit/runtime/core/math.h"

namespace probekit {

enum class CubeLayout : unsigned char {
  gl = 0,       // OpenGL / Direct3D / docs/conventions.md
  openexr = 1,  // OpenEXR envmap cube, rotated into the glTF frame
};

inline constexpr int kCubeFaceCount = 6;

// The face point for face coordinates (u, v) in [-1, 1]^2 is u * a + v * b + c.
struct CubeFaceAxes {
  Vec3 a, b, c;
};

namespace detail {
constexpr Vec3 exr_to_gltf(Vec3 d) { return {d.z, d.y, -d.x}; }
inline constexpr std::array<CubeFaceAxes, 6> kGlFaceAxes = {{
    {{0, 0, -1}, {0, -1, 0}, {1, 0, 0}},   // +X: (1, -v, -u)
    {{0, 0, 1}, {0, -1, 0}, {-1, 0, 0}},   // -X: (-1, -v, u)
    {{1, 0, 0}, {0, 0, 1}, {0, 1, 0}},     // +Y: (u, 1, v)
    {{1, 0, 0}, {0, 0, -1}, {0, -1, 0}},   // -Y: (u, -1, -v)
    {{1, 0, 0}, {0, -1, 0}, {0, 0, 1}},    // +Z: (u, -v, 1)
    {{-1, 0, 0}, {0, -1, 0}, {0, 0, -1}},  // -Z: (-u, -v, -1)
}};
// OpenEXR frame first, then rotated: +X(1,-v,u) -X(-1,-v,-u) +Y(u,1,-v) -Y(u,-1,v) +Z(-u,-v,1) -Z(u,-v,-1).
inline constexpr std::array<CubeFaceAxes, 6> kExrFaceAxes = {{
    {exr_to_gltf({0, 0, 1}), exr_to_gltf({0, -1, 0}), exr_to_gltf({1, 0, 0})},
    {exr_to_gltf({0, 0, -1}), exr_to_gltf({0, -1, 0}), exr_to_gltf({-1, 0, 0})},
    {exr_to_gltf({1, 0, 0}), exr_to_gltf({0, 0, -1}), exr_to_gltf({0, 1, 0})},
    {exr_to_gltf({1, 0, 0}), exr_to_gltf({0, 0, 1}), exr_to_gltf({0, -1, 0})},
    {exr_to_gltf({-1, 0, 0}), exr_to_gltf({0, -1, 0}), exr_to_gltf({0, 0, 1})},
    {exr_to_gltf({1, 0, 0}), exr_to_gltf({0, -1, 0}), exr_to_gltf({0, 0, -1})},
}};
}  // namespace detail

// The axes of face f (0..5) in a layout.
constexpr const CubeFaceAxes& cube_face_axes(CubeLayout layout, int face) {
  return layout == CubeLayout::gl ? detail::kGlFaceAxes[static_cast<std::size_t>(face)]
                                  : detail::kExrFaceAxes[static_cast<std::size_t>(face)];
}

// The (unnormalised) point u a + v b + c on the unit cube.
constexpr Vec3 cube_face_point(CubeLayout layout, int face, float u, float v) {
  const CubeFaceAxes& f = cube_face_axes(layout, face);
  return f.a * u + f.b * v + f.c;
}

// Face coordinate of texel index i on an N-texel edge: 2(i + 0.5)/N - 1.
constexpr double cube_texel_coord(int i, int size) { return 2.0 * (i + 0.5) / size - 1.0; }

// Unit direction through the centre of texel (x, y) of a face of size N.
Vec3 cube_texel_direction(CubeLayout layout, int face, int x, int y, int size);

// Exact solid angle (steradians) of texel (x, y) of an N x N face; the same on every face and in
// every layout. Uses the corner formula Omega = F(x0,y0) - F(x0,y1) - F(x1,y0) + F(x1,y1) with
// F(s, t) = atan2(s t, sqrt(s^2 + t^2 + 1)) in double. The 6 N^2 texels sum to 4 pi.
double cube_texel_solid_angle(int x, int y, int size);

// Where a direction lands: face, texel and the continuous face coordinates.
struct CubeTexel {
  int face = 0;
  int x = 0, y = 0;    // the texel containing the direction (clamped to the face)
  float u = 0, v = 0;  // face coordinates in [-1, 1]
};

// The face whose axis is closest to d (ties go to the lower face index) and the texel hit there.
// d need not be unit length; the zero vector and non-finite input give face 0, texel centre
// region (no UB).
CubeTexel cube_direction_to_texel(CubeLayout layout, const Vec3& d, int size);

}  // namespace probekit
