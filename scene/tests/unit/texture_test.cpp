// Texture sampling: sRGB decoding, wrap modes, nearest and bilinear filtering (texture.h).
#include "probekit/scene/texture.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace probekit::scene {
namespace {

// A width x 1 (or 1 x height) texture whose red channel counts texels: 0, 10, 20, ...
TextureImage ramp(int width, int height, ColorEncoding encoding = ColorEncoding::linear) {
  TextureImage t;
  t.encoding = encoding;
  t.image.width = width;
  t.image.height = height;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const auto v = static_cast<std::uint8_t>(10 * (x + y));
      t.image.pixels.insert(t.image.pixels.end(), {v, 0, 0, 255});
    }
  }
  return t;
}

float red(const Rgba& c) { return c.r * 255.0f; }

TEST(Srgb, MatchesTheStandardCurve) {
  EXPECT_FLOAT_EQ(srgb8_to_linear(0), 0.0f);
  EXPECT_FLOAT_EQ(srgb8_to_linear(255), 1.0f);
  EXPECT_NEAR(srgb8_to_linear(128), 0.2158605f, 1e-6f);              // ((128/255 + 0.055) / 1.055)^2.4
  EXPECT_NEAR(srgb8_to_linear(10), 10.0f / 255.0f / 12.92f, 1e-7f);  // linear segment
  for (int i = 0; i <= 255; ++i) {
    const float v = static_cast<float>(i) / 255.0f;
    EXPECT_NEAR(linear_to_srgb(srgb_to_linear(v)), v, 1e-5f);
  }
}

TEST(Texel, DecodesSrgbColourButNotAlpha) {
  TextureImage t;
  t.image = {1, 1, {128, 128, 128, 128}};
  t.encoding = ColorEncoding::srgb;
  const Rgba c = texel(t, 0, 0);
  EXPECT_NEAR(c.r, 0.2158605f, 1e-6f);
  EXPECT_NEAR(c.a, 128.0f / 255.0f, 1e-7f);
  t.encoding = ColorEncoding::linear;
  EXPECT_NEAR(texel(t, 0, 0).r, 128.0f / 255.0f, 1e-7f);
}

TEST(Sample, NearestHitsTexelCentresAndWraps) {
  const TextureImage t = ramp(4, 1);
  TextureSampler s;
  s.filter = TextureFilter::nearest;
  EXPECT_FLOAT_EQ(red(sample(t, s, {0.125f, 0.5f})), 0.0f);
  EXPECT_FLOAT_EQ(red(sample(t, s, {0.375f, 0.5f})), 10.0f);
  EXPECT_FLOAT_EQ(red(sample(t, s, {0.875f, 0.5f})), 30.0f);
  EXPECT_FLOAT_EQ(red(sample(t, s, {1.125f, 0.5f})), 0.0f);    // repeat
  EXPECT_FLOAT_EQ(red(sample(t, s, {-0.125f, 0.5f})), 30.0f);  // repeat, negative
  s.wrap_s = WrapMode::clamp_to_edge;
  EXPECT_FLOAT_EQ(red(sample(t, s, {1.5f, 0.5f})), 30.0f);
  EXPECT_FLOAT_EQ(red(sample(t, s, {-3.0f, 0.5f})), 0.0f);
  s.wrap_s = WrapMode::mirrored_repeat;
  EXPECT_FLOAT_EQ(red(sample(t, s, {1.125f, 0.5f})), 30.0f);  // mirrored: 1 + 1/8 maps to 1 - 1/8
  EXPECT_FLOAT_EQ(red(sample(t, s, {1.875f, 0.5f})), 0.0f);
  EXPECT_FLOAT_EQ(red(sample(t, s, {2.125f, 0.5f})), 0.0f);
}

TEST(Sample, BilinearInterpolatesBetweenCentres) {
  const TextureImage t = ramp(4, 1);
  TextureSampler s;                                              // linear, repeat
  EXPECT_NEAR(red(sample(t, s, {0.25f, 0.5f})), 5.0f, 1e-4f);    // half way between texels 0 and 1
  EXPECT_NEAR(red(sample(t, s, {0.375f, 0.5f})), 10.0f, 1e-4f);  // on texel 1's centre
  EXPECT_NEAR(red(sample(t, s, {0.0f, 0.5f})), 15.0f, 1e-4f);    // repeat: between texel 3 and texel 0
  s.wrap_s = WrapMode::clamp_to_edge;
  EXPECT_NEAR(red(sample(t, s, {0.0f, 0.5f})), 0.0f, 1e-4f);
  EXPECT_NEAR(red(sample(t, s, {1.0f, 0.5f})), 30.0f, 1e-4f);
  // v grows downwards: row 0 is the top.
  const TextureImage column = ramp(1, 4);
  s = TextureSampler{};
  s.filter = TextureFilter::nearest;
  EXPECT_FLOAT_EQ(red(sample(column, s, {0.5f, 0.1f})), 0.0f);
  EXPECT_FLOAT_EQ(red(sample(column, s, {0.5f, 0.9f})), 30.0f);
}

TEST(Sample, KeepsPrecisionForLargeRepeatedCoordinates) {
  const TextureImage t = ramp(4, 1);
  TextureSampler s;
  s.filter = TextureFilter::nearest;
  EXPECT_FLOAT_EQ(red(sample(t, s, {1000.375f, 0.5f})), 10.0f);
}

TEST(Sample, HandlesEmptyImagesAndNonFiniteCoordinates) {
  const TextureImage empty;
  EXPECT_EQ(sample(empty, {}, {0.5f, 0.5f}), Rgba{});
  const TextureImage t = ramp(4, 1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FLOAT_EQ(red(sample(t, {}, {nan, 0.5f})), 0.0f);
  EXPECT_FLOAT_EQ(red(sample(t, {}, {std::numeric_limits<float>::infinity(), 0.5f})), 0.0f);
}

}  // namespace
}  // namespace probekit::scene
