// OpenEXR reader on damaged and forged input: every truncation of small files of each storage
// kind, forged data windows and tile sizes, flag and byte corruption. Each must give an Error
// (never a crash, a hang or a huge allocation); run under the asan preset too.
#include <array>
#include <random>

#include <gtest/gtest.h>

#include "io_test_files.h"
#include "probekit/io/exr.h"
#include "probekit/testing/peak_memory.h"

namespace probekit::io {
namespace {

using test::Bytes;

Bytes small_scanline(Imf::Compression compression, Imf::PixelType type = Imf::HALF) {
  return test::make_scanline_exr(0, 0, 9, 7, {"R", "G", "B"}, type, compression);
}

void expect_every_truncation_fails(const Bytes& file, const std::string& what) {
  ASSERT_TRUE(read_exr_from_memory(file, "<whole>").ok()) << what << ": the uncut file must read";
  for (std::size_t length = 0; length < file.size(); ++length) {
    const Bytes cut(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(length));
    Result<ExrImage> image = read_exr_from_memory(cut, "cut.exr");
    ASSERT_FALSE(image.ok()) << what << " cut to " << length << " of " << file.size() << " bytes was accepted";
    EXPECT_EQ(image.error().file, "cut.exr");
    EXPECT_FALSE(image.error().message.empty());
  }
}

TEST(ExrBadInput, EveryTruncationOfScanlineFilesFails) {
  expect_every_truncation_fails(small_scanline(Imf::NO_COMPRESSION), "uncompressed");
  expect_every_truncation_fails(small_scanline(Imf::ZIP_COMPRESSION), "zip");
  expect_every_truncation_fails(small_scanline(Imf::PIZ_COMPRESSION, Imf::FLOAT), "piz float");
  expect_every_truncation_fails(small_scanline(Imf::RLE_COMPRESSION), "rle");
}

TEST(ExrBadInput, EveryTruncationOfTiledMipMappedFilesFails) {
  expect_every_truncation_fails(test::make_tiled_mipmapped_exr(12, 10, 4), "tiled mip-mapped");
}

// Rewrites the dataWindow attribute's four int32 values.
Bytes with_data_window(Bytes file, std::int32_t x0, std::int32_t y0, std::int32_t x1, std::int32_t y1) {
  const std::size_t at = test::find_text(file, "dataWindow");
  EXPECT_NE(at, std::string::npos);
  const std::size_t value = at + sizeof("dataWindow") + sizeof("box2i") + 4;
  test::store_i32(file, value, x0);
  test::store_i32(file, value + 4, y0);
  test::store_i32(file, value + 8, x1);
  test::store_i32(file, value + 12, y1);
  return file;
}

TEST(ExrBadInput, ForgedDataWindowsAreRefusedBeforeAllocation) {
  const Bytes file = small_scanline(Imf::ZIP_COMPRESSION);
  struct Case {
    std::int32_t x0, y0, x1, y1;
  };
  const Case cases[] = {
      {INT32_MIN, 0, INT32_MAX, 6},  // width 2^32
      {0, INT32_MIN, 8, INT32_MAX},  // height 2^32
      {0, 0, 99999, 99999},          // 10^10 pixels
      {0, 0, 16383, 16383},          // 2^28 pixels: over the default 2^27
      {0, 0, 8, -5},                 // inverted
      {10, 0, 5, 6},                 // inverted
  };
  for (const Case& c : cases) {
    Result<ExrImage> image = read_exr_from_memory(with_data_window(file, c.x0, c.y0, c.x1, c.y1), "forged.exr");
    ASSERT_FALSE(image.ok()) << c.x0 << "," << c.y0 << " - " << c.x1 << "," << c.y1;
    EXPECT_EQ(image.error().file, "forged.exr");
  }
  // Within the limits but far larger than the data: OpenEXR notices the missing chunks.
  EXPECT_FALSE(read_exr_from_memory(with_data_window(file, 0, 0, 2000, 2000), "forged.exr").ok());
}

using ::probekit::testing::peak_rss_bytes;

// Where a single-part file's header ends (after the empty name), so its offset table starts.
std::size_t header_end(const Bytes& file) {
  std::size_t pos = 8;
  while (file.at(pos) != 0) {
    while (file.at(pos) != 0) ++pos;  // name
    ++pos;
    while (file.at(pos) != 0) ++pos;  // type
    ++pos;
    const std::uint32_t size =
        static_cast<std::uint32_t>(file.at(pos)) | (static_cast<std::uint32_t>(file.at(pos + 1)) << 8) |
        (static_cast<std::uint32_t>(file.at(pos + 2)) << 16) | (static_cast<std::uint32_t>(file.at(pos + 3)) << 24);
    pos += 4 + size;
  }
  return pos + 1;
}

// The header of a small R, G, B half file with the given compression, its data window made
// side x side.
Bytes large_header(Imf::Compression compression, std::int32_t side) {
  const Bytes small = small_scanline(compression);
  const Bytes header(small.begin(), small.begin() + static_cast<std::ptrdiff_t>(header_end(small)));
  return with_data_window(header, 0, 0, side - 1, side - 1);
}

void append_u64(Bytes& out, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) out.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}

void expect_refused_early(const Bytes& file, const std::string& name, const std::string& says) {
  Result<ExrImage> image = read_exr_from_memory(file, name);
  ASSERT_FALSE(image.ok()) << name;
  EXPECT_EQ(image.error().file, name);
  EXPECT_EQ(image.error().element, "pixels") << image.error().message;
  EXPECT_NE(image.error().message.find(says), std::string::npos) << image.error().message;
}

// The case of a 93 KB file that declared 11585 x 11585 (2^27 pixels, just inside the default
// limit) with an all-zero offset table: the 1.6 GB frame buffer used to be allocated and zeroed
// before OpenEXR reported the file incomplete. Each forgery is refused by the header and offset
// checks, with the declared size in the message, before anything is sized from the header.
TEST(ExrBadInput, SmallFilesDeclaringLargeImagesAreRefusedBeforeAllocation) {
  constexpr std::int32_t kSide = 11585;
  const std::uint64_t before = peak_rss_bytes();

  // Uncompressed, a chunk per line: the zero table fits (93 KB) but the chunks cannot.
  Bytes flat = large_header(Imf::NO_COMPRESSION, kSide);
  for (int k = 0; k < kSide; ++k) append_u64(flat, 0);
  EXPECT_GT(flat.size(), std::size_t{90000});
  expect_refused_early(flat, "flat.exr", "declares 11585 x 11585 pixels in 11585 chunks");

  // PIZ (32 lines a chunk) has no useful compression bound; its zero offsets give it away.
  constexpr int kPizChunks = (kSide + 31) / 32;
  Bytes piz = large_header(Imf::PIZ_COMPRESSION, kSide);
  for (int k = 0; k < kPizChunks; ++k) append_u64(piz, 0);
  piz.resize(piz.size() + 64 * kPizChunks, 0);
  expect_refused_early(piz, "piz.exr", "offset table entry 0 of 363 (0) is outside the pixel data");

  // ZIP (16 lines a chunk) with a consistent table, each entry pointing at its own 32-byte
  // chunk: 805 MB of half RGB cannot come out of 23 KB of deflate data.
  constexpr int kZipChunks = (kSide + 15) / 16;
  Bytes zip = large_header(Imf::ZIP_COMPRESSION, kSide);
  const std::uint64_t table_end = zip.size() + 8 * std::uint64_t{kZipChunks};
  for (int k = 0; k < kZipChunks; ++k) append_u64(zip, table_end + 32 * static_cast<std::uint64_t>(k));
  for (int k = 0; k < kZipChunks; ++k) {
    Bytes chunk(32, 0);
    test::store_i32(chunk, 0, 16 * k);  // first line
    test::store_i32(chunk, 4, 24);      // data size
    zip.insert(zip.end(), chunk.begin(), chunk.end());
  }
  expect_refused_early(zip, "zip.exr", "best ratio of its compression (1032:1)");

  EXPECT_LT(peak_rss_bytes() - before, std::uint64_t{256} << 20);  // no frame buffer (1.6 GB)
}

// The ratio bound must not refuse real files compressed as well as they can be: all-black
// images, which deflate and PIZ reduce the most.
TEST(ExrBadInput, AllBlackImagesStillRead) {
  const ImageRgb black(1024, 1024);
  for (const ExrCompression c : {ExrCompression::zip, ExrCompression::piz, ExrCompression::none}) {
    ExrWriteOptions options;
    options.compression = c;
    Result<std::vector<std::uint8_t>> file = encode_exr(black, options);
    ASSERT_TRUE(file.ok());
    Result<ExrImage> image = read_exr_from_memory(*file, "black.exr");
    ASSERT_TRUE(image.ok()) << static_cast<int>(c) << ": " << image.error().message;
    EXPECT_EQ(image->image.width, 1024);
  }
}

// A tiled float RGB file of every level mode and rounding, each level written: the chunk count
// the size check derives must match OpenEXR's, or these would be refused.
Bytes tiled_exr(int width, int height, int tile, Imf::LevelMode mode, Imf::LevelRoundingMode rounding) {
  return test::bytes_written_by([&](const std::string& path) {
    Imf::Header header(width, height);
    for (const char* ch : {"R", "G", "B"}) header.channels().insert(ch, Imf::Channel(Imf::FLOAT));
    header.setTileDescription(
        Imf::TileDescription(static_cast<unsigned>(tile), static_cast<unsigned>(tile), mode, rounding));
    Imf::TiledOutputFile file(path.c_str(), header);
    for (int ly = 0; ly < file.numYLevels(); ++ly) {
      for (int lx = 0; lx < file.numXLevels(); ++lx) {
        if (mode != Imf::RIPMAP_LEVELS && lx != ly) continue;
        const int w = file.levelWidth(lx);
        const int h = file.levelHeight(ly);
        std::vector<float> rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3, 0.5f);
        Imf::FrameBuffer frame;
        const char* names[3] = {"R", "G", "B"};
        for (int c = 0; c < 3; ++c) {
          frame.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(rgb.data() + c), 3 * sizeof(float),
                                            3 * sizeof(float) * static_cast<std::size_t>(w)));
        }
        file.setFrameBuffer(frame);
        file.writeTiles(0, file.numXTiles(lx) - 1, 0, file.numYTiles(ly) - 1, lx, ly);
      }
    }
  });
}

