// Radiance RGBE decoding: exact texel values in the flat and run-length forms, and every way a
// file can be cut short or corrupted (stb_image alone would hang or read zeros on some).
#include "probekit/io/hdr.h"

#include <memory>

#include <gtest/gtest.h>
#include <stb_image.h>

#include "io_test_files.h"
#include "probekit/testing/peak_memory.h"

namespace probekit::io {
namespace {

using test::Bytes;
using test::Rgbe;

std::vector<Rgbe> texel_pattern(int width, int height) {
  std::vector<Rgbe> texels;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const auto m = static_cast<std::uint8_t>(128 + (x * 7 + y * 13) % 128);
      const auto e = static_cast<std::uint8_t>((x + y) % 5 == 0 ? 0 : 120 + (x + 2 * y) % 20);
      texels.push_back({m, static_cast<std::uint8_t>(255 - m), static_cast<std::uint8_t>(m / 2), e});
    }
  }
  return texels;
}

void expect_decodes(const Bytes& file, int width, int height, const std::vector<Rgbe>& texels) {
  Result<ImageRgb> image = read_hdr_from_memory(file, "<test>");
  ASSERT_TRUE(image.ok()) << image.error().to_string();
  ASSERT_EQ(image->width, width);
  ASSERT_EQ(image->height, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const Rgbe& t = texels[static_cast<std::size_t>(y * width + x)];
      const Vec3 expected{test::rgbe_to_float(t[0], t[3]), test::rgbe_to_float(t[1], t[3]),
                          test::rgbe_to_float(t[2], t[3])};
      ASSERT_EQ(image->at(x, y), expected) << "texel " << x << "," << y;
    }
  }
}

TEST(Hdr, Signature) {
  EXPECT_TRUE(is_radiance_hdr(test::make_rgbe_file(4, 1, texel_pattern(4, 1), false)));
  Bytes rgbe;
  test::append(rgbe, "#?RGBE\n");
  EXPECT_TRUE(is_radiance_hdr(rgbe));
  Bytes other;
  test::append(other, "#?RAD");
  EXPECT_FALSE(is_radiance_hdr(other));
}

TEST(Hdr, DecodesRunLengthScanlinesExactly) {
  const int w = 200, h = 3;  // 200 needs two dump packets per component
  const auto texels = texel_pattern(w, h);
  expect_decodes(test::make_rgbe_file(w, h, texels, true), w, h, texels);
}

TEST(Hdr, DecodesFlatFilesExactly) {
  const auto narrow = texel_pattern(5, 4);  // width < 8 is always flat
  expect_decodes(test::make_rgbe_file(5, 4, narrow, false), 5, 4, narrow);
  const auto wide = texel_pattern(16, 2);  // flat data at a width where RLE is possible
  expect_decodes(test::make_rgbe_file(16, 2, wide, false), 16, 2, wide);
}

