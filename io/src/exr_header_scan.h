// A bounds-checked scan of the first header of an OpenEXR file, done before OpenEXR itself is
// given the bytes.
//
// Why: OpenEXR sizes its line-offset tables, tile buffers and our frame buffer from the data
// window and tile description in the header. A forged header (a 2^31-row data window in a
// 200-byte file) would make it allocate, and touch, gigabytes before it notices the data is
// missing. This scan reads only what the size checks need (the version field, dataWindow and
// tiles) with every offset checked against the buffer, so the limits in ImageLimits are applied
// first. The layout follows the OpenEXR file-format document ("openexrfilelayout"): magic,
// version field, then attributes (name\0 type\0 int32 size, value) ending with an empty name.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"

namespace probekit::io::detail {

struct ExrHeaderScan {
  int version = 0;                 // low 8 bits of the version field (2 for every current file)
  bool single_part_tiled = false;  // version flag 0x200
  bool non_image = false;          // version flag 0x800: deep data
  bool multipart = false;          // version flag 0x1000
  bool has_data_window = false;
  std::int64_t width = 0;  // dataWindow max.x - min.x + 1, computed in 64 bits
  std::int64_t height = 0;
  bool has_tiles = false;
  std::uint32_t tile_width = 0;
  std::uint32_t tile_height = 0;
  std::uint8_t tile_level_mode = 0;  // 0 one level, 1 mip-map, 2 rip-map (the tiledesc mode's low 4 bits)
  bool tile_round_up = false;        // the tiledesc mode's rounding bit
  int compression = -1;              // the compression attribute (Imf::Compression's values), -1 when absent
  // The channel list's sample sizes and sampling rates; empty when the list was not readable.
  struct Channel {
    int bytes = 0;  // 2 for half, 4 for float and uint
    int x_sampling = 1;
    int y_sampling = 1;
  };
  std::vector<Channel> channels;
  std::size_t header_end = 0;  // offset just past the header's terminating empty name
};

struct ExrHeaderScanResult {
  bool ok = false;
  std::string problem;                    // set when !ok: what is wrong, for an Error message
  ErrorKind kind = ErrorKind::malformed;  // unsupported for a file version this reader does not read
  ExrHeaderScan header;
};

// Scans the first header. Never reads outside bytes. Reports a missing magic number, a
// truncated or malformed header, and a data window or tile attribute of the wrong size; it does
// not check attributes it does not read (OpenEXR does that next).
ExrHeaderScanResult scan_exr_header(std::span<const std::uint8_t> bytes);

// Checks that a single-part file can hold the image its header declares, before anything is
// sized from the header: the offset table and a chunk header per chunk must fit in the file,
// every offset must point inside it, and the bytes after the table must be enough for the
// pixel data at the best ratio the file's compression can reach (1:1 uncompressed, 64:1 RLE,
// 1032:1 deflate, ...; PIZ and DWA have no useful bound and get the structural checks only).
// Returns the problem, or an empty string. Multi-part files and headers this scan could not
// fully read (unknown compression, no tile description) are left to OpenEXR.
std::string check_exr_chunks(const ExrHeaderScan& header, std::span<const std::uint8_t> bytes);

}  // namespace probekit::io::detail
