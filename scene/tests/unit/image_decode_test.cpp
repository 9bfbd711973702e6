// PNG and JPEG decoding to RGBA8 (image_decode.h): values, limits, and damaged input.
#include "probekit/scene/image_decode.h"

#include <gtest/gtest.h>

#include "image_test_util.h"

namespace probekit::scene {
namespace {

using testing::encode_jpeg_rgb;
using testing::encode_png_rgba;

std::vector<std::uint8_t> gradient_rgba(int w, int h) {
  std::vector<std::uint8_t> px;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      px.insert(px.end(), {static_cast<std::uint8_t>(x * 40), static_cast<std::uint8_t>(y * 60), 7,
                           static_cast<std::uint8_t>(255 - x)});
    }
  }
  return px;
}

TEST(ImageDecode, DecodesPngExactly) {
  const auto px = gradient_rgba(5, 3);
  const auto png = encode_png_rgba(5, 3, px);
  ASSERT_EQ(detect_image_format(png), EncodedImageFormat::png);
  auto image = decode_image_rgba8(png, "g.png");
  ASSERT_TRUE(image.ok()) << image.error().to_string();
  EXPECT_EQ(image->width, 5);
  EXPECT_EQ(image->height, 3);
  EXPECT_EQ(image->pixels, px);
}

TEST(ImageDecode, DecodesJpegCloselyAndAddsOpaqueAlpha) {
  std::vector<std::uint8_t> rgb(8 * 8 * 3);
  for (std::size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = 200;
    rgb[i + 1] = 100;
    rgb[i + 2] = 50;
  }
  const auto jpg = encode_jpeg_rgb(8, 8, rgb);
  ASSERT_EQ(detect_image_format(jpg), EncodedImageFormat::jpeg);
  auto image = decode_image_rgba8(jpg, "c.jpg");
  ASSERT_TRUE(image.ok()) << image.error().to_string();
  ASSERT_EQ(image->pixels.size(), 8u * 8u * 4u);
  EXPECT_NEAR(image->pixels[0], 200, 3);
  EXPECT_NEAR(image->pixels[1], 100, 3);
  EXPECT_NEAR(image->pixels[2], 50, 3);
  EXPECT_EQ(image->pixels[3], 255);
}

TEST(ImageDecode, RefusesOtherFormatsAsUnsupported) {
  const std::vector<std::uint8_t> bmp = {'B', 'M', 0, 0, 0, 0, 0, 0};
  auto r = decode_image_rgba8(bmp, "x.bmp");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, "x.bmp");
  EXPECT_EQ(r.error().kind, ErrorKind::unsupported);
  EXPECT_FALSE(decode_image_rgba8({}, "empty").ok());
}

TEST(ImageDecode, AppliesSizeLimitsBeforeDecoding) {
  const auto png = encode_png_rgba(64, 2, std::vector<std::uint8_t>(64 * 2 * 4, 9));
  io::ImageLimits limits;
  limits.max_dimension = 32;
  auto r = decode_image_rgba8(png, "wide.png", limits);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::limit);
  limits = {};
  limits.max_pixels = 100;
  EXPECT_FALSE(decode_image_rgba8(png, "wide.png", limits).ok());
}

// Every truncation and a spread of single-byte corruptions of a valid PNG and JPEG: each must
// decode or fail with an Error, never crash (the test runs under ASan in the asan preset).
TEST(ImageDecode, SurvivesTruncationAndCorruption) {
  const auto png = encode_png_rgba(6, 4, gradient_rgba(6, 4));
  std::vector<std::uint8_t> rgb(16 * 16 * 3, 128);
  const auto jpg = encode_jpeg_rgb(16, 16, rgb, 90);
  for (const auto* file : {&png, &jpg}) {
    for (std::size_t n = 0; n < file->size(); ++n) {
      std::vector<std::uint8_t> cut(file->begin(), file->begin() + static_cast<std::ptrdiff_t>(n));
      auto r = decode_image_rgba8(cut, "cut");
      if (r.ok()) {
        EXPECT_EQ(r->pixels.size(), static_cast<std::size_t>(r->width) * static_cast<std::size_t>(r->height) * 4);
      }
    }
    for (std::size_t i = 0; i < file->size(); i += 3) {
      std::vector<std::uint8_t> bad = *file;
      bad[i] ^= 0x5A;
      auto r = decode_image_rgba8(bad, "bad");
      if (r.ok()) {
        EXPECT_EQ(r->pixels.size(), static_cast<std::size_t>(r->width) * static_cast<std::size_t>(r->height) * 4);
      }
    }
  }
  auto truncated = decode_image_rgba8(std::vector<std::uint8_t>(png.begin(), png.begin() + 40), "t.png");
  ASSERT_FALSE(truncated.ok());
  EXPECT_EQ(truncated.error().file, "t.png");
}

// A JPEG Huffman table whose 16 code counts sum past 256 made stb_image 2.27 write past its
// tables (found by fuzz/image_decode_fuzz: UBSan, index 257 out of bounds in
// stbi__build_huffman); it is refused before stb_image sees it, naming the file and the table.
TEST(ImageDecode, JpegHuffmanTablesWithTooManyCodesAreRefused) {
  std::vector<std::uint8_t> rgb(16 * 16 * 3, 90);
  auto jpg = encode_jpeg_rgb(16, 16, rgb, 90);
  ASSERT_TRUE(decode_image_rgba8(jpg, "good.jpg").ok());
  std::size_t dht = 0;
  for (std::size_t i = 2; i + 1 < jpg.size(); ++i) {
    if (jpg[i] == 0xFF && jpg[i + 1] == 0xC4) {
      dht = i;
      break;
    }
  }
  ASSERT_NE(dht, 0u) << "no Huffman table in the encoded JPEG";
  for (std::size_t k = 0; k < 16; ++k) jpg[dht + 5 + k] = 200;  // 16 counts after marker, length, class/id
  const auto r = decode_image_rgba8(jpg, "huffman.jpg");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, "huffman.jpg");
  EXPECT_NE(r.error().message.find("Huffman table"), std::string::npos) << r.error().to_string();
  EXPECT_NE(r.error().message.find("3200 codes"), std::string::npos) << r.error().to_string();
}

}  // namespace
}  // namespace probekit::scene
