// Bounds-checked scan of an OpenEXR header (see exr_header_scan.h).
#include "exr_header_scan.h"

#include <cstddef>
#include <cstring>

namespace probekit::io::detail {
namespace {

constexpr std::uint8_t kMagic[4] = {0x76, 0x2f, 0x31, 0x01};
constexpr std::uint32_t kFlagTiled = 0x200;
constexpr std::uint32_t kFlagLongNames = 0x400;
constexpr std::uint32_t kFlagNonImage = 0x800;
constexpr std::uint32_t kFlagMultipart = 0x1000;

// Little-endian reads at an offset the caller has checked.
std::uint32_t load_u32(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) | (static_cast<std::uint32_t>(b[at + 3]) << 24);
}
std::int32_t load_i32(std::span<const std::uint8_t> b, std::size_t at) {
  const std::uint32_t u = load_u32(b, at);
  std::int32_t s;
  std::memcpy(&s, &u, sizeof s);
  return s;
}

// Reads a NUL-terminated string of at most max_length characters starting at pos. Returns
// false if the buffer ends first or the string is too long.
bool read_name(std::span<const std::uint8_t> b, std::size_t& pos, std::size_t max_length, std::string& out) {
  out.clear();
  while (pos < b.size()) {
    const std::uint8_t c = b[pos++];
    if (c == 0) return true;
    if (out.size() == max_length) return false;
    out.push_back(static_cast<char>(c));
  }
  return false;
}

ExrHeaderScanResult fail(std::string problem, ErrorKind kind = ErrorKind::malformed) {
  ExrHeaderScanResult r;
  r.problem = std::move(problem);
  r.kind = kind;
  return r;
}

}  // namespace

ExrHeaderScanResult scan_exr_header(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 4 || std::memcmp(bytes.data(), kMagic, 4) != 0) {
    return fail("not an OpenEXR file (no OpenEXR magic number)");
  }
  if (bytes.size() < 8) return fail("truncated OpenEXR header (no version field)");
  ExrHeaderScanResult result;
  ExrHeaderScan& h = result.header;
  const std::uint32_t version_field = load_u32(bytes, 4);
  h.version = static_cast<int>(version_field & 0xffu);
  h.single_part_tiled = (version_field & kFlagTiled) != 0;
  h.non_image = (version_field & kFlagNonImage) != 0;
  h.multipart = (version_field & kFlagMultipart) != 0;
  if (h.version != 2)
    return fail("unsupported OpenEXR file version " + std::to_string(h.version), ErrorKind::unsupported);
  const std::size_t max_name = (version_field & kFlagLongNames) != 0 ? 255 : 31;

  std::size_t pos = 8;
  std::string name;
  std::string type;
  for (;;) {
    if (pos >= bytes.size()) return fail("truncated OpenEXR header");
    if (bytes[pos] == 0) break;  // an empty attribute name ends the header
    if (!read_name(bytes, pos, max_name, name)) return fail("truncated or malformed OpenEXR header (attribute name)");
    if (!read_name(bytes, pos, max_name, type)) {
      return fail("truncated or malformed OpenEXR header (type of attribute '" + name + "')");
    }
    if (bytes.size() - pos < 4) return fail("truncated OpenEXR header (size of attribute '" + name + "')");
    const std::int32_t size = load_i32(bytes, pos);
    pos += 4;
    if (size < 0) return fail("malformed OpenEXR header (attribute '" + name + "' has a negative size)");
    if (static_cast<std::size_t>(size) > bytes.size() - pos) {
      return fail("truncated OpenEXR header (value of attribute '" + name + "')");
    }
    if (name == "dataWindow") {
      if (type != "box2i" || size != 16) return fail("malformed OpenEXR header (dataWindow is not a box2i)");
      const std::int64_t min_x = load_i32(bytes, pos);
      const std::int64_t min_y = load_i32(bytes, pos + 4);
      const std::int64_t max_x = load_i32(bytes, pos + 8);
      const std::int64_t max_y = load_i32(bytes, pos + 12);
      h.has_data_window = true;
      h.width = max_x - min_x + 1;
      h.height = max_y - min_y + 1;
    } else if (name == "tiles") {
      if (type != "tiledesc" || size != 9) return fail("malformed OpenEXR header (tiles is not a tiledesc)");
      h.has_tiles = true;
      h.tile_width = load_u32(bytes, pos);
      h.tile_height = load_u32(bytes, pos + 4);
    }
    pos += static_cast<std::size_t>(size);
  }
  if (!h.has_data_window) return fail("malformed OpenEXR header (no dataWindow attribute)");
  result.ok = true;
  return result;
}

}  // namespace probekit::io::detail
