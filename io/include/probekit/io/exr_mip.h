// Mip-mapped OpenEXR images: writing every level of a tiled MIPMAP_LEVELS file, and reading
// every level back (exr.h reads level 0 only).
//
// Level structure (OpenEXR's "Technical Introduction", tiled images; ImfTiledOutputFile.h): a
// mip-mapped file of W x H pixels with rounding mode ROUND_DOWN has
//   levels = floor(log2(max(W, H))) + 1, level k of max(1, floor(W / 2^k)) x max(1, floor(H / 2^k))
// pixels, down to 1 x 1. The caller provides exactly these levels (exr_mip_level_size gives the
// sizes); the file stores what it is given, it does not filter.
//
// Cube maps: an OpenEXR cube map (envmap = cube) is N x 6N with the faces in OpenEXR's layout
// (cube_layout.h). With N a power of two, levels 0..log2(N) are cube maps of face size N / 2^k
// (N / 2^k x 6N / 2^k); the last two levels (1 x 3 and 1 x 1) are not cube maps but OpenEXR
// requires them. exrenvmap (OpenEXR's own tool) writes cube maps the same way: tiled, mip-mapped,
// levels rounded down.
//
// Reading is safe on untrusted bytes: read_exr_mip_levels_from_memory first runs exr.h's reader
// (header scan against ImageLimits before any allocation, every tile of every level proven
// present), so every level it then reads is no larger than level 0, which the limits admitted.
// Rip-mapped files are refused (an Error). Every OpenEXR exception becomes an Error naming the file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "probekit/io/exr.h"
#include "probekit/io/image.h"
#include "probekit/runtime/core/error.h"

namespace probekit::io {

// Tile edge used by the writer (OpenEXR's and exrenvmap's usual size; smaller levels fit in
// one tile).
inline constexpr int kExrMipTileSize = 64;

// floor(log2(max(width, height))) + 1 for width, height >= 1 (asserted).
int exr_mip_level_count(int width, int height);

struct ExrLevelSize {
  int width = 0;
  int height = 0;
  friend constexpr bool operator==(const ExrLevelSize&, const ExrLevelSize&) = default;
};
// The size of level `level` (0 <= level < exr_mip_level_count, asserted), rounded down.
ExrLevelSize exr_mip_level_size(int width, int height, int level);

// Encodes levels[0..] as one tiled, mip-mapped (MIPMAP_LEVELS, ROUND_DOWN) single-part EXR with
// channels R, G, B. levels.size() must equal exr_mip_level_count of level 0 and every level
// must have its size (an Error otherwise, nothing thrown). Half output rounds to nearest even
// with overflow to Inf, as encode_exr; options.envmap = cube requires level 0 to be N x 6N.
Result<std::vector<std::uint8_t>> encode_exr_mipmapped(std::span<const ImageRgb> levels,
                                                       const ExrWriteOptions& options = {});

// encode_exr_mipmapped, then write_file_atomic (temporary file beside path, then a rename).
Status write_exr_mipmapped(const std::filesystem::path& path, std::span<const ImageRgb> levels,
                           const ExrWriteOptions& options = {});

struct ExrMipChain {
  std::vector<ImageRgb> levels;  // level 0 first; one level for scanline and single-level files
  ExrInfo info;                  // of level 0 (exr.h)
};

// Decodes every level of an EXR held in memory (scanline and one-level tiled files give one
// level). name is used in errors only.
Result<ExrMipChain> read_exr_mip_levels_from_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                                                    const ImageLimits& limits = {});

// Reads a whole file and decodes it with read_exr_mip_levels_from_memory.
Result<ExrMipChain> read_exr_mip_levels(const std::filesystem::path& path, const ImageLimits& limits = {});

}  // namespace probekit::io
