// PNG writing (8-bit RGB) through stb_image_write (Debian libstb-dev).
//
// The pixels given are already display-encoded 8-bit values (sRGB for pictures a person looks
// at): tone mapping and the sRGB transfer belong to the caller (probekit/hdr/tonemap.h);
// this file only packs and writes. Nothing here reads untrusted data.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "probekit/runtime/core/error.h"

namespace probekit::io {

// An 8-bit RGB image, rows top to bottom, RGB interleaved: width * height * 3 bytes.
struct ImageRgb8 {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;

  ImageRgb8() = default;
  ImageRgb8(int w, int h)
      : width(w), height(h), pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3, 0) {}
};

// Encodes as a PNG file in memory (zlib-compressed, no ancillary chunks, so the same pixels
// always give the same bytes). Fails for an empty or inconsistent image.
Result<std::vector<std::uint8_t>> encode_png(const ImageRgb8& image);

// encode_png, then probekit::write_file_atomic (temporary file beside path, then a rename).
Status write_png(const std::filesystem::path& path, const ImageRgb8& image);

}  // namespace probekit::io
