// Bounds-checked scan of an OpenEXR header (see exr_header_scan.h).
#include "exr_header_scan.h"

#include <algorithm>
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

// A channel list: name\0, int32 pixel type, uint8 pLinear, three reserved bytes, int32
// xSampling, int32 ySampling; an empty name ends it. Empty when the list is malformed, which
// OpenEXR reports itself.
std::vector<ExrHeaderScan::Channel> read_channel_list(std::span<const std::uint8_t> list) {
  std::vector<ExrHeaderScan::Channel> out;
  std::size_t pos = 0;
  std::string name;
  for (;;) {
    if (pos >= list.size()) return {};
    if (list[pos] == 0) return out;
    if (!read_name(list, pos, 255, name) || list.size() - pos < 16) return {};
    const std::int32_t type = load_i32(list, pos);
    const std::int32_t x_sampling = load_i32(list, pos + 8);
    const std::int32_t y_sampling = load_i32(list, pos + 12);
    pos += 16;
    if (type < 0 || type > 2 || x_sampling < 1 || y_sampling < 1) return {};
    out.push_back({type == 1 ? 2 : 4, x_sampling, y_sampling});
  }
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
      h.tile_level_mode = bytes[pos + 8] & 0x0f;
      h.tile_round_up = ((bytes[pos + 8] >> 4) & 0x0f) == 1;
    } else if (name == "compression" && type == "compression" && size == 1) {
      h.compression = bytes[pos];
    } else if (name == "channels" && type == "chlist") {
      h.channels = read_channel_list(bytes.subspan(pos, static_cast<std::size_t>(size)));
    }
    pos += static_cast<std::size_t>(size);
  }
  if (!h.has_data_window) return fail("malformed OpenEXR header (no dataWindow attribute)");
  h.header_end = pos + 1;
  result.ok = true;
  return result;
}

namespace {

// OpenEXR's level sizes (ImfTiledMisc.cpp): floor or ceiling of size / 2^level, at least 1.
std::uint64_t level_size(std::uint64_t size, int level, bool round_up) {
  const std::uint64_t d = std::uint64_t{1} << level;
  const std::uint64_t s = round_up ? (size + d - 1) / d : size / d;
  return s == 0 ? 1 : s;
}

int level_count(std::uint64_t size, bool round_up) {
  int log = 0;
  if (round_up) {
    while ((std::uint64_t{1} << log) < size) ++log;
  } else {
    while ((size >> (log + 1)) != 0) ++log;
  }
  return log + 1;
}

// Tiles along one axis summed over its levels.
std::uint64_t tiles_over_levels(std::uint64_t size, std::uint64_t tile, int levels, bool round_up) {
  std::uint64_t total = 0;
  for (int l = 0; l < levels; ++l) total += (level_size(size, l, round_up) + tile - 1) / tile;
  return total;
}

// The chunk count of a single-part file, or 0 when the header does not say enough.
std::uint64_t chunk_count(const ExrHeaderScan& h) {
  const auto w = static_cast<std::uint64_t>(h.width);
  const auto ht = static_cast<std::uint64_t>(h.height);
  if (!h.single_part_tiled) {
    // Scan lines per chunk by compression (ImfCompression.h's order: none, RLE, ZIPS, ZIP, PIZ,
    // PXR24, B44, B44A, DWAA, DWAB).
    constexpr int kLines[10] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
    if (h.compression < 0 || h.compression > 9) return 0;
    const auto lines = static_cast<std::uint64_t>(kLines[h.compression]);
    return (ht + lines - 1) / lines;
  }
  if (!h.has_tiles || h.tile_width == 0 || h.tile_height == 0) return 0;
  const std::uint64_t tw = h.tile_width;
  const std::uint64_t th = h.tile_height;
  switch (h.tile_level_mode) {
    case 0: return ((w + tw - 1) / tw) * ((ht + th - 1) / th);
    case 1: {
      const int levels = level_count(std::max(w, ht), h.tile_round_up);
      std::uint64_t total = 0;
      for (int l = 0; l < levels; ++l) {
        total +=
            ((level_size(w, l, h.tile_round_up) + tw - 1) / tw) * ((level_size(ht, l, h.tile_round_up) + th - 1) / th);
      }
      return total;
    }
    case 2:
      return tiles_over_levels(w, tw, level_count(w, h.tile_round_up), h.tile_round_up) *
             tiles_over_levels(ht, th, level_count(ht, h.tile_round_up), h.tile_round_up);
    default: return 0;
  }
}

// The largest ratio of uncompressed to compressed pixel bytes each compression can reach, or 0
// for none known. Deflate cannot exceed 1032:1 (a 258-byte match in two bits); OpenEXR's RLE
// writes at most 127 equal bytes as 2; PXR24 stores float as 24 bits before deflate; B44A
// stores a flat 4x4 block of halves (32 bytes) in 3. PIZ (Huffman with run codes) and DWA
// can reduce an all-zero chunk to a few bytes.
double max_compression_ratio(int compression) {
  switch (compression) {
    case 0: return 1.0;
    case 1: return 64.0;
    case 2:
    case 3: return 1032.0;
    case 5: return 1032.0 * 4.0 / 3.0;
    case 6:
    case 7: return 32.0 / 3.0;
    default: return 0.0;
  }
}

std::string size_text(const ExrHeaderScan& h) { return std::to_string(h.width) + " x " + std::to_string(h.height); }

}  // namespace

