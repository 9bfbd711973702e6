// ImageRgb value statistics.
#include "probekit/io/image.h"

#include <limits>

#include <gtest/gtest.h>

namespace probekit::io {
namespace {

TEST(ImageValueStats, CountsNanInfNegativeAndMax) {
  ImageRgb image(2, 2);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  image.pixels = {1.0f, nan, -2.0f, inf, -inf, 0.5f, -0.0f, 7.0f, nan, 3.0f, -1e-30f, 2.0f};
  const ImageValueStats stats = image_value_stats(image);
  EXPECT_EQ(stats.nan_count, 2u);
  EXPECT_EQ(stats.inf_count, 2u);
  EXPECT_EQ(stats.negative_count, 2u);  // -2 and -1e-30; -0 is not negative
  EXPECT_EQ(stats.max_finite, 7.0f);
  EXPECT_EQ(count_nonfinite(image), 4u);
}

TEST(ImageValueStats, AllNegativeImageReportsLargestValue) {
  ImageRgb image(1, 1);
  image.pixels = {-3.0f, -1.0f, -2.0f};
  EXPECT_EQ(image_value_stats(image).max_finite, -1.0f);
  EXPECT_EQ(image_value_stats(ImageRgb{}).max_finite, 0.0f);
}

TEST(ImageRgb, IndexingIsRowMajorRgb) {
  ImageRgb image(3, 2);
  image.set(2, 1, {1.0f, 2.0f, 3.0f});
  EXPECT_EQ(image.index(2, 1), (1u * 3u + 2u) * 3u);
  EXPECT_EQ(image.pixels[15], 1.0f);
  EXPECT_EQ(image.at(2, 1), (Vec3{1.0f, 2.0f, 3.0f}));
  EXPECT_FALSE(image.empty());
  EXPECT_TRUE(ImageRgb{}.empty());
}

}  // namespace
}  // namespace probekit::io
