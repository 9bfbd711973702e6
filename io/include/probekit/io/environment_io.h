// Reading and writing environment images (environment.h) from OpenEXR and Radiance HDR files.
//
// The format is recognised from the first bytes (the magic number), never from the file name.
// The layout is decided in this order:
//  1. An EXR with the envmap attribute ENVMAP_CUBE: OpenEXR's cube layout (N x 6N required),
//     re-laid out into our D3D/GL faces by the exact permutation of cube_layout.h.
//  2. An EXR with ENVMAP_LATLONG: a lat-long map. OpenEXR's lat-long convention equals ours
//     after the same +90 degree turn about +Y that cube_layout.h applies to cubes, so the pixels
//     are used as they are (KernerEnvLatLong.exr and KernerEnvCube.exr give the same SH).
//  3. Any image that is N x 6N (height exactly 6 x width) without an envmap attribute: a
//     vertical strip of six faces already in our D3D/GL orientation and face order (what
//     write_environment_exr writes by default, and ../shared/oracles/synthetic/sky_sun_cube64.exr).
//  4. Anything else: a lat-long map, whatever its aspect ratio.
//
// Safe on untrusted data: every failure (unknown format, truncation, corrupt data, a cube
// attribute on a non-cube shape, sizes over ImageLimits) is an Error naming the file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "probekit/io/environment.h"
#include "probekit/io/exr.h"
#include "probekit/io/image.h"
#include "probekit/runtime/core/error.h"

namespace probekit::io {

enum class ImageFileFormat { openexr, radiance_hdr };

// Which rule above chose the layout.
enum class SourceLayout {
  latlong,          // rule 4 (or any Radiance lat-long)
  openexr_latlong,  // rule 2
  openexr_cube,     // rule 1: converted from OpenEXR's cube layout
  cube_strip,       // rule 3: N x 6N strip used as it is
};

struct EnvironmentFile {
  EnvironmentImage environment;
  ImageFileFormat format = ImageFileFormat::openexr;
  SourceLayout source_layout = SourceLayout::latlong;
};

// Short names for reports and JSON: "OpenEXR", "Radiance HDR"; "latlong", "openexr_latlong",
// "openexr_cube", "cube_strip"; "latlong", "cube".
const char* to_string(ImageFileFormat format);
const char* to_string(SourceLayout layout);
const char* to_string(EnvironmentLayout layout);

// Decodes an environment image held in memory. name is used in error messages only.
Result<EnvironmentFile> read_environment_from_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                                                     const ImageLimits& limits = {});

// Reads a whole file (refusing directories and unreadable paths with an Error) and decodes it.
Result<EnvironmentFile> read_environment(const std::filesystem::path& path, const ImageLimits& limits = {});

// How write_environment_exr stores a cube.
enum class CubeFileLayout {
  strip,           // our faces and orientation, N x 6N, no envmap attribute (rule 3 reads it back)
  openexr_envmap,  // OpenEXR's cube layout with envmap = cube, for OpenEXR-aware viewers
};

struct EnvironmentWriteOptions {
  ExrPixelType pixel_type = ExrPixelType::half;
  ExrCompression compression = ExrCompression::zip;
  CubeFileLayout cube_layout = CubeFileLayout::strip;
};

// Writes an environment as an EXR (temporary file + rename) that read_environment reads back
// to the same layout and, for float32 pixels, the same values. A lat-long map is written with
// envmap = latlong (rule 2), so it reads back as lat-long even when it happens to be N x 6N. A
// cube strip gets a comments attribute that names its layout. The environment must be valid()
// (an Error otherwise).
Status write_environment_exr(const std::filesystem::path& path, const EnvironmentImage& environment,
                             const EnvironmentWriteOptions& options = {});

}  // namespace probekit::io
