// Mip-mapped OpenEXR writing and reading (exr_mip.h): level sizes, every level round-trips,
// cube maps keep their envmap attribute, wrong chains are refused, files written directly with
// OpenEXR read back level by level, truncated files fail cleanly.
#include "probekit/io/exr_mip.h"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "io_test_files.h"
#include "probekit/runtime/core/half.h"

namespace probekit::io {
namespace {

// A chain whose value differs per level, texel and channel.
std::vector<ImageRgb> pattern_chain(int w, int h) {
  std::vector<ImageRgb> levels;
  for (int l = 0; l < exr_mip_level_count(w, h); ++l) {
    const ExrLevelSize s = exr_mip_level_size(w, h, l);
    ImageRgb image(s.width, s.height);
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        image.set(x, y,
                  {test::pattern_value(x, y, 0, l), test::pattern_value(x, y, 1, l), test::pattern_value(x, y, 2, l)});
      }
    }
    levels.push_back(std::move(image));
  }
  return levels;
}

TEST(ExrMip, LevelCountsAndSizesRoundDown) {
  EXPECT_EQ(exr_mip_level_count(1, 1), 1);
  EXPECT_EQ(exr_mip_level_count(20, 7), 5);  // 20 10 5 2 1
  EXPECT_EQ(exr_mip_level_count(128, 768), 10);
  EXPECT_EQ(exr_mip_level_size(128, 768, 7), (ExrLevelSize{1, 6}));
  EXPECT_EQ(exr_mip_level_size(128, 768, 8), (ExrLevelSize{1, 3}));
  EXPECT_EQ(exr_mip_level_size(128, 768, 9), (ExrLevelSize{1, 1}));
  EXPECT_EQ(exr_mip_level_size(20, 7, 2), (ExrLevelSize{5, 1}));
}

TEST(ExrMip, EveryLevelRoundTripsExactlyInFloatAndToHalfPrecision) {
  const std::vector<ImageRgb> levels = pattern_chain(70, 33);  // more than one tile on level 0
  for (const ExrPixelType type : {ExrPixelType::float32, ExrPixelType::half}) {
    ExrWriteOptions options;
    options.pixel_type = type;
    options.comments = "mip test";
    auto bytes = encode_exr_mipmapped(levels, options);
    ASSERT_TRUE(bytes.ok()) << bytes.error().to_string();
    auto back = read_exr_mip_levels_from_memory(*bytes, "<test>");
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_TRUE(back->info.tiled);
    EXPECT_EQ(back->info.comments, "mip test");
    ASSERT_EQ(back->levels.size(), levels.size());
    EXPECT_EQ(back->info.level_count, static_cast<int>(levels.size()));
    for (std::size_t l = 0; l < levels.size(); ++l) {
      ASSERT_EQ(back->levels[l].width, levels[l].width);
      ASSERT_EQ(back->levels[l].height, levels[l].height);
      for (std::size_t i = 0; i < levels[l].pixels.size(); ++i) {
        const float want =
            type == ExrPixelType::half ? half_to_float(float_to_half(levels[l].pixels[i])) : levels[l].pixels[i];
        ASSERT_EQ(back->levels[l].pixels[i], want) << "level " << l << " value " << i;
      }
    }
  }
}

TEST(ExrMip, CubeMapsCarryTheEnvmapAttribute) {
  auto levels = pattern_chain(8, 48);
  ExrWriteOptions options;
  options.envmap = ExrEnvmap::cube;
  auto bytes = encode_exr_mipmapped(levels, options);
  ASSERT_TRUE(bytes.ok()) << bytes.error().to_string();
  auto back = read_exr_mip_levels_from_memory(*bytes, "<test>");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(back->info.envmap, ExrEnvmap::cube);
  EXPECT_EQ(back->levels.size(), 6u);  // 8x48 4x24 2x12 1x6 1x3 1x1
  // The single-level reader still reads level 0 of the same file.
  auto first = read_exr_from_memory(*bytes, "<test>");
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->image.pixels, back->levels[0].pixels);

  const auto not_cube = pattern_chain(8, 40);
  auto refused = encode_exr_mipmapped(not_cube, options);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().kind, ErrorKind::invalid_argument);
}

TEST(ExrMip, WrongChainsAreRefused) {
  auto levels = pattern_chain(16, 16);
  EXPECT_FALSE(encode_exr_mipmapped(std::span<const ImageRgb>(levels.data(), levels.size() - 1)).ok());
  auto wrong = levels;
  wrong[2] = ImageRgb(5, 4);
  auto e = encode_exr_mipmapped(wrong);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().element, "level 2");
  EXPECT_FALSE(encode_exr_mipmapped(std::span<const ImageRgb>{}).ok());
  ExrWriteOptions u32;
  u32.pixel_type = ExrPixelType::uint32;
  EXPECT_FALSE(encode_exr_mipmapped(levels, u32).ok());
}

TEST(ExrMip, ReadsEveryLevelOfAFileWrittenByOpenExr) {
  const test::Bytes bytes = test::make_tiled_mipmapped_exr(20, 7, 8);
  auto back = read_exr_mip_levels_from_memory(bytes, "<test>");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  ASSERT_EQ(back->levels.size(), 5u);
  for (int l = 0; l < 5; ++l) {
    const ImageRgb& level = back->levels[static_cast<std::size_t>(l)];
    ASSERT_EQ(level.width, exr_mip_level_size(20, 7, l).width);
    ASSERT_EQ(level.height, exr_mip_level_size(20, 7, l).height);
    const int x = level.width - 1;
    const int y = level.height - 1;
    for (int c = 0; c < 3; ++c) EXPECT_EQ(level.at(x, y)[c], test::pattern_value(x, y, c, l)) << "level " << l;
  }
}

TEST(ExrMip, ScanlineFilesGiveOneLevel) {
  ImageRgb image(3, 2);
  image.set(1, 1, {1, 2, 3});
  auto bytes = encode_exr(image);
  ASSERT_TRUE(bytes.ok());
  auto back = read_exr_mip_levels_from_memory(*bytes, "<test>");
  ASSERT_TRUE(back.ok());
  ASSERT_EQ(back->levels.size(), 1u);
  EXPECT_EQ(back->levels[0].at(1, 1), (Vec3{1, 2, 3}));
}

TEST(ExrMip, EveryTruncationFailsWithAnError) {
  auto levels = pattern_chain(8, 48);
  auto bytes = encode_exr_mipmapped(levels);
  ASSERT_TRUE(bytes.ok());
  for (std::size_t n = 0; n < bytes->size(); n += 7) {
    const std::vector<std::uint8_t> cut(bytes->begin(), bytes->begin() + static_cast<std::ptrdiff_t>(n));
    auto r = read_exr_mip_levels_from_memory(cut, "cut.exr");
    ASSERT_FALSE(r.ok()) << "truncated at " << n;
    EXPECT_EQ(r.error().file, "cut.exr");
  }
}

}  // namespace
}  // namespace probekit::io
