// OpenEXR images: reading (scanline and tiled files, level 0 of mip-mapped ones) and writing
// (half or float RGB), through OpenEXR 3.1 (Debian libopenexr-dev).
//
// Reading decodes the R, G and B channels as 32-bit float, whatever they are stored as (half to
// float is exact); A and every other channel are ignored. A file with no R, G or B but a Y
// (luminance) channel is read as grey (Y copied to R, G and B), or, when it also has the chroma
// channels RY and BY (OpenEXR's luminance/chroma storage), converted back to RGB by OpenEXR's
// RgbaInputFile. A missing one of R, G, B reads as 0. Row 0 of the result is the top
// row of the data window (dataWindow.min.y); the display window is ignored. Values are kept as
// they are: NaN, Inf and negative values pass through (see image_value_stats in image.h).
//
// Safe on untrusted data: the header's data window and tile size are checked against
// ImageLimits by our own bounds-checked scan of the header before OpenEXR allocates anything,
// and every exception OpenEXR throws (truncated data, bad compression streams, unsupported
// features) becomes an Error naming the file. Nothing is thrown out of these functions.
//
// The envmap attribute is reported, not acted on: the cube-map re-layout into our D3D/GL faces
// lives in cube_layout.h, and environment_io.h decides the layout of an environment image.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "probekit/io/image.h"
#include "probekit/runtime/core/error.h"

namespace probekit::io {

// The OpenEXR standard "envmap" attribute (ImfEnvmap.h).
enum class ExrEnvmap {
  none,     // no envmap attribute
  latlong,  // ENVMAP_LATLONG
  cube,     // ENVMAP_CUBE: N x 6N, OpenEXR's own face layout (see cube_layout.h)
};

// How an EXR stores its pixels (channel type of the channels that were read).
enum class ExrPixelType { half, float32, uint32 };

// What the header said, besides the pixels.
struct ExrInfo {
  int width = 0;        // data window width
  int height = 0;       // data window height
  bool tiled = false;   // tiled file (level 0 was read if it has mip or rip levels)
  int level_count = 1;  // mip-map levels (rip maps: levels in x); 1 for scanline files
  ExrEnvmap envmap = ExrEnvmap::none;
  ExrPixelType pixel_type = ExrPixelType::half;  // type of the first channel read
  std::string channels;    // the channels the RGB came from: "R,G,B" (those present), "Y" or "Y,RY,BY"
  bool has_alpha = false;  // an A channel exists (it is ignored)
  std::string comments;    // the "comments" attribute, empty if absent
};

struct ExrImage {
  ImageRgb image;
  ExrInfo info;
};

// True when bytes start with the OpenEXR magic number (76 2f 31 01).
bool is_exr(std::span<const std::uint8_t> bytes);

// Decodes an EXR held in memory. name is used in error messages only (a path, or "<memory>").
// The bytes are not kept; the caller keeps them alive for the duration of the call.
Result<ExrImage> read_exr_from_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                                      const ImageLimits& limits = {});

// Reads a whole file and decodes it with read_exr_from_memory.
Result<ExrImage> read_exr(const std::filesystem::path& path, const ImageLimits& limits = {});

enum class ExrCompression {
  none,  // fastest to write, largest
  zip,   // lossless, 16-line zlib blocks: the usual choice for environment maps
  piz,   // lossless wavelet: smaller on noisy photographic data
};

struct ExrWriteOptions {
  ExrPixelType pixel_type = ExrPixelType::half;  // half or float32 (uint32 is not written)
  ExrCompression compression = ExrCompression::zip;
  // Written as the envmap attribute when not none. cube requires height == 6 * width and the
  // faces in OpenEXR's layout (cube_layout.h converts ours).
  ExrEnvmap envmap = ExrEnvmap::none;
  std::string comments;  // written as the "comments" attribute when not empty
};

// Encodes an RGB image as a single-part scanline EXR with channels R, G, B. Floats that do not
// fit a half become +-Inf (round to nearest even, OpenEXR's conversion); NaN stays NaN. Fails
// (an Error, nothing thrown) for an empty image, a cube envmap with the wrong shape, or
// uint32 pixels.
Result<std::vector<std::uint8_t>> encode_exr(const ImageRgb& image, const ExrWriteOptions& options = {});

// encode_exr, then probekit::write_file_atomic: a temporary file beside path renamed into place.
Status write_exr(const std::filesystem::path& path, const ImageRgb& image, const ExrWriteOptions& options = {});

}  // namespace probekit::io
