// PNG encoding through stb_image_write (implementation compiled in stb_image_write_impl.cpp).
#include "probekit/io/png.h"

#include <climits>
#include <string>

#include <stb_image_write.h>

#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"

namespace probekit::io {
namespace {

// stbi_write_png_to_func hands the encoded file over in pieces.
void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

}  // namespace

Result<std::vector<std::uint8_t>> encode_png(const ImageRgb8& image) {
  const std::string name = "<memory>";
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 3) {
    return Error{name, "", "cannot write an empty or inconsistent image as PNG", ErrorKind::invalid_argument};
  }
  if (image.width > INT_MAX / 3) return Error{name, "", "image too wide for PNG output", ErrorKind::limit};
  std::vector<std::uint8_t> out;
  const int ok =
      stbi_write_png_to_func(append_bytes, &out, image.width, image.height, 3, image.pixels.data(), image.width * 3);
  if (ok == 0 || out.empty()) return Error{name, "", "PNG encoding failed", ErrorKind::internal};
  return out;
}

Status write_png(const std::filesystem::path& path, const ImageRgb8& image) {
  Result<std::vector<std::uint8_t>> bytes = encode_png(image);
  if (!bytes.ok()) return Error{path.string(), bytes.error().element, bytes.error().message, bytes.error().kind};
  return write_file_atomic(path, *bytes);
}

}  // namespace probekit::io
