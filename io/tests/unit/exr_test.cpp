// OpenEXR reading and writing: round trips, attributes, tiled and mip-mapped files, data-window
// offsets, luminance and partial channel sets.
#include "probekit/io/exr.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <ImfRgbaFile.h>
#include <gtest/gtest.h>

#include "io_test_files.h"
#include "probekit/runtime/core/half.h"

namespace probekit::io {
namespace {

using test::Bytes;
using test::pattern_value;

ImageRgb ramp_image(int w, int h) {
  ImageRgb image(w, h);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = 0.125f * static_cast<float>(i) - 3.0f;
  return image;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(Exr, MagicNumber) {
  const Bytes exr = {0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0};
  EXPECT_TRUE(is_exr(exr));
  EXPECT_FALSE(is_exr(Bytes{0x76, 0x2f, 0x31}));
  EXPECT_FALSE(is_exr(Bytes{'#', '?', 'R', 'A'}));
}

TEST(Exr, Float32RoundTripIsBitExactIncludingSpecialValues) {
  ImageRgb image = ramp_image(5, 3);
  const float specials[] = {std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(),
                            -0.0f,
                            1e-40f /* denormal */,
                            std::numeric_limits<float>::max(),
                            -1e30f};
  for (std::size_t i = 0; i < std::size(specials); ++i) image.pixels[i * 2] = specials[i];
  for (ExrCompression compression : {ExrCompression::none, ExrCompression::zip, ExrCompression::piz}) {
    ExrWriteOptions options;
    options.pixel_type = ExrPixelType::float32;
    options.compression = compression;
    Result<std::vector<std::uint8_t>> bytes = encode_exr(image, options);
    ASSERT_TRUE(bytes.ok()) << bytes.error().to_string();
    Result<ExrImage> back = read_exr_from_memory(*bytes, "<test>");
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    ASSERT_EQ(back->image.width, 5);
    ASSERT_EQ(back->image.height, 3);
    EXPECT_EQ(back->info.pixel_type, ExrPixelType::float32);
    EXPECT_EQ(back->info.channels, "R,G,B");
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
      EXPECT_TRUE(same_bits(back->image.pixels[i], image.pixels[i]))
          << "value " << i << " compression " << int(compression);
    }
  }
}

TEST(Exr, HalfOutputRoundsLikeIeeeHalf) {
  ImageRgb image(4, 2);
  image.pixels = {0.0f, 1.0f, -2.5f, 1.0f / 3.0f, 65504.0f, 70000.0f, 1e-5f, 3.14159f, -1e6f, 0.1f, 6.1e-5f, 100.0f,
                  2.0f, 4.0f, 8.0f,  1024.5f,     0.7f,     0.3f,     11.0f, -0.0f,    1e-8f, 5.0f, 6.0f,    7.0f};
  Result<std::vector<std::uint8_t>> bytes = encode_exr(image);  // half is the default
  ASSERT_TRUE(bytes.ok());
  Result<ExrImage> back = read_exr_from_memory(*bytes, "<test>");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(back->info.pixel_type, ExrPixelType::half);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const float expected = half_to_float(float_to_half(image.pixels[i]));
    EXPECT_TRUE(same_bits(back->image.pixels[i], expected))
        << i << ": " << image.pixels[i] << " -> " << back->image.pixels[i];
  }
  EXPECT_TRUE(std::isinf(back->image.pixels[5]));  // 70000 does not fit a half
}

TEST(Exr, EnvmapAndCommentsAttributesRoundTrip) {
  ExrWriteOptions options;
  options.envmap = ExrEnvmap::latlong;
  options.comments = "a sky";
  Result<std::vector<std::uint8_t>> bytes = encode_exr(ramp_image(8, 4), options);
  ASSERT_TRUE(bytes.ok());
  Result<ExrImage> back = read_exr_from_memory(*bytes, "<test>");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->info.envmap, ExrEnvmap::latlong);
  EXPECT_EQ(back->info.comments, "a sky");
  EXPECT_FALSE(back->info.tiled);
  EXPECT_FALSE(back->info.has_alpha);

