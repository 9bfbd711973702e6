// OpenEXR cube layout <-> D3D/GL cube layout in glTF axes: the texel permutation documented in
// cube_layout.h.
#include "probekit/io/cube_layout.h"

#include <cstring>

#include "probekit/runtime/core/assert.h"

namespace probekit::io {
namespace {

// Our face indices (docs/conventions.md order).
constexpr int kPosX = 0, kNegX = 1, kPosY = 2, kNegY = 3, kPosZ = 4, kNegZ = 5;

std::size_t texel_offset(const CubeTexelIndex& t, int n) {
  const auto un = static_cast<std::size_t>(n);
  return ((static_cast<std::size_t>(t.face) * un + static_cast<std::size_t>(t.y)) * un +
          static_cast<std::size_t>(t.x)) *
         3;
}

}  // namespace

CubeTexelIndex openexr_cube_texel_to_ours(CubeTexelIndex exr, int n) {
  PROBEKIT_ASSERT(exr.face >= 0 && exr.face < 6 && exr.x >= 0 && exr.x < n && exr.y >= 0 && exr.y < n,
                  "texel outside the cube map");
  const int c = exr.x;
  const int r = exr.y;
  const int last = n - 1;
  switch (exr.face) {
    case 0: return {kNegZ, last - c, r};         // exr +X = glTF -Z
    case 1: return {kPosZ, last - c, r};         // exr -X = glTF +Z
    case 2: return {kPosY, last - r, last - c};  // exr +Y = glTF +Y
    case 3: return {kNegY, r, c};                // exr -Y = glTF -Y
    case 4: return {kPosX, last - c, r};         // exr +Z = glTF +X
    default: return {kNegX, last - c, r};        // exr -Z = glTF -X
  }
}

ImageRgb cube_from_openexr_layout(const ImageRgb& exr_strip) {
  const int n = exr_strip.width;
  PROBEKIT_ASSERT(n > 0 && static_cast<long long>(exr_strip.height) == 6LL * n, "a strip of faces is 6 faces high");
  ImageRgb out(n, exr_strip.height);
  for (int face = 0; face < 6; ++face) {
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) {
        const CubeTexelIndex from{face, c, r};
        const CubeTexelIndex to = openexr_cube_texel_to_ours(from, n);
        std::memcpy(&out.pixels[texel_offset(to, n)], &exr_strip.pixels[texel_offset(from, n)], 3 * sizeof(float));
      }
    }
  }
  return out;
}

ImageRgb cube_to_openexr_layout(const ImageRgb& our_strip) {
  const int n = our_strip.width;
  PROBEKIT_ASSERT(n > 0 && static_cast<long long>(our_strip.height) == 6LL * n, "a strip of faces is 6 faces high");
  ImageRgb out(n, our_strip.height);
  for (int face = 0; face < 6; ++face) {
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) {
        const CubeTexelIndex exr{face, c, r};
        const CubeTexelIndex ours = openexr_cube_texel_to_ours(exr, n);
        std::memcpy(&out.pixels[texel_offset(exr, n)], &our_strip.pixels[texel_offset(ours, n)], 3 * sizeof(float));
      }
    }
  }
  return out;
}

}  // namespace probekit::io
