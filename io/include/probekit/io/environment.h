// An environment image: the distant radiance around a point, as a latitude-longitude map or a
// cubemap, in the layouts ../shared/DESIGN.md fixes (glTF frame, +Y up). This is what the SH
// projection and the tools take; environment_io.h reads and writes it.
#pragma once

#include <cstddef>
#include <span>

#include "probekit/io/image.h"
#include "probekit/runtime/core/assert.h"

namespace probekit::io {

enum class EnvironmentLayout {
  // Any W x H image with the lat-long mapping of docs/conventions.md: row 0 is +Y, the image
  // centre is +X, u = 1/4 is -Z.
  latlong,
  // Six N x N faces stacked top to bottom in one N x 6N image, in the order +X, -X, +Y, -Y,
  // +Z, -Z, each in the D3D/GL orientation of docs/conventions.md (texel (x, y) of +X looks
  // along (1, -v, -u)).
  cube,
};

struct EnvironmentImage {
  EnvironmentLayout layout = EnvironmentLayout::latlong;
  ImageRgb image;  // float RGB; for a cube, face k occupies rows k*N .. k*N + N - 1

  // The face size N of a cube (image.width); 0 for a lat-long map.
  int face_size() const { return layout == EnvironmentLayout::cube ? image.width : 0; }

  // Face k (0..5) of a cube: N * N * 3 floats, rows top to bottom. Only for cubes (asserted).
  std::span<const float> face(int k) const {
    PROBEKIT_ASSERT(layout == EnvironmentLayout::cube && k >= 0 && k < 6, "face index of a cube map out of range");
    const std::size_t n = static_cast<std::size_t>(image.width);
    return std::span<const float>(image.pixels).subspan(static_cast<std::size_t>(k) * n * n * 3, n * n * 3);
  }
  std::span<float> face(int k) {
    PROBEKIT_ASSERT(layout == EnvironmentLayout::cube && k >= 0 && k < 6, "face index of a cube map out of range");
    const std::size_t n = static_cast<std::size_t>(image.width);
    return std::span<float>(image.pixels).subspan(static_cast<std::size_t>(k) * n * n * 3, n * n * 3);
  }

  // True when the image has the shape its layout needs (a cube is N x 6N with N >= 1).
  bool valid() const {
    if (image.empty()) return false;
    return layout == EnvironmentLayout::latlong || static_cast<long long>(image.height) == 6LL * image.width;
  }
};

}  // namespace probekit::io
