// PNG and JPEG decoding to RGBA8 (image_decode.h): values, limits, and damaged input.
#include "probekit/scene/image_decode.h"

#include <cstdlib>
#include <cstring>
#include <iterator>
#include <string>
#include <vector>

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

// A corrupt 16 x 9 JPEG (found by fuzz/image_decode_fuzz) on which stb_image 2.27 reads memory
// it allocated and never wrote: its pixels were what the heap held before, so two decodings of
// the same bytes differed. Its allocations are zeroed now (io/src/stb_image_impl.cpp); the
// heap is dirtied between decodings so that reused blocks would show.
TEST(ImageDecode, ACorruptJpegDecodesToTheSamePixelsEveryTime) {
  const std::string hex =
      "ffd8ffe000104a46494600010100000100010000ffdb00840006040506050406060506070706080a100a0a09090a140e0f0c1017141818"
      "171416161a1d251f1a89504e470d0a1a0a0000000d4948445200000005000000030802000000d45452af0000001e49444154785e636050"
      "f5ca9fb2eb3e8ba65fc9cc7d8f3098f450013a1f004a950ba513d0e0b1ffffffffb4454e44ae426082282828ffc0001108000900100301"
      "2200021101031101ffc401a20000010501010101010100000000000000000102030405060708090a0b1000020103030204030505040400"
      "00017d0102030004110512212a410613516107227114328191a1082342b1c11552d1f02433627282090a161718191a25262728292a3435"
      "363738393a434445464748494a535455565758595a636465666768696a737475767778797a838485868788898a92939495969798999aa2"
      "a3a4a5a6a7a8a9aab2b3b4b5b6b7b8b9bac2c3c4c5c6c7c8c9cad2d3d4d5d6d7d8d9dae1e2e3e4e5e6e7e8e9eaf1f2f3f4f5f6f7f8f9fa"
      "0100030101010101010101010000000000000102030405060708090a0b1100020102040403040705040400010277000102031104052131"
      "061241510761711322328108144291a1b1c109233352f0156272d10a162434e125f11718191a262728292a35363738393a434445464748"
      "494a535455565758595a636465666768696a737475767778797a82838485868788898a92939495969798999aa2a3a4a5a6a7a8a9aab2b3"
      "b4b5b6b7b8b9bac2c3c4c5c6c7c8c9cad2d3d4d5d6d7d8d9dae2e3e4e5e6e7e8e9eaf2f3f4f5f6f7f8f9faffda000c0301000211031100"
      "3f00835444b2d1a1d3e7816da5f20c1308f683910dfc6791c1202019e7ee8ed56b5165b74861b69490d20b83e61ee64b095ba0f56207e1"
      "f5ad787fe476b6ff00afc4ff00d2abdae5754ff5d6ff00f5cbff0064d3ea30b2bd58a7ba8b9fce5fe49dbd097fbd9538cbfe5e4aefd2f6"
      "4be5676f53ffd9";
  std::vector<std::uint8_t> jpg;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2) {
    jpg.push_back(static_cast<std::uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  }
  const auto first = decode_image_rgba8(jpg, "uninitialised.jpg");
  ASSERT_TRUE(first.ok()) << first.error().to_string();
  ASSERT_EQ(first->width, 16);
  ASSERT_EQ(first->height, 9);
  // What zeroed memory decodes to (an old block's contents would give other values).
  std::uint32_t hash = 0;
  for (const std::uint8_t v : first->pixels) hash = hash * 31u + v;
  EXPECT_EQ(hash, 0x66c0f9a3u) << "uninitialised.jpg: pixels from memory stb_image never wrote";
  for (int round = 0; round < 4; ++round) {
    std::vector<void*> blocks;
    for (std::size_t size = 16; size <= (std::size_t{1} << 17); size *= 2) {
      for (int k = 0; k < 4; ++k) {
        void* p = std::malloc(size);
        ASSERT_NE(p, nullptr);
        std::memset(p, 0x5A + round * 0x31, size);
        blocks.push_back(p);
      }
    }
    for (void* p : blocks) std::free(p);
    const auto again = decode_image_rgba8(jpg, "uninitialised.jpg");
    ASSERT_TRUE(again.ok()) << again.error().to_string();
    EXPECT_EQ(again->pixels, first->pixels) << "uninitialised.jpg: decoding " << round + 2 << " gave other pixels";
  }
}

// A zero-length IDAT chunk before a PNG's image data made stb_image 2.27 copy into a null buffer
// (found by fuzz/gltf_import_fuzz: UBSan, null pointer passed to memcpy in stbi__getn). Encoders
// do not write one; the file is refused as unsupported, naming the file and the chunk.
TEST(ImageDecode, PngWithAnEmptyIdatBeforeItsDataIsRefused) {
  auto png = encode_png_rgba(6, 4, gradient_rgba(6, 4));
  ASSERT_TRUE(decode_image_rgba8(png, "good.png").ok());
  std::size_t idat = 0;
  for (std::size_t i = 8; i + 4 <= png.size(); ++i) {
    if (std::memcmp(&png[i], "IDAT", 4) == 0) {
      idat = i - 4;  // the chunk's length field
      break;
    }
  }
  ASSERT_NE(idat, 0u);
  const std::uint8_t empty_idat[12] = {0, 0, 0, 0, 'I', 'D', 'A', 'T', 0x35, 0xAF, 0x06, 0x1E};  // CRC of "IDAT"
  png.insert(png.begin() + static_cast<std::ptrdiff_t>(idat), std::begin(empty_idat), std::end(empty_idat));
  const auto r = decode_image_rgba8(png, "empty-idat.png");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::unsupported) << r.error().to_string();
  EXPECT_EQ(r.error().file, "empty-idat.png");
  EXPECT_NE(r.error().message.find("empty IDAT chunk at byte " + std::to_string(idat)), std::string::npos)
      << r.error().to_string();
}

}  // namespace
}  // namespace probekit::scene
