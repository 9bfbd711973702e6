// OpenEXR reading and writing through OpenEXR 3.1 (Imf::InputFile / Imf::OutputFile) over
// in-memory streams. Every OpenEXR exception is caught here and turned into an Error.
#include "probekit/io/exr.h"

#include <algorithm>
#include <cstdint>
#include <exception>
#include <new>

#include <Iex.h>
#include <ImfChannelList.h>
#include <ImfEnvmap.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfRgbaFile.h>
#include <ImfStandardAttributes.h>
#include <ImfTileDescription.h>
#include <ImfTiledInputFile.h>

#include "exr_header_scan.h"
#include "exr_memory_stream.h"
#include "probekit/runtime/core/half.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "signed_read.h"

namespace probekit::io {
namespace {

// Tiled files with mip or rip levels: InputFile reads level 0 only, and isComplete() trusts the
// offset table, which a truncated file keeps intact (it precedes the tiles). Reading the raw
// bytes of every tile of every level (no decompression, so cheap) proves that all of them lie
// inside the data; OpenEXR throws at the first one that does not. For a single-part file
// rawTileData reads the tiles in file order and overwrites the coordinates passed in; only the
// number of calls matters.
void check_every_tile_present(std::span<const std::uint8_t> bytes, const std::string& name) {
  detail::ExrMemoryIStream stream(bytes, name);
  Imf::TiledInputFile tiled(stream);
  const bool ripmap = tiled.levelMode() == Imf::RIPMAP_LEVELS;
  for (int ly = 0; ly < tiled.numYLevels(); ++ly) {
    for (int lx = 0; lx < tiled.numXLevels(); ++lx) {
      if (!ripmap && lx != ly) continue;
      for (int dy = 0; dy < tiled.numYTiles(ly); ++dy) {
        for (int dx = 0; dx < tiled.numXTiles(lx); ++dx) {
          int tx = dx, ty = dy, tlx = lx, tly = ly;
          const char* data = nullptr;
          int size = 0;
          tiled.rawTileData(tx, ty, tlx, tly, data, size);
        }
      }
    }
  }
}

// Luminance/chroma images (Y with subsampled RY, BY: OpenEXR's "YC" storage, always half) need
// OpenEXR's own reconstruction of RGB from the chroma planes, which RgbaInputFile does.
void read_luminance_chroma(std::span<const std::uint8_t> bytes, const std::string& name, const ExrInfo& info,
                           ImageRgb& image) {
  detail::ExrMemoryIStream stream(bytes, name);
  Imf::RgbaInputFile file(stream);
  if (!file.isComplete()) throw Iex::InputExc("incomplete OpenEXR file (pixel data missing: truncated?)");
  const Imath::Box2i window = file.dataWindow();
  const auto w = static_cast<std::size_t>(info.width);
  std::vector<Imf::Rgba> rgba(w * static_cast<std::size_t>(info.height));
  // RgbaInputFile addresses pixel (x, y) of the data window as base[y * w + x]: point base at
  // where (0, 0) would be. The arithmetic is done on integers so that no out-of-range pointer
  // is ever formed by pointer arithmetic.
  const std::intptr_t origin = reinterpret_cast<std::intptr_t>(rgba.data()) -
                               static_cast<std::intptr_t>(sizeof(Imf::Rgba)) *
                                   (static_cast<std::intptr_t>(window.min.x) +
                                    static_cast<std::intptr_t>(window.min.y) * static_cast<std::intptr_t>(w));
  file.setFrameBuffer(reinterpret_cast<Imf::Rgba*>(origin), 1, w);
  file.readPixels(window.min.y, window.max.y);
  image = ImageRgb(info.width, info.height);
  for (std::size_t k = 0; k < rgba.size(); ++k) {
    image.pixels[3 * k] = rgba[k].r;
    image.pixels[3 * k + 1] = rgba[k].g;
    image.pixels[3 * k + 2] = rgba[k].b;
  }
}

ExrPixelType to_pixel_type(Imf::PixelType type) {
  switch (type) {
    case Imf::HALF: return ExrPixelType::half;
    case Imf::FLOAT: return ExrPixelType::float32;
    default: return ExrPixelType::uint32;
  }
}

// The checks that need only the header, done before any allocation the header sizes.
Status check_header_against_limits(const detail::ExrHeaderScan& h, const ImageLimits& limits, const std::string& name) {
  auto fail = [&](std::string problem, ErrorKind kind) { return Error{name, "header", std::move(problem), kind}; };
  if (h.non_image) return fail("deep OpenEXR images are not supported", ErrorKind::unsupported);
  if (h.width <= 0 || h.height <= 0) {
    return fail("empty or inverted data window (" + std::to_string(h.width) + " x " + std::to_string(h.height) + ")",
                ErrorKind::malformed);
  }
  const std::string size = std::to_string(h.width) + " x " + std::to_string(h.height);
  if (h.width > limits.max_dimension || h.height > limits.max_dimension) {
    return fail(
        "data window " + size + " exceeds the limit of " + std::to_string(limits.max_dimension) + " pixels a side",
        ErrorKind::limit);
  }
  if (static_cast<std::uint64_t>(h.width) * static_cast<std::uint64_t>(h.height) > limits.max_pixels) {
    return fail("data window " + size + " exceeds the limit of " + std::to_string(limits.max_pixels) + " pixels",
                ErrorKind::limit);
  }
  if (h.has_tiles) {
    if (h.tile_width == 0 || h.tile_height == 0)
      return fail("malformed tile description (zero tile size)", ErrorKind::malformed);
    if (h.tile_width > static_cast<std::uint32_t>(limits.max_dimension) ||
        h.tile_height > static_cast<std::uint32_t>(limits.max_dimension) ||
        std::uint64_t{h.tile_width} * h.tile_height > limits.max_pixels) {
      return fail(
          "tile size " + std::to_string(h.tile_width) + " x " + std::to_string(h.tile_height) + " exceeds the limits",
          ErrorKind::limit);
    }
  }
  return Ok{};
}

// The colour channels a file offers: R, G, B (any of them), else Y, perhaps with chroma.
struct ExrChannels {
  const Imf::Channel* rgb[3] = {nullptr, nullptr, nullptr};
  const Imf::Channel* luminance = nullptr;
  bool use_luminance = false;
  bool luminance_chroma = false;
};

constexpr const char* kRgbNames[3] = {"R", "G", "B"};

ExrChannels find_channels(const Imf::ChannelList& channels) {
  ExrChannels c;
  for (int k = 0; k < 3; ++k) c.rgb[k] = channels.findChannel(kRgbNames[k]);
  c.luminance = channels.findChannel("Y");
  c.use_luminance = c.rgb[0] == nullptr && c.rgb[1] == nullptr && c.rgb[2] == nullptr;
  c.luminance_chroma =
      c.use_luminance && (channels.findChannel("RY") != nullptr || channels.findChannel("BY") != nullptr);
  return c;
}

// The level count of a mip- or rip-mapped file follows from the data window and the rounding
// mode; InputFile reads level 0 regardless. Computed only to report it.
int level_count(const Imf::TileDescription& tiles, std::int64_t width, std::int64_t height) {
  if (tiles.mode == Imf::ONE_LEVEL) return 1;
  std::int64_t largest = tiles.mode == Imf::RIPMAP_LEVELS ? width : std::max(width, height);
  int levels = 1;
  while (largest > 1) {
    largest = tiles.roundingMode == Imf::ROUND_UP ? (largest + 1) / 2 : largest / 2;
    ++levels;
  }
  return levels;
}

// What the header says besides the channels.
ExrInfo header_info(const Imf::Header& header, std::int64_t width, std::int64_t height) {
  ExrInfo info;
  info.width = static_cast<int>(width);
  info.height = static_cast<int>(height);
  info.tiled = header.hasTileDescription();
  info.has_alpha = header.channels().findChannel("A") != nullptr;
  if (Imf::hasEnvmap(header)) {
    info.envmap = Imf::envmap(header) == Imf::ENVMAP_CUBE ? ExrEnvmap::cube : ExrEnvmap::latlong;
  }
  if (Imf::hasComments(header)) info.comments = Imf::comments(header);
  if (info.tiled) info.level_count = level_count(header.tileDescription(), width, height);
  return info;
}

// Slices reading the file's R, G, B (or Y into R) as float into image; records the channels
// and pixel type in info.
Status fill_frame_buffer(const std::string& name, const ExrChannels& ch, const Imath::Box2i& window, ImageRgb& image,
                         ExrInfo& info, Imf::FrameBuffer& frame) {
  float* const base = image.pixels.data();
  const std::size_t x_stride = 3 * sizeof(float);
  const std::size_t y_stride = x_stride * static_cast<std::size_t>(info.width);
  if (ch.use_luminance) {
    if (ch.luminance->xSampling != 1 || ch.luminance->ySampling != 1) {
      return Error{name, "channels", "subsampled luminance/chroma images are not supported", ErrorKind::unsupported};
    }
    info.channels = "Y";
    info.pixel_type = to_pixel_type(ch.luminance->type);
    frame.insert("Y", Imf::Slice::Make(Imf::FLOAT, base, window, x_stride, y_stride));
    return Ok{};
  }
  bool first = true;
  for (int c = 0; c < 3; ++c) {
    if (ch.rgb[c] == nullptr) continue;  // a missing colour channel reads as 0 (the fill value)
    if (ch.rgb[c]->xSampling != 1 || ch.rgb[c]->ySampling != 1) {
      return Error{name, "channels", std::string("channel ") + kRgbNames[c] + " is subsampled, which is not supported",
                   ErrorKind::unsupported};
    }
    if (first) info.pixel_type = to_pixel_type(ch.rgb[c]->type);
    if (!info.channels.empty()) info.channels += ",";
    info.channels += kRgbNames[c];
    first = false;
  }
  for (int c = 0; c < 3; ++c) {
    frame.insert(kRgbNames[c], Imf::Slice::Make(Imf::FLOAT, base + c, window, x_stride, y_stride));
  }
  return Ok{};
}

Result<ExrImage> decode(std::span<const std::uint8_t> bytes, const std::string& name, const ImageLimits& limits) {
  const detail::ExrHeaderScanResult scan = detail::scan_exr_header(bytes);
  if (!scan.ok) return Error{name, "", scan.problem, scan.kind};
  if (Status st = check_header_against_limits(scan.header, limits, name); !st) return st.error();
  // A small file whose header declares a large image: refused before OpenEXR sizes its tables
  // and before the frame buffer is allocated (and zeroed: 12 bytes a pixel) from the header.
  if (std::string problem = detail::check_exr_chunks(scan.header, bytes); !problem.empty()) {
    return Error{name, "pixels", problem};
  }

  detail::ExrMemoryIStream stream(bytes, name);
  Imf::InputFile file(stream);
  const Imf::Header& header = file.header();
  const Imath::Box2i window = header.dataWindow();
  // OpenEXR parsed the header itself: hold its data window to the same limits (it is the one
  // that sizes the reads).
  const std::int64_t width = std::int64_t{window.max.x} - window.min.x + 1;
  const std::int64_t height = std::int64_t{window.max.y} - window.min.y + 1;
  if (width != scan.header.width || height != scan.header.height) {
    return Error{name, "header", "inconsistent data window"};
  }

  const ExrChannels ch = find_channels(header.channels());
  if (ch.use_luminance && ch.luminance == nullptr) {
    return Error{name, "channels", "no R, G, B or Y channel (only layered or other channels are present)",
                 ErrorKind::unsupported};
  }
  ExrImage out;
  ExrInfo& info = out.info;
  info = header_info(header, width, height);
  // Levels beyond the first, which InputFile does not read. Not level_count > 1: a rip map's
  // level count is that of its x levels, and one 1 pixel wide has y levels only.
  const bool more_levels = info.tiled && header.tileDescription().mode != Imf::ONE_LEVEL;

  if (ch.luminance_chroma) {
    info.channels = "Y,RY,BY";
    info.pixel_type = to_pixel_type(ch.luminance->type);
    read_luminance_chroma(bytes, name, info, out.image);
    if (more_levels) check_every_tile_present(bytes, name);
    return out;
  }

  // A truncated file can still have a readable header and offset table; OpenEXR knows from the
  // offsets whether every chunk lies inside the data. Asked before the frame buffer exists.
  if (!file.isComplete()) return Error{name, "pixels", "incomplete OpenEXR file (pixel data missing: truncated?)"};
  out.image = ImageRgb(info.width, info.height);
  Imf::FrameBuffer frame;
  if (Status s = fill_frame_buffer(name, ch, window, out.image, info, frame); !s) return s.error();
  file.setFrameBuffer(frame);
  file.readPixels(window.min.y, window.max.y);

  if (more_levels) check_every_tile_present(bytes, name);

  if (ch.use_luminance) {
    for (std::size_t i = 0; i < out.image.pixels.size(); i += 3) {
      out.image.pixels[i + 1] = out.image.pixels[i];
      out.image.pixels[i + 2] = out.image.pixels[i];
    }
  }
  return out;
}

Imf::Compression to_imf(ExrCompression c) {
  switch (c) {
    case ExrCompression::none: return Imf::NO_COMPRESSION;
    case ExrCompression::piz: return Imf::PIZ_COMPRESSION;
    case ExrCompression::zip: break;
  }
  return Imf::ZIP_COMPRESSION;
}

}  // namespace

bool is_exr(std::span<const std::uint8_t> bytes) {
  return bytes.size() >= 4 && bytes[0] == 0x76 && bytes[1] == 0x2f && bytes[2] == 0x31 && bytes[3] == 0x01;
}

Result<ExrImage> read_exr_from_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                                      const ImageLimits& limits) {
  try {
    return decode(bytes, name, limits);
  } catch (const std::bad_alloc&) {
    return Error{name, "", "out of memory while decoding the OpenEXR image", ErrorKind::out_of_memory};
  } catch (const std::exception& e) {
    // OpenEXR's messages name the problem ("Unexpected end of file", "Error in Huffman-encoded
    // data", ...); keep only the first line.
    std::string what = e.what();
    if (const auto nl = what.find('\n'); nl != std::string::npos) what.resize(nl);
    return Error{name, "", "cannot decode the OpenEXR image: " + what};
  } catch (...) {
    return Error{name, "", "cannot decode the OpenEXR image (unknown error)"};
  }
}

