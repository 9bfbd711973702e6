// Writing tiled, mip-mapped OpenEXR files (exr_mip.h) through Imf::TiledOutputFile over an
// in-memory stream; every OpenEXR exception becomes an Error.
#include <algorithm>
#include <cassert>
#include <cstring>
#include <exception>

#include <ImfChannelList.h>
#include <ImfEnvmap.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfStandardAttributes.h>
#include <ImfTileDescription.h>
#include <ImfTiledOutputFile.h>

#include "exr_memory_stream.h"
#include "probekit/io/exr_mip.h"
#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/half.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"

namespace probekit::io {
namespace {

Imf::Compression imf_compression(ExrCompression c) {
  switch (c) {
    case ExrCompression::none: return Imf::NO_COMPRESSION;
    case ExrCompression::piz: return Imf::PIZ_COMPRESSION;
    case ExrCompression::zip: break;
  }
  return Imf::ZIP_COMPRESSION;
}

std::string size_text(int w, int h) { return std::to_string(w) + " x " + std::to_string(h); }

}  // namespace

int exr_mip_level_count(int width, int height) {
  PROBEKIT_ASSERT(width >= 1 && height >= 1, "the image needs a positive size");
  int largest = std::max(width, height);
  int levels = 1;
  while (largest > 1) {
    largest /= 2;
    ++levels;
  }
  return levels;
}

ExrLevelSize exr_mip_level_size(int width, int height, int level) {
  PROBEKIT_ASSERT(level >= 0 && level < exr_mip_level_count(width, height), "mip level out of range");
  return {std::max(1, width >> level), std::max(1, height >> level)};
}

Result<std::vector<std::uint8_t>> encode_exr_mipmapped(std::span<const ImageRgb> levels,
                                                       const ExrWriteOptions& options) {
  const std::string name = "<memory>";
  if (levels.empty() || levels[0].empty()) {
    return Error{name, "", "cannot write an empty mip chain as OpenEXR", ErrorKind::invalid_argument};
  }
  if (options.pixel_type == ExrPixelType::uint32) {
    return Error{name, "", "uint32 OpenEXR output is not supported", ErrorKind::unsupported};
  }
  const int w0 = levels[0].width;
  const int h0 = levels[0].height;
  if (options.envmap == ExrEnvmap::cube && static_cast<std::int64_t>(h0) != 6 * std::int64_t{w0}) {
    return Error{name, "", "a cube-map EXR must be N x 6N pixels, level 0 is " + size_text(w0, h0),
                 ErrorKind::invalid_argument};
  }
  const int count = exr_mip_level_count(w0, h0);
  if (static_cast<int>(levels.size()) != count) {
    return Error{name, "",
                 "a mip-mapped " + size_text(w0, h0) + " image has " + std::to_string(count) + " levels, " +
                     std::to_string(levels.size()) + " were given",
                 ErrorKind::invalid_argument};
  }
  for (int l = 0; l < count; ++l) {
    const ImageRgb& level = levels[static_cast<std::size_t>(l)];
    const ExrLevelSize want = exr_mip_level_size(w0, h0, l);
    if (level.width != want.width || level.height != want.height ||
        level.pixels.size() != static_cast<std::size_t>(want.width) * static_cast<std::size_t>(want.height) * 3) {
      return Error{name, "level " + std::to_string(l),
                   "must be " + size_text(want.width, want.height) + " (rounded down), is " +
                       size_text(level.width, level.height),
                   ErrorKind::invalid_argument};
    }
  }

  try {
    Imf::Header header(w0, h0, 1.0f, Imath::V2f(0, 0), 1.0f, Imf::INCREASING_Y, imf_compression(options.compression));
    const Imf::PixelType type = options.pixel_type == ExrPixelType::half ? Imf::HALF : Imf::FLOAT;
    for (const char* channel : {"R", "G", "B"}) header.channels().insert(channel, Imf::Channel(type));
    header.setTileDescription(Imf::TileDescription(static_cast<unsigned>(kExrMipTileSize),
                                                   static_cast<unsigned>(kExrMipTileSize), Imf::MIPMAP_LEVELS,
                                                   Imf::ROUND_DOWN));
    if (options.envmap != ExrEnvmap::none) {
      Imf::addEnvmap(header, options.envmap == ExrEnvmap::cube ? Imf::ENVMAP_CUBE : Imf::ENVMAP_LATLONG);
    }
    if (!options.comments.empty()) Imf::addComments(header, options.comments);

    detail::ExrMemoryOStream sink;
    {
      Imf::TiledOutputFile file(sink, header);
      if (file.numLevels() != count) {
        return Error{name, "", "OpenEXR disagrees about the number of mip levels", ErrorKind::internal};
      }
      std::vector<std::uint16_t> halves;
      for (int l = 0; l < count; ++l) {
        const ImageRgb& level = levels[static_cast<std::size_t>(l)];
        // OpenEXR does not convert float to half on output: convert here (round to nearest
        // even, overflow to Inf; bit-exact with Imath::half). OpenEXR only reads the buffer.
        char* base = nullptr;
        std::size_t element = sizeof(float);
        if (type == Imf::HALF) {
          halves.resize(level.pixels.size());
          std::transform(level.pixels.begin(), level.pixels.end(), halves.begin(), float_to_half);
          base = reinterpret_cast<char*>(halves.data());
          element = sizeof(std::uint16_t);
        } else {
          base = reinterpret_cast<char*>(const_cast<float*>(level.pixels.data()));
        }
        const std::size_t x_stride = 3 * element;
        const std::size_t y_stride = x_stride * static_cast<std::size_t>(level.width);
        Imf::FrameBuffer frame;
        const char* const names[3] = {"R", "G", "B"};
        for (std::size_t c = 0; c < 3; ++c)
          frame.insert(names[c], Imf::Slice(type, base + c * element, x_stride, y_stride));
        file.setFrameBuffer(frame);
        file.writeTiles(0, file.numXTiles(l) - 1, 0, file.numYTiles(l) - 1, l);
      }
    }  // the destructor writes the tile offset table
    return sink.take();
  } catch (const std::exception& e) {
    return Error{name, "", std::string("cannot encode the mip-mapped OpenEXR image: ") + e.what(), ErrorKind::internal};
  }
}

Status write_exr_mipmapped(const std::filesystem::path& path, std::span<const ImageRgb> levels,
                           const ExrWriteOptions& options) {
  Result<std::vector<std::uint8_t>> bytes = encode_exr_mipmapped(levels, options);
  if (!bytes.ok()) return Error{path.string(), bytes.error().element, bytes.error().message, bytes.error().kind};
  return write_file_atomic(path, *bytes);
}

}  // namespace probekit::io