  options.envmap = ExrEnvmap::cube;
  options.comments.clear();
  bytes = encode_exr(ramp_image(2, 12), options);
  ASSERT_TRUE(bytes.ok());
  back = read_exr_from_memory(*bytes, "<test>");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->info.envmap, ExrEnvmap::cube);
  EXPECT_EQ(back->info.comments, "");

  bytes = encode_exr(ramp_image(8, 4));
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(read_exr_from_memory(*bytes, "<test>")->info.envmap, ExrEnvmap::none);
}

TEST(Exr, EncodeRefusesWhatItCannotWrite) {
  EXPECT_FALSE(encode_exr(ImageRgb{}).ok());
  ImageRgb inconsistent(4, 4);
  inconsistent.pixels.resize(5);
  EXPECT_FALSE(encode_exr(inconsistent).ok());
  ExrWriteOptions cube;
  cube.envmap = ExrEnvmap::cube;
  Result<std::vector<std::uint8_t>> r = encode_exr(ramp_image(4, 8), cube);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::invalid_argument);
  ExrWriteOptions uint;
  uint.pixel_type = ExrPixelType::uint32;
  Result<std::vector<std::uint8_t>> u = encode_exr(ramp_image(4, 4), uint);
  ASSERT_FALSE(u.ok());
  EXPECT_EQ(u.error().kind, ErrorKind::unsupported);
}

TEST(Exr, ReadsLevelZeroOfTiledMipMappedFiles) {
  const Bytes bytes = test::make_tiled_mipmapped_exr(20, 12, 8);
  Result<ExrImage> image = read_exr_from_memory(bytes, "<tiled>");
  ASSERT_TRUE(image.ok()) << image.error().to_string();
  EXPECT_TRUE(image->info.tiled);
  EXPECT_EQ(image->info.level_count, 5);  // 20 -> 10 -> 5 -> 2 -> 1 (round down)
  EXPECT_TRUE(image->info.has_alpha);
  ASSERT_EQ(image->image.width, 20);
  ASSERT_EQ(image->image.height, 12);
  for (int y = 0; y < 12; ++y) {
    for (int x = 0; x < 20; ++x) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(image->image.pixels[image->image.index(x, y) + static_cast<std::size_t>(c)],
                  pattern_value(x, y, c, 0))
            << x << "," << y << " channel " << c;
      }
    }
  }
}

TEST(Exr, DataWindowOriginMapsToRowZero) {
  const Bytes bytes = test::make_scanline_exr(-3, 7, 4, 3, {"R", "G", "B"});
  Result<ExrImage> image = read_exr_from_memory(bytes, "<offset>");
  ASSERT_TRUE(image.ok()) << image.error().to_string();
  ASSERT_EQ(image->image.width, 4);
  ASSERT_EQ(image->image.height, 3);
  // The file stores the channels alphabetically (B, G, R); they come back as R, G, B, and
  // texel (x, y) of the result is data-window texel (x0 + x, y0 + y).
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 4; ++x) {
      EXPECT_EQ(image->image.at(x, y),
                (Vec3{pattern_value(x, y, 0, 0), pattern_value(x, y, 1, 0), pattern_value(x, y, 2, 0)}));
    }
  }
}

TEST(Exr, LuminanceOnlyFilesReadAsGrey) {
  const Bytes bytes = test::make_scanline_exr(0, 0, 3, 2, {"Y"}, Imf::HALF);
  Result<ExrImage> image = read_exr_from_memory(bytes, "<luminance>");
  ASSERT_TRUE(image.ok()) << image.error().to_string();
  EXPECT_EQ(image->info.channels, "Y");
  EXPECT_EQ(image->info.pixel_type, ExrPixelType::half);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) {
      const float v = half_to_float(float_to_half(pattern_value(x, y, 0, 0)));
      EXPECT_EQ(image->image.at(x, y), (Vec3{v, v, v}));
    }
  }
}