TEST(Hdr, DecodesRealRuns) {
  // One scanline of 10 texels: each component a run of 10 (count 128 + 10, value).
  Bytes file;
  test::append(file, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 10\n");
  for (std::uint8_t b : {2, 2, 0, 10}) file.push_back(b);
  for (std::uint8_t value : {200, 100, 50, 130}) {
    file.push_back(128 + 10);
    file.push_back(value);
  }
  Result<ImageRgb> image = read_hdr_from_memory(file, "<runs>");
  ASSERT_TRUE(image.ok()) << image.error().to_string();
  for (int x = 0; x < 10; ++x) {
    EXPECT_EQ(image->at(x, 0),
              (Vec3{test::rgbe_to_float(200, 130), test::rgbe_to_float(100, 130), test::rgbe_to_float(50, 130)}));
  }
}

TEST(Hdr, EveryTruncationIsAnError) {
  for (const bool rle : {true, false}) {
    const Bytes file = test::make_rgbe_file(12, 3, texel_pattern(12, 3), rle);
    for (std::size_t length = 0; length < file.size(); ++length) {
      const Bytes cut(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(length));
      Result<ImageRgb> image = read_hdr_from_memory(cut, "cut.hdr");
      ASSERT_FALSE(image.ok()) << "length " << length << " of " << file.size() << (rle ? " (rle)" : " (flat)");
      EXPECT_EQ(image.error().file, "cut.hdr");
    }
  }
}

TEST(Hdr, ZeroLengthRunIsAnErrorNotAHang) {
  Bytes file;
  test::append(file, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 10\n");
  for (std::uint8_t b : {2, 2, 0, 10, 0, 0, 0, 0, 0, 0, 0, 0}) file.push_back(b);
  Result<ImageRgb> image = read_hdr_from_memory(file, "zero-run.hdr");
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.error().element, "pixels");
  EXPECT_EQ(image.error().kind, ErrorKind::malformed);
}

TEST(Hdr, RunPastTheEndOfAScanlineIsAnError) {
  Bytes file;
  test::append(file, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 10\n");
  for (std::uint8_t b : {2, 2, 0, 10}) file.push_back(b);
  for (int c = 0; c < 4; ++c) {
    file.push_back(128 + 11);  // 11 > 10 texels
    file.push_back(1);
  }
  EXPECT_FALSE(read_hdr_from_memory(file, "<long run>").ok());
}

TEST(Hdr, ScanlineLengthMismatchIsAnError) {
  Bytes file = test::make_rgbe_file(12, 2, texel_pattern(12, 2), true);
  const std::size_t data = test::find_text(file, "+X 12\n") + 6;
  file[data + 3] = 11;  // the first scanline claims 11 texels
  EXPECT_FALSE(read_hdr_from_memory(file, "<mismatch>").ok());
}

TEST(Hdr, HugeOrInvalidSizesAreRefusedBeforeDecoding) {
  const auto texels = texel_pattern(12, 2);
  for (const std::string size_line : {"-Y 100000 +X 100000\n", "-Y 20000 +X 20000\n", "-Y 0 +X 12\n", "-Y -5 +X 12\n",
                                      "+Y 2 +X 12\n", "-Y 2 -X 12\n", "garbage\n"}) {
    const Bytes file = test::make_rgbe_file(12, 2, texels, true, size_line);
    Result<ImageRgb> image = read_hdr_from_memory(file, "forged.hdr");
    EXPECT_FALSE(image.ok()) << size_line;
  }
  ImageLimits tight;
  tight.max_dimension = 8;
  Result<ImageRgb> limited = read_hdr_from_memory(test::make_rgbe_file(12, 2, texels, true), "big.hdr", tight);
  ASSERT_FALSE(limited.ok());
  EXPECT_EQ(limited.error().element, "header");
  EXPECT_EQ(limited.error().kind, ErrorKind::limit);
}

// A file of width x height whose every scanline is run-length encoded with real runs (127
// texels from two bytes a component): as small as the form allows.
Bytes make_run_file(int width, int height, const std::string& size_line = "") {
  Bytes file;
  test::append(file, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n");
  test::append(file,
               size_line.empty() ? "-Y " + std::to_string(height) + " +X " + std::to_string(width) + "\n" : size_line);
  for (int y = 0; y < height; ++y) {
    for (int b : {2, 2, width >> 8, width & 0xff}) file.push_back(static_cast<std::uint8_t>(b));
    for (std::uint8_t value : {std::uint8_t(200), std::uint8_t(100), std::uint8_t(y % 256), std::uint8_t(130)}) {
      for (int x = 0; x < width; x += 127) {
        file.push_back(static_cast<std::uint8_t>(128 + std::min(127, width - x)));
        file.push_back(value);
      }
    }
  }
  return file;
}

using ::probekit::testing::peak_rss_bytes;

// A size line the data cannot back is refused before the data is walked or the image
// allocated, naming the declared size (a 16384 x 8192 header on two rows of runs).
TEST(Hdr, SmallFilesDeclaringLargeImagesAreRefusedBeforeDecoding) {
  const std::uint64_t before = peak_rss_bytes();
  const Bytes rle = make_run_file(16384, 2, "-Y 8192 +X 16384\n");
  Result<ImageRgb> image = read_hdr_from_memory(rle, "forged.hdr");
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.error().file, "forged.hdr");
  EXPECT_EQ(image.error().element, "pixels");
  EXPECT_NE(image.error().message.find("declares 16384 x 8192 pixels, which need at least"), std::string::npos)
      << image.error().message;
  // Flat (width < 8): 4 bytes a texel.
  const Bytes flat = test::make_rgbe_file(4, 2, texel_pattern(4, 2), false, "-Y 60000 +X 4\n");
  Result<ImageRgb> narrow = read_hdr_from_memory(flat, "narrow.hdr");
  ASSERT_FALSE(narrow.ok());
  EXPECT_NE(narrow.error().message.find("declares 4 x 60000 pixels, which need at least 960000 bytes"),
            std::string::npos)
      << narrow.error().message;
  EXPECT_LT(peak_rss_bytes() - before, std::uint64_t{64} << 20);  // not the 1.5 GiB image
}

// The image is decoded in place: one float image at a time (stb's own buffer and a copy of it
// were two). A 4096 x 2048 file of runs (0.5 MB) decodes to 96 MiB.
TEST(Hdr, LargeRunLengthImagesDecodeWithoutASecondCopy) {
  const Bytes file = make_run_file(4096, 2048);
  EXPECT_LT(file.size(), std::size_t{1} << 20);
  const std::uint64_t before = peak_rss_bytes();
  Result<ImageRgb> image = read_hdr_from_memory(file, "runs.hdr");
  ASSERT_TRUE(image.ok()) << image.error().to_string();
  const std::uint64_t one_image = std::uint64_t{4096} * 2048 * 12;
  EXPECT_LT(peak_rss_bytes() - before, one_image + one_image / 4);
  EXPECT_EQ(image->at(4095, 2047),
            (Vec3{test::rgbe_to_float(200, 130), test::rgbe_to_float(100, 130), test::rgbe_to_float(2047 % 256, 130)}));
}

// The decoder is stb_image's, value for value, in every form: runs, dumps, flat files, and a
// row that is not run-length encoded after one that is (stb then starts again at pixel 1 of
// row 0 and reads flat quadruples).
TEST(Hdr, DecodesAsStbImageDoes) {
  std::vector<Bytes> files = {make_run_file(300, 3), test::make_rgbe_file(200, 3, texel_pattern(200, 3), true),
                              test::make_rgbe_file(5, 4, texel_pattern(5, 4), false),
                              test::make_rgbe_file(16, 2, texel_pattern(16, 2), false)};
  Bytes restart = make_run_file(10, 1, "-Y 3 +X 10\n");
  for (int k = 0; k < 3 * 10 * 4; ++k) restart.push_back(static_cast<std::uint8_t>(128 + (k * 7) % 128));
  files.push_back(restart);
  for (std::size_t f = 0; f < files.size(); ++f) {
    Result<ImageRgb> ours = read_hdr_from_memory(files[f], "<file>");
    ASSERT_TRUE(ours.ok()) << f << ": " << ours.error().to_string();
    int w = 0, h = 0, n = 0;
    const std::unique_ptr<float, void (*)(void*)> stb(
        stbi_loadf_from_memory(files[f].data(), static_cast<int>(files[f].size()), &w, &h, &n, 3), stbi_image_free);
    ASSERT_NE(stb, nullptr) << f;
    ASSERT_EQ(w, ours->width);
    ASSERT_EQ(h, ours->height);
    for (std::size_t i = 0; i < ours->pixels.size(); ++i) ASSERT_EQ(ours->pixels[i], stb.get()[i]) << f << " at " << i;
  }
}

// stb_image ends the header at a line whose first byte is NUL (it tests the line as a C
// string); the size line and the pixels come after it. Found by fuzz/hdr_reader_fuzz: the
// reader looked for a truly empty line instead, and so refused such a file, or read its
// pixels from another place than stb_image.
TEST(Hdr, AHeaderLineStartingWithNulEndsTheHeaderAsInStbImage) {
  Bytes file;
  test::append(file, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n");
  file.push_back(0);
  test::append(file, "junk\n-Y 1 +X 2\n");
  for (const std::uint8_t b : {100, 50, 25, 129, 200, 100, 50, 130}) file.push_back(b);
  const Result<ImageRgb> ours = read_hdr_from_memory(file, "nul-line.hdr");
  ASSERT_TRUE(ours.ok()) << ours.error().to_string();
  int w = 0, h = 0, n = 0;
  const std::unique_ptr<float, void (*)(void*)> stb(
      stbi_loadf_from_memory(file.data(), static_cast<int>(file.size()), &w, &h, &n, 3), stbi_image_free);
  ASSERT_NE(stb, nullptr);
  ASSERT_EQ(ours->width, 2);
  ASSERT_EQ(ours->height, 1);
  for (std::size_t i = 0; i < ours->pixels.size(); ++i) EXPECT_EQ(ours->pixels[i], stb.get()[i]) << i;
  EXPECT_EQ(ours->at(1, 0),
            (Vec3{test::rgbe_to_float(200, 130), test::rgbe_to_float(100, 130), test::rgbe_to_float(50, 130)}));
}

TEST(Hdr, MissingFormatLineIsAnError) {
  Bytes file;
  test::append(file, "#?RADIANCE\n\n-Y 1 +X 2\n");
  for (int i = 0; i < 8; ++i) file.push_back(100);
  EXPECT_FALSE(read_hdr_from_memory(file, "<no format>").ok());
}

TEST(Hdr, NotAnHdrFile) {
  Bytes text;
  test::append(text, "hello, world\n");
  Result<ImageRgb> image = read_hdr_from_memory(text, "hello.txt");
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.error().file, "hello.txt");
}

}  // namespace
}  // namespace probekit::io
