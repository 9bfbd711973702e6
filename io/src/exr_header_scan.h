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

}  // namespace probekit::io::detail