TEST(ExrBadInput, EveryTileLevelModeAndRoundingPassesTheSizeCheck) {
  for (const Imf::LevelMode mode : {Imf::ONE_LEVEL, Imf::MIPMAP_LEVELS, Imf::RIPMAP_LEVELS}) {
    for (const Imf::LevelRoundingMode rounding : {Imf::ROUND_DOWN, Imf::ROUND_UP}) {
      for (const auto& [w, h, tile] :
           {std::array<int, 3>{13, 7, 4}, std::array<int, 3>{17, 33, 8}, std::array<int, 3>{1, 9, 2}}) {
        const Bytes file = tiled_exr(w, h, tile, mode, rounding);
        Result<ExrImage> image = read_exr_from_memory(file, "tiled.exr");
        EXPECT_TRUE(image.ok()) << mode << " " << rounding << " " << w << "x" << h << ": "
                                << (image.ok() ? "" : image.error().message);
        // And cut by one byte, still refused.
        const Bytes cut(file.begin(), file.end() - 1);
        EXPECT_FALSE(read_exr_from_memory(cut, "cut.exr").ok()) << mode << " " << rounding << " " << w << "x" << h;
      }
    }
  }
}

TEST(ExrBadInput, ForgedTileSizesAreRefused) {
  Bytes file = test::make_tiled_mipmapped_exr(12, 10, 4);
  const std::size_t at = test::find_text(file, "tiles");
  ASSERT_NE(at, std::string::npos);
  const std::size_t value = at + sizeof("tiles") + sizeof("tiledesc") + 4;
  for (const std::int32_t size : {0, -1, 1 << 30}) {
    Bytes forged = file;
    test::store_i32(forged, value, size);
    test::store_i32(forged, value + 4, size);
    EXPECT_FALSE(read_exr_from_memory(forged, "tiles.exr").ok()) << size;
  }
}

