// Radiance RGBE decoding: the header through stb_image (implementation compiled in
// stb_image_impl.cpp), the pixel data here, checked first and decoded as stb would.
#include "probekit/io/hdr.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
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

// Where the pixel data starts: after the lines up to an empty line, and the size line
// (stbi__hdr_gettoken splits on '\n'). stb tests a line for emptiness by its first character
// as a C string, so a line that begins with a NUL byte ends the header too: the size line is
// the one after it, and so must it be here, or the pixels would be read from another place.
std::size_t pixel_data_start(std::span<const std::uint8_t> bytes) {
  std::size_t pos = 0;
  auto next_line_is_empty = [&]() {
    const std::size_t start = pos;
    while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
    const bool empty = pos == start || bytes[start] == 0;
    if (pos < bytes.size()) ++pos;  // the newline
    return empty;
  };
  next_line_is_empty();  // the signature
  while (pos < bytes.size() && !next_line_is_empty()) {
  }
  next_line_is_empty();  // the size line, already parsed by stbi_info
  return pos;
}

// The pixel data is walked first, as stbi__hdr_load walks it, and any shortfall or zero-length
// run is an error before the image is allocated; decode_rgbe_pixels then trusts the bytes.
// (stb_image 2.27 itself reads past the end of a memory buffer as zero bytes: a truncated flat
// file decoded with black rows, and a truncated run-length scanline never finished.) Returns the problem, or an empty
// string when the data is complete.
std::string check_rgbe_pixel_data(std::span<const std::uint8_t> bytes, int width, int height) {
  std::size_t pos = pixel_data_start(bytes);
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

// stbi__hdr_convert for three components: m * 2^(e - 136), black when e is 0.
void rgbe_to_rgb(const std::uint8_t* rgbe, float* out) {
  if (rgbe[3] == 0) {
    out[0] = out[1] = out[2] = 0.0f;
    return;
  }
  const float f = std::ldexp(1.0f, static_cast<int>(rgbe[3]) - (128 + 8));
  out[0] = static_cast<float>(rgbe[0]) * f;
  out[1] = static_cast<float>(rgbe[1]) * f;
  out[2] = static_cast<float>(rgbe[2]) * f;
}

// Decodes pixel data that check_rgbe_pixel_data accepted, straight into the image, exactly as
// stbi__hdr_load does (including its restart at pixel 1 of row 0 when a row is not
// run-length encoded). stb would decode into a buffer of its own that then had to be copied:
// two full-size float images at once instead of one.
void decode_rgbe_pixels(std::span<const std::uint8_t> bytes, std::size_t pos, ImageRgb& image) {
  const auto w = static_cast<std::size_t>(image.width);
  const auto h = static_cast<std::size_t>(image.height);
  float* const out = image.pixels.data();
  auto flat_from = [&](std::size_t first_pixel) {
    for (std::size_t p = first_pixel; p < w * h; ++p, pos += 4) rgbe_to_rgb(&bytes[pos], out + 3 * p);
  };
  if (image.width < 8 || image.width >= 32768) return flat_from(0);
  std::vector<std::uint8_t> scanline(4 * w);
  for (std::size_t row = 0; row < h; ++row) {
    if (!(bytes[pos] == 2 && bytes[pos + 1] == 2 && (bytes[pos + 2] & 0x80) == 0)) {
      rgbe_to_rgb(&bytes[pos], out);
      pos += 4;
      return flat_from(1);
    }
    pos += 4;
    for (std::size_t component = 0; component < 4; ++component) {
      for (std::size_t x = 0; x < w;) {
        std::size_t count = bytes[pos++];
        if (count > 128) {
          count -= 128;
          const std::uint8_t value = bytes[pos++];
          for (std::size_t k = 0; k < count; ++k) scanline[4 * (x + k) + component] = value;
        } else {
          for (std::size_t k = 0; k < count; ++k) scanline[4 * (x + k) + component] = bytes[pos + k];
          pos += count;
        }
        x += count;
      }
    }
    for (std::size_t x = 0; x < w; ++x) rgbe_to_rgb(&scanline[4 * x], out + 3 * (row * w + x));
  }
}

// The fewest bytes of pixel data that can hold width x height: 4 a pixel when flat; with
// run-length rows, 4 bytes of row header and, per component, a 2-byte run for every 127 pixels.
std::uint64_t least_pixel_bytes(int width, int height) {
  const auto w = static_cast<std::uint64_t>(width);
  const auto h = static_cast<std::uint64_t>(height);
  if (width < 8 || width >= 32768) return 4 * w * h;
  return h * (4 + 4 * 2 * ((w + 126) / 127));
}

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

  // Before the data is walked, and long before the image is allocated (12 bytes a pixel).
  const std::uint64_t data_bytes = bytes.size() - std::min(bytes.size(), pixel_data_start(bytes));
  if (const std::uint64_t least = least_pixel_bytes(width, height); data_bytes < least) {
    return Error{name, "pixels",
                 "the header declares " + std::to_string(width) + " x " + std::to_string(height) +
                     " pixels, which need at least " + std::to_string(least) + " bytes of pixel data; the file has " +
                     std::to_string(data_bytes) + " (truncated, or a forged size line)"};
  }
  if (std::string problem = check_rgbe_pixel_data(bytes, width, height); !problem.empty()) {
    return Error{name, "pixels", problem};
  }
  ImageRgb image(width, height);
  decode_rgbe_pixels(bytes, pixel_data_start(bytes), image);
  return image;
}

Result<ImageRgb> read_hdr(const std::filesystem::path& path, const ImageLimits& limits) {
  Result<std::vector<std::uint8_t>> bytes =
      detail::read_signed_file(path, detail::Signature::radiance_hdr, kMaxReadFileBytes);
  if (!bytes.ok()) return bytes.error();
  return read_hdr_from_memory(*bytes, path.string(), limits);
}

}  // namespace probekit::io
