// Probe cubemaps of a volume gathered into one EXR image, for inspecting a bake.
//
// Layout: every probe is a horizontal strip of its six faces, left to right +X, -X, +Y, -Y,
// +Z, -Z (each face N x N in the capture layout of capture.h, CubeLayout::gl, rows top to
// bottom); probe (i, j, k) of a volume with density (nx, ny, nz) occupies the strip whose top
// left pixel is (6 N i, N (j + ny k)). The image is 6 N nx wide and N ny nz high, stored as
// half RGB with ZIP compression (the values are the 16F texels the SH was projected from, so
// nothing is lost).
#pragma once

#include <filesystem>

#include "probekit/bake/bake.h"
#include "probekit/io/image.h"
#include "probekit/runtime/core/error.h"

namespace probekit::bake {

// Largest atlas edge in pixels (OpenEXR's own limit is far higher; viewers are not).
inline constexpr int kMaxAtlasDimension = 1 << 16;

// The atlas as a float image. Errors when the layout would exceed kMaxAtlasDimension on an edge
// or the cubemaps do not match their density and face size.
Result<io::ImageRgb> cubemap_atlas_image(const VolumeCubemaps& cubemaps);

// The atlas written as an EXR through a temporary file and a rename.
Status write_cubemap_atlas(const std::filesystem::path& path, const VolumeCubemaps& cubemaps);

}  // namespace probekit::bake
