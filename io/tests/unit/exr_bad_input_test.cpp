// OpenEXR reader on damaged and forged input: every truncation of small files of each storage
// kind, forged data windows and tile sizes, flag and byte corruption. Each must give an Error
// (never a crash, a hang or a huge allocation); run under the asan preset too.
#include <random>

#include <gtest/gtest.h>

#include "io_test_files.h"
#include "probekit/io/exr.h"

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