std::string check_exr_chunks(const ExrHeaderScan& h, std::span<const std::uint8_t> bytes) {
  if (h.multipart || h.non_image || h.width <= 0 || h.height <= 0) return {};
  const std::uint64_t chunks = chunk_count(h);
  if (chunks == 0) return {};
  const std::uint64_t size = bytes.size();
  const std::uint64_t chunk_header = h.single_part_tiled ? 20 : 8;  // tile x, y, levels, size; or y, size
  // 28 bytes a chunk at most, and chunks is at most about 2^32 (2^16 x 2^16 one-pixel tiles).
  const std::uint64_t needed = h.header_end + chunks * (8 + chunk_header);
  if (h.header_end > size || needed > size) {
    return "the header declares " + size_text(h) + " pixels in " + std::to_string(chunks) +
           " chunks, which needs at least " + std::to_string(needed) + " bytes; the file has " + std::to_string(size) +
           " (truncated, or a forged data window)";
  }
  const std::uint64_t table_end = h.header_end + chunks * 8;
  for (std::uint64_t k = 0; k < chunks; ++k) {
    const std::size_t at = static_cast<std::size_t>(h.header_end + 8 * k);
    std::uint64_t offset = 0;
    for (int b = 7; b >= 0; --b) offset = (offset << 8) | bytes[at + static_cast<std::size_t>(b)];
    if (offset < table_end || offset > size - chunk_header) {
      return "offset table entry " + std::to_string(k) + " of " + std::to_string(chunks) + " (" +
             std::to_string(offset) + ") is outside the pixel data (bytes " + std::to_string(table_end) + " to " +
             std::to_string(size) + "): an incomplete or damaged file";
    }
  }
  const double ratio = max_compression_ratio(h.compression);
  if (ratio > 0.0 && !h.channels.empty()) {
    // At least floor(width / xSampling) x floor(height / ySampling) samples a channel, however
    // the window is placed against the sampling grid.
    double raw = 0.0;
    for (const ExrHeaderScan::Channel& c : h.channels) {
      raw += static_cast<double>(c.bytes) * static_cast<double>(h.width / c.x_sampling) *
             static_cast<double>(h.height / c.y_sampling);
    }
    const double data = static_cast<double>(size - table_end - chunks * chunk_header);
    if (data * ratio < raw) {
      return "the header declares " + size_text(h) + " pixels (" + std::to_string(static_cast<std::uint64_t>(raw)) +
             " bytes uncompressed), more than the file's " + std::to_string(static_cast<std::uint64_t>(data)) +
             " bytes of chunk data can hold at the best ratio of its compression (" +
             std::to_string(static_cast<int>(ratio)) + ":1)";
    }
  }
  return {};
}

}  // namespace probekit::io::detail