Result<ExrImage> read_exr(const std::filesystem::path& path, const ImageLimits& limits) {
  Result<std::vector<std::uint8_t>> bytes =
      detail::read_signed_file(path, detail::Signature::openexr, kMaxReadFileBytes);
  if (!bytes.ok()) return bytes.error();
  return read_exr_from_memory(*bytes, path.string(), limits);
}

Result<std::vector<std::uint8_t>> encode_exr(const ImageRgb& image, const ExrWriteOptions& options) {
  const std::string name = "<memory>";
  if (image.empty() ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 3) {
    return Error{name, "", "cannot write an empty or inconsistent image as OpenEXR", ErrorKind::invalid_argument};
  }
  if (options.pixel_type == ExrPixelType::uint32) {
    return Error{name, "", "uint32 OpenEXR output is not supported", ErrorKind::unsupported};
  }
  if (options.envmap == ExrEnvmap::cube && static_cast<std::int64_t>(image.height) != 6 * std::int64_t{image.width}) {
    return Error{name, "",
                 "a cube-map EXR must be N x 6N pixels, this image is " + std::to_string(image.width) + " x " +
                     std::to_string(image.height),
                 ErrorKind::invalid_argument};
  }
  try {
    Imf::Header header(image.width, image.height, 1.0f, Imath::V2f(0, 0), 1.0f, Imf::INCREASING_Y,
                       to_imf(options.compression));
    const Imf::PixelType channel_type = options.pixel_type == ExrPixelType::half ? Imf::HALF : Imf::FLOAT;
    for (const char* channel : {"R", "G", "B"}) header.channels().insert(channel, Imf::Channel(channel_type));
    if (options.envmap != ExrEnvmap::none) {
      Imf::addEnvmap(header, options.envmap == ExrEnvmap::cube ? Imf::ENVMAP_CUBE : Imf::ENVMAP_LATLONG);
    }
    if (!options.comments.empty()) Imf::addComments(header, options.comments);

    // OpenEXR's writer does not convert between float and half, so half output is converted
    // here (probekit::float_to_half: round to nearest even, overflow to Inf, bit-exact with
    // Imath::half). OpenEXR only reads through the frame-buffer pointers.
    std::vector<std::uint16_t> halves;
    char* base = nullptr;
    std::size_t element = sizeof(float);
    if (channel_type == Imf::HALF) {
      halves.resize(image.pixels.size());
      std::transform(image.pixels.begin(), image.pixels.end(), halves.begin(), float_to_half);
      base = reinterpret_cast<char*>(halves.data());
      element = sizeof(std::uint16_t);
    } else {
      base = reinterpret_cast<char*>(const_cast<float*>(image.pixels.data()));
    }
    const std::size_t x_stride = 3 * element;
    const std::size_t y_stride = x_stride * static_cast<std::size_t>(image.width);

    detail::ExrMemoryOStream stream;
    {
      Imf::OutputFile file(stream, header);
      Imf::FrameBuffer frame;
      for (int c = 0; c < 3; ++c) {
        frame.insert(c == 0 ? "R" : (c == 1 ? "G" : "B"),
                     Imf::Slice(channel_type, base + static_cast<std::size_t>(c) * element, x_stride, y_stride));
      }
      file.setFrameBuffer(frame);
      file.writePixels(image.height);
    }  // the OutputFile destructor writes the offset table
    return stream.take();
  } catch (const std::exception& e) {
    return Error{name, "", std::string("cannot encode the OpenEXR image: ") + e.what(), ErrorKind::internal};
  }
}

Status write_exr(const std::filesystem::path& path, const ImageRgb& image, const ExrWriteOptions& options) {
  Result<std::vector<std::uint8_t>> bytes = encode_exr(image, options);
  if (!bytes.ok()) return Error{path.string(), bytes.error().element, bytes.error().message, bytes.error().kind};
  return write_file_atomic(path, *bytes);
}

}  // namespace probekit::io
