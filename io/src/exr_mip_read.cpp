// Reading every level of a mip-mapped OpenEXR file (exr_mip.h). Level 0 and all the safety
// checks come from exr.h's reader; the other levels are then read with Imf::TiledInputFile.
#include <exception>
#include <new>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfTileDescription.h>
#include <ImfTiledInputFile.h>

#include "exr_memory_stream.h"
#include "probekit/io/exr_mip.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "signed_read.h"

namespace probekit::io {
namespace {

// Reads levels 1.. of a mip-mapped file whose level 0 (with its info) is already in chain.
Status read_other_levels(std::span<const std::uint8_t> bytes, const std::string& name, ExrMipChain& chain) {
  detail::ExrMemoryIStream stream(bytes, name);
  Imf::TiledInputFile file(stream);
  if (file.levelMode() == Imf::RIPMAP_LEVELS) {
    return Error{name, "tiles", "rip-mapped OpenEXR files are not supported (only mip maps)", ErrorKind::unsupported};
  }
  if (file.levelMode() != Imf::MIPMAP_LEVELS) return Ok{};
  const bool luminance = chain.info.channels == "Y";
  const Imf::ChannelList& channels = file.header().channels();
  for (int l = 1; l < file.numLevels(); ++l) {
    const Imath::Box2i window = file.dataWindowForLevel(l);
    const int w = window.max.x - window.min.x + 1;
    const int h = window.max.y - window.min.y + 1;
    // Never larger than level 0, which passed the limits; checked anyway so a disagreement
    // between OpenEXR and exr.h cannot size an allocation.
    if (w < 1 || h < 1 || w > chain.info.width || h > chain.info.height) {
      return Error{name, "level " + std::to_string(l), "inconsistent mip level size"};
    }
    ImageRgb image(w, h);
    float* const base = image.pixels.data();
    const std::size_t x_stride = 3 * sizeof(float);
    const std::size_t y_stride = x_stride * static_cast<std::size_t>(w);
    Imf::FrameBuffer frame;
    if (luminance) {
      frame.insert("Y", Imf::Slice::Make(Imf::FLOAT, base, window, x_stride, y_stride));
    } else {
      const char* const names[3] = {"R", "G", "B"};
      for (std::size_t c = 0; c < 3; ++c) {
        if (channels.findChannel(names[c]) == nullptr) continue;  // missing channels read as 0
        frame.insert(names[c], Imf::Slice::Make(Imf::FLOAT, base + c, window, x_stride, y_stride));
      }
    }
    file.setFrameBuffer(frame);
    file.readTiles(0, file.numXTiles(l) - 1, 0, file.numYTiles(l) - 1, l);
    if (luminance) {
      for (std::size_t i = 0; i < image.pixels.size(); i += 3)
        image.pixels[i + 1] = image.pixels[i + 2] = image.pixels[i];
    }
    chain.levels.push_back(std::move(image));
  }
  return Ok{};
}

}  // namespace

Result<ExrMipChain> read_exr_mip_levels_from_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                                                    const ImageLimits& limits) {
  Result<ExrImage> first = read_exr_from_memory(bytes, name, limits);
  if (!first.ok()) return first.error();
  ExrMipChain chain;
  chain.info = first->info;
  chain.levels.push_back(std::move(first->image));
  if (!chain.info.tiled || chain.info.level_count <= 1) return chain;
  try {
    if (Status s = read_other_levels(bytes, name, chain); !s.ok()) return s.error();
  } catch (const std::bad_alloc&) {
    return Error{name, "", "out of memory while decoding the OpenEXR mip levels", ErrorKind::out_of_memory};
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (const auto nl = what.find('\n'); nl != std::string::npos) what.resize(nl);
    return Error{name, "", "cannot decode the OpenEXR mip levels: " + what};
  }
  return chain;
}

Result<ExrMipChain> read_exr_mip_levels(const std::filesystem::path& path, const ImageLimits& limits) {
  Result<std::vector<std::uint8_t>> bytes =
      detail::read_signed_file(path, detail::Signature::openexr, kMaxReadFileBytes);
  if (!bytes.ok()) return bytes.error();
  return read_exr_mip_levels_from_memory(*bytes, path.string(), limits);
}

}  // namespace probekit::io
