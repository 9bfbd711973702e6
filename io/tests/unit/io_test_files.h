// Small files built in memory for the io tests: Radiance RGBE images with known texels, and
// OpenEXR files written directly with OpenEXR (the shapes the library's writer does not make).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfTiledOutputFile.h>

#include "probekit/runtime/core/half.h"
#include "probekit/testing/shared_data.h"

namespace probekit::io::test {

using Bytes = std::vector<std::uint8_t>;

// One RGBE texel.
using Rgbe = std::array<std::uint8_t, 4>;

// stb_image's decoding of an RGBE texel: m * 2^(e - 136), 0 when e = 0.
inline float rgbe_to_float(std::uint8_t m, std::uint8_t e) {
  return e == 0 ? 0.0f : std::ldexp(static_cast<float>(m), static_cast<int>(e) - 136);
}

inline void append(Bytes& out, const std::string& text) { out.insert(out.end(), text.begin(), text.end()); }

// A Radiance file: header, size line, then texels (row major). With rle, every scanline is
// written in the new run-length form (each component as "dump" packets of at most 128 bytes,
// so no real compression), which needs 8 <= width < 32768; without it, flat quadruples.
inline Bytes make_rgbe_file(int width, int height, const std::vector<Rgbe>& texels, bool rle,
                            const std::string& size_line = "") {
  Bytes out;
  append(out, "#?RADIANCE\n# made by the probekit io tests\nFORMAT=32-bit_rle_rgbe\n\n");
  append(out, size_line.empty() ? "-Y " + std::to_string(height) + " +X " + std::to_string(width) + "\n" : size_line);
  for (int y = 0; y < height; ++y) {
    const Rgbe* row = texels.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(width);
    if (!rle) {
      for (int x = 0; x < width; ++x) out.insert(out.end(), row[x].begin(), row[x].end());
      continue;
    }
    out.push_back(2);
    out.push_back(2);
    out.push_back(static_cast<std::uint8_t>(width >> 8));
    out.push_back(static_cast<std::uint8_t>(width & 0xff));
    for (int c = 0; c < 4; ++c) {
      for (int x = 0; x < width;) {
        const int count = std::min(128, width - x);
        out.push_back(static_cast<std::uint8_t>(count));
        for (int k = 0; k < count; ++k) out.push_back(row[x + k][static_cast<std::size_t>(c)]);
        x += count;
      }
    }
  }
  return out;
}

// Runs writer(path) on a fresh scratch path and returns the bytes it wrote there.
inline Bytes bytes_written_by(const std::function<void(const std::string&)>& writer) {
  probekit::testing::ScratchDir dir("probekit-io-test");
  const std::string path = (dir / "file.exr").string();
  writer(path);
  return probekit::testing::read_file_bytes(path);
}

// A value that differs per texel, channel and mip level, so a wrong level or a wrong channel
// shows.
inline float pattern_value(int x, int y, int channel, int level) {
  return static_cast<float>(level * 1000 + y * 37 + x * 3 + channel) * 0.25f;
}

// A tiled, mip-mapped float RGBA file of width x height; level L holds pattern_value(.., L).
inline Bytes make_tiled_mipmapped_exr(int width, int height, int tile) {
  return bytes_written_by([&](const std::string& path) {
    Imf::Header header(width, height);
    for (const char* ch : {"R", "G", "B", "A"}) header.channels().insert(ch, Imf::Channel(Imf::FLOAT));
    header.setTileDescription(
        Imf::TileDescription(static_cast<unsigned>(tile), static_cast<unsigned>(tile), Imf::MIPMAP_LEVELS));
    Imf::TiledOutputFile file(path.c_str(), header);
    for (int level = 0; level < file.numLevels(); ++level) {
      const int w = file.levelWidth(level);
      const int h = file.levelHeight(level);
      std::vector<float> rgba(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          for (int c = 0; c < 4; ++c) {
            rgba[(static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)) * 4 +
                 static_cast<std::size_t>(c)] = c == 3 ? -99.0f : pattern_value(x, y, c, level);
          }
        }
      }
      Imf::FrameBuffer frame;
      const char* names[4] = {"R", "G", "B", "A"};
      for (int c = 0; c < 4; ++c) {
        frame.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(rgba.data() + c), 4 * sizeof(float),
                                          4 * sizeof(float) * static_cast<std::size_t>(w)));
      }
      file.setFrameBuffer(frame);
      file.writeTiles(0, file.numXTiles(level) - 1, 0, file.numYTiles(level) - 1, level);
    }
  });
}

// A scanline file with the given channels (each filled with pattern_value(x, y, index, 0)),
// pixel type and data window (min corner (x0, y0)).
inline Bytes make_scanline_exr(int x0, int y0, int width, int height, const std::vector<std::string>& channels,
                               Imf::PixelType type = Imf::FLOAT, Imf::Compression compression = Imf::ZIP_COMPRESSION) {
  return bytes_written_by([&](const std::string& path) {
    const Imath::Box2i window({x0, y0}, {x0 + width - 1, y0 + height - 1});
    Imf::Header header(window, window, 1.0f, Imath::V2f(0, 0), 1.0f, Imf::INCREASING_Y, compression);
    for (const auto& ch : channels) header.channels().insert(ch, Imf::Channel(type));
    const std::size_t count = channels.size();
    std::vector<float> data(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * count);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        for (std::size_t c = 0; c < count; ++c) {
          data[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * count +
               c] = pattern_value(x, y, static_cast<int>(c), 0);
        }
      }
    }
    // OpenEXR's writer wants the frame buffer in the channel's own type.
    std::vector<std::uint16_t> halves(data.size());
    std::transform(data.begin(), data.end(), halves.begin(), probekit::float_to_half);
    const bool half = type == Imf::HALF;
    const void* base = half ? static_cast<const void*>(halves.data()) : static_cast<const void*>(data.data());
    const std::size_t element = half ? sizeof(std::uint16_t) : sizeof(float);
    Imf::OutputFile file(path.c_str(), header);
    Imf::FrameBuffer frame;
    for (std::size_t c = 0; c < count; ++c) {
      frame.insert(channels[c], Imf::Slice::Make(type, static_cast<const char*>(base) + c * element, window,
                                                 count * element, count * element * static_cast<std::size_t>(width)));
    }
    file.setFrameBuffer(frame);
    file.writePixels(height);
  });
}

// Offset of the first occurrence of text in bytes, or npos.
inline std::size_t find_text(const Bytes& bytes, const std::string& text) {
  auto it = std::search(bytes.begin(), bytes.end(), text.begin(), text.end());
  return it == bytes.end() ? std::string::npos : static_cast<std::size_t>(it - bytes.begin());
}

inline void store_i32(Bytes& bytes, std::size_t at, std::int32_t value) {
  const auto u = static_cast<std::uint32_t>(value);
  for (int k = 0; k < 4; ++k) bytes[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(u >> (8 * k));
}

}  // namespace probekit::io::test
