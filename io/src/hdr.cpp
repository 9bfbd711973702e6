// Radiance RGBE decoding through stb_image (implementation compiled in stb_image_impl.cpp).
#include "probekit/io/hdr.h"

#include <climits>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <stb_image.h>

#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "signed_read.h"

namespace probekit::io {
namespace {

bool starts_with(std::span<const std::uint8_t> bytes, const char* text) {
  const std::size_t n = std::strlen(text);
  return bytes.size() >= n && std::memcmp(bytes.data(), text, n) == 0;
}

// stb_image 2.27 reads past the end of a memory buffer as zero bytes instead of failing: a
// truncated flat file decodes with black rows, and a truncated run-length-encoded scanline
// reads "runs" of length 0 and never finishes (an endless loop). So the pixel data is walked
// here first, exactly as stbi__hdr_load will walk it, and any shortfall or zero-length run is an
// error before stb sees the bytes. Returns the problem, or an empty string when the data is
// complete.
std::string check_rgbe_pixel_data(std::span<const std::uint8_t> bytes, int width, int height) {
  // Header: lines up to an empty line, then the size line (stbi__hdr_gettoken splits on '\n').
  std::size_t pos = 0;
  auto next_line_is_empty = [&]() {
    const std::size_t start = pos;
    while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
    const bool empty = pos == start;
    if (pos < bytes.size()) ++pos;  // the newline
    return empty;
  };
  next_line_is_empty();  // the signature
  while (pos < bytes.size() && !next_line_is_empty()) {
  }
  next_line_is_empty();  // the size line, already parsed by stbi_info
  const std::size_t w = static_cast<std::size_t>(width);
  const std::size_t h = static_cast<std::size_t>(height);
  const std::size_t flat_bytes = 4 * w * h;
  auto left = [&]() { return bytes.size() - pos; };

  if (width < 8 || width >= 32768) {
    // stb reads such images as flat RGBE quadruples.
    return left() >= flat_bytes ? std::string() : "truncated pixel data (flat RGBE)";
  }
  for (std::size_t row = 0; row < h; ++row) {
    if (left() < 4) return "truncated pixel data (row " + std::to_string(row) + ")";
    const bool rle = bytes[pos] == 2 && bytes[pos + 1] == 2 && (bytes[pos + 2] & 0x80) == 0;
    if (!rle) {
      // stb then restarts at pixel 1 of row 0 and reads the whole image as flat quadruples
      // from here (the four bytes just looked at are pixel 0).
      return left() >= flat_bytes ? std::string() : "truncated pixel data (flat RGBE)";
    }
    const std::size_t length = (static_cast<std::size_t>(bytes[pos + 2]) << 8) | bytes[pos + 3];
    pos += 4;
    if (length != w)
      return "corrupt run-length data (scanline length " + std::to_string(length) + ", row " + std::to_string(row) +
             ")";
    for (int component = 0; component < 4; ++component) {
      std::size_t filled = 0;
      while (filled < w) {
        if (left() < 1) return "truncated pixel data (row " + std::to_string(row) + ")";
        std::size_t count = bytes[pos++];
        if (count > 128) {
          count -= 128;
          if (left() < 1) return "truncated pixel data (row " + std::to_string(row) + ")";
          ++pos;
        } else {
          if (count == 0) return "corrupt run-length data (empty run, row " + std::to_string(row) + ")";
          if (left() < count) return "truncated pixel data (row " + std::to_string(row) + ")";
          pos += count;
        }
        if (count > w - filled) return "corrupt run-length data (run past the end of row " + std::to_string(row) + ")";
        filled += count;
      }
    }
  }
  return {};
}

struct StbFree {
  void operator()(float* p) const { stbi_image_free(p); }
};

}  // namespace

bool is_radiance_hdr(std::span<const std::uint8_t> bytes) {
  return starts_with(bytes, "#?RADIANCE") || starts_with(bytes, "#?RGBE");
}

Result<ImageRgb> read_hdr_from_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                                      const ImageLimits& limits) {
  if (!is_radiance_hdr(bytes)) return Error{name, "", "not a Radiance HDR file (no #?RADIANCE or #?RGBE signature)"};
  // stb takes an int length.
  if (bytes.size() > static_cast<std::size_t>(INT_MAX)) {
    return Error{name, "", "file too large for the Radiance decoder", ErrorKind::limit};
  }
  const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
  const int length = static_cast<int>(bytes.size());

  // The header alone first: stbi_info parses the size line without touching pixel data, so
  // the limits apply before the decoder allocates width * height * 3 floats.
  int width = 0;
  int height = 0;
  int components = 0;
  if (stbi_info_from_memory(data, length, &width, &height, &components) == 0) {
    return Error{name, "header", std::string("cannot read the Radiance header: ") + stbi_failure_reason()};
  }
  if (width <= 0 || height <= 0) return Error{name, "header", "empty image"};
  if (width > limits.max_dimension || height > limits.max_dimension ||
      static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) > limits.max_pixels) {
    return Error{name, "header",
                 "image size " + std::to_string(width) + " x " + std::to_string(height) + " exceeds the limits",
                 ErrorKind::limit};
  }

  if (std::string problem = check_rgbe_pixel_data(bytes, width, height); !problem.empty()) {
    return Error{name, "pixels", problem};
  }

  int w = 0;
  int h = 0;
  const std::unique_ptr<float, StbFree> pixels(stbi_loadf_from_memory(data, length, &w, &h, &components, 3));
  if (pixels == nullptr) {
    return Error{name, "", std::string("cannot decode the Radiance image: ") + stbi_failure_reason()};
  }
  if (w != width || h != height) return Error{name, "", "inconsistent Radiance header"};
  ImageRgb image(w, h);
  std::memcpy(image.pixels.data(), pixels.get(), image.pixels.size() * sizeof(float));
  return image;
}

Result<ImageRgb> read_hdr(const std::filesystem::path& path, const ImageLimits& limits) {
  Result<std::vector<std::uint8_t>> bytes =
      detail::read_signed_file(path, detail::Signature::radiance_hdr, kMaxReadFileBytes);
  if (!bytes.ok()) return bytes.error();
  return read_hdr_from_memory(*bytes, path.string(), limits);
}

}  // namespace probekit::io