TEST(ExrBadInput, CallerLimitsApply) {
  ImageLimits tight;
  tight.max_pixels = 9 * 7 - 1;
  Result<ExrImage> image = read_exr_from_memory(small_scanline(Imf::ZIP_COMPRESSION), "big.exr", tight);
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.error().kind, ErrorKind::limit);
  EXPECT_EQ(image.error().element, "header");
}

TEST(ExrBadInput, UnsupportedVersionAndDeepFlagsAreErrors) {
  Bytes file = small_scanline(Imf::ZIP_COMPRESSION);
  Bytes v3 = file;
  v3[4] = 3;
  Result<ExrImage> version = read_exr_from_memory(v3, "v3.exr");
  ASSERT_FALSE(version.ok());
  EXPECT_EQ(version.error().kind, ErrorKind::unsupported);
  Bytes deep = file;
  deep[5] |= 0x08;  // flag 0x800: non-image (deep) data
  Result<ExrImage> image = read_exr_from_memory(deep, "deep.exr");
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.error().kind, ErrorKind::unsupported);
  EXPECT_EQ(image.error().element, "header");
}

TEST(ExrBadInput, RandomByteCorruptionNeverCrashes) {
  // Not a fuzzer, a fixed-seed smoke test: every result must be a value or an Error.
  const Bytes files[] = {small_scanline(Imf::ZIP_COMPRESSION), small_scanline(Imf::PIZ_COMPRESSION),
                         test::make_tiled_mipmapped_exr(12, 10, 4)};
  std::mt19937 rng(2024);
  int errors = 0;
  for (const Bytes& file : files) {
    std::uniform_int_distribution<std::size_t> where(0, file.size() - 1);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int trial = 0; trial < 300; ++trial) {
      Bytes damaged = file;
      for (int k = 0; k < 4; ++k) damaged[where(rng)] = static_cast<std::uint8_t>(byte(rng));
      Result<ExrImage> image = read_exr_from_memory(damaged, "damaged.exr");
      if (!image.ok()) {
        ++errors;
        EXPECT_EQ(image.error().file, "damaged.exr");
      } else {
        EXPECT_EQ(image->image.pixels.size(),
                  static_cast<std::size_t>(image->image.width) * static_cast<std::size_t>(image->image.height) * 3);
      }
    }
  }
  EXPECT_GT(errors, 0);
}

TEST(ExrBadInput, NonExrBytesAreErrors) {
  for (const std::string text : {"", "v/1", "hello world, not an image", "#?RADIANCE\n"}) {
    const Bytes bytes(text.begin(), text.end());
    Result<ExrImage> image = read_exr_from_memory(bytes, "text.exr");
    ASSERT_FALSE(image.ok()) << text;
    EXPECT_EQ(image.error().file, "text.exr");
  }
  const Bytes magic_only = {0x76, 0x2f, 0x31, 0x01};
  EXPECT_FALSE(read_exr_from_memory(magic_only, "magic.exr").ok());
}

}  // namespace
}  // namespace probekit::io