TEST(Exr, LuminanceChromaFilesAreConvertedBackToRgb) {
  // OpenEXR's YC storage: full-resolution Y, RY and BY at half resolution in x and y.
  const int w = 8, h = 6;
  const Bytes bytes = test::bytes_written_by([&](const std::string& path) {
    std::vector<Imf::Rgba> pixels(static_cast<std::size_t>(w * h), Imf::Rgba(0.8f, 0.4f, 0.1f, 1.0f));
    Imf::RgbaOutputFile file(path.c_str(), w, h, Imf::WRITE_YC);
    file.setFrameBuffer(pixels.data(), 1, static_cast<std::size_t>(w));
    file.writePixels(h);
  });
  Result<ExrImage> image = read_exr_from_memory(bytes, "<yc>");
  ASSERT_TRUE(image.ok()) << image.error().to_string();
  EXPECT_EQ(image->info.channels, "Y,RY,BY");
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Vec3 c = image->image.at(x, y);
      EXPECT_NEAR(c.x, 0.8f, 0.01f);
      EXPECT_NEAR(c.y, 0.4f, 0.01f);
      EXPECT_NEAR(c.z, 0.1f, 0.01f);
    }
  }
  // And cut short, like every other kind of file, it is an Error.
  for (std::size_t length = 0; length < bytes.size(); length += 7) {
    EXPECT_FALSE(
        read_exr_from_memory(Bytes(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(length)), "<yc>").ok());
  }
}

TEST(Exr, MissingColourChannelsReadAsZeroAndAlphaIsIgnored) {
  const Bytes bytes = test::make_scanline_exr(0, 0, 2, 2, {"G", "A"});
  Result<ExrImage> image = read_exr_from_memory(bytes, "<green>");
  ASSERT_TRUE(image.ok()) << image.error().to_string();
  EXPECT_EQ(image->info.channels, "G");
  EXPECT_TRUE(image->info.has_alpha);
  EXPECT_EQ(image->image.at(1, 1), (Vec3{0.0f, pattern_value(1, 1, 0, 0), 0.0f}));
}

TEST(Exr, FileWithoutColourChannelsIsAnError) {
  const Bytes bytes = test::make_scanline_exr(0, 0, 2, 2, {"Z", "depth.R"});
  Result<ExrImage> image = read_exr_from_memory(bytes, "depth.exr");
  ASSERT_FALSE(image.ok());
  EXPECT_EQ(image.error().file, "depth.exr");
  EXPECT_EQ(image.error().element, "channels");
  EXPECT_EQ(image.error().kind, ErrorKind::unsupported);
}

TEST(Exr, WriteGoesThroughATemporaryFileAndReplacesTheTarget) {
  probekit::testing::ScratchDir dir("probekit-exr");
  const auto path = dir / "out.exr";
  ASSERT_TRUE(write_exr(path, ramp_image(4, 4)).ok());
  ASSERT_TRUE(write_exr(path, ramp_image(6, 2)).ok());
  Result<ExrImage> back = read_exr(path);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(back->image.width, 6);
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1) << "a temporary file was left behind";

  const Status bad = write_exr(dir / "no-such-dir" / "x.exr", ramp_image(2, 2));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().file, (dir / "no-such-dir" / "x.exr").string());
  EXPECT_EQ(bad.error().kind, ErrorKind::io);
}

TEST(Exr, ReadFileErrorsNameThePath) {
  probekit::testing::ScratchDir dir("probekit-exr");
  Result<ExrImage> missing = read_exr(dir / "missing.exr");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().file, (dir / "missing.exr").string());
  EXPECT_EQ(missing.error().kind, ErrorKind::io);
  Result<ExrImage> directory = read_exr(dir.path());
  ASSERT_FALSE(directory.ok());
  EXPECT_EQ(directory.error().kind, ErrorKind::io);
}

}  // namespace
}  // namespace probekit::io
