// Tone operators: published values, monotonicity, range, inverses, and the sRGB8 display
// pipeline (batched equals scalar).
#include "probekit/hdr/tonemap.h"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/hdr/srgb.h"
#include "probekit/runtime/core/cpu_features.h"

namespace probekit {
namespace {

TEST(Tonemap, OperatorsMatchTheirPublishedFormulas) {
  EXPECT_FLOAT_EQ(reinhard(1.0f), 0.5f);
  EXPECT_FLOAT_EQ(reinhard(3.0f), 0.75f);
  EXPECT_FLOAT_EQ(reinhard_white(4.0f, 4.0f), 1.0f);
  EXPECT_FLOAT_EQ(reinhard_white(1.0f, 2.0f), 1.0f * (1 + 1.0f / 4) / 2);
  // Hable: W maps to 1; f(0) = 0.
  EXPECT_FLOAT_EQ(hable(11.2f), 1.0f);
  EXPECT_NEAR(hable(0.0f), 0.0f, 1e-7f);
  // Uncharted 2 with exposure bias 2 at 0.18 middle grey: ((x(Ax+CB)+DE)/(x(Ax+B)+DF) - E/F) / f(W).
  const double x = 0.36, fx = (x * (0.15 * x + 0.05) + 0.004) / (x * (0.15 * x + 0.5) + 0.06) - 0.02 / 0.3;
  const double w = 11.2, fw = (w * (0.15 * w + 0.05) + 0.004) / (w * (0.15 * w + 0.5) + 0.06) - 0.02 / 0.3;
  EXPECT_NEAR(hable(0.36f), fx / fw, 1e-6);
  EXPECT_NEAR(aces_narkowicz(1.0f), (2.51 + 0.03) / (2.43 + 0.59 + 0.14), 1e-6);
  // Hill: grey 0.18 maps (through both matrices, which keep grey grey to 4 digits) to ~0.2.
  const Vec3 g = aces_hill(Vec3{0.18f, 0.18f, 0.18f});
  const double v = 0.18 * (0.59719 + 0.35458 + 0.04823);
  const double fit = (v * (v + 0.0245786) - 0.000090537) / (v * (0.983729 * v + 0.4329510) + 0.238081);
  EXPECT_NEAR(g.x, fit * (1.60475 - 0.53108 - 0.07367), 2e-4);
  EXPECT_NEAR(g.x, g.y, 1e-3f);
  EXPECT_NEAR(g.y, g.z, 1e-3f);
}

TEST(Tonemap, OperatorNamesRoundTrip) {
  EXPECT_EQ(to_string(ToneOperator::reinhard_white), "reinhard-white");
  EXPECT_EQ(to_string(ToneOperator::aces_hill), "aces-hill");
  for (int i = 0; i < kToneOperatorCount; ++i) {
    const auto op = static_cast<ToneOperator>(i);
    EXPECT_EQ(tone_operator_from_string(to_string(op)), op) << to_string(op);
  }
  EXPECT_FALSE(tone_operator_from_string("aces").has_value());
  EXPECT_FALSE(tone_operator_from_string("Clamp").has_value());
}

TEST(Tonemap, AllOperatorsAreMonotonicInRangeAndSafeOnBadInput) {
  for (int i = 0; i < kToneOperatorCount; ++i) {
    TonemapSettings s;
    s.op = static_cast<ToneOperator>(i);
    SCOPED_TRACE(std::string(to_string(s.op)));
    float previous = -1.0f;
    for (int k = 0; k <= 4000; ++k) {
      const float x = std::exp2(-16.0f + 26.0f * static_cast<float>(k) / 4000);
      const float y = tonemap(Vec3{x, x, x}, s).y;
      ASSERT_GE(y, previous) << x;
      ASSERT_LE(y, 1.0f);
      ASSERT_GE(y, 0.0f);
      previous = y;
    }
    const float inf = std::numeric_limits<float>::infinity();
    for (float bad : {std::numeric_limits<float>::quiet_NaN(), -1.0f, -inf}) {
      const Vec3 y = tonemap(Vec3{bad, bad, bad}, s);
      EXPECT_TRUE(is_finite(y));
      EXPECT_LE(y.x, 0.0f + 1e-6f);
    }
    const Vec3 y = tonemap(Vec3{inf, inf, inf}, s);
    EXPECT_EQ(y.x, 1.0f);
  }
}

TEST(Tonemap, InversesUndoTheOperators) {
  for (int i = 0; i < kToneOperatorCount; ++i) {
    TonemapSettings s;
    s.op = static_cast<ToneOperator>(i);
    SCOPED_TRACE(std::string(to_string(s.op)));
    for (int k = 0; k <= 200; ++k) {
      const float x = std::exp2(-8.0f + 10.0f * static_cast<float>(k) / 200);
      const Vec3 c{x, x * 0.7f, x * 0.4f};
      const Vec3 y = tonemap(c, s);
      if (std::max({y.x, y.y, y.z}) >= 0.999f || std::min({y.x, y.y, y.z}) <= 0.001f) continue;  // clamped
      const Vec3 back = tonemap_inverse(y, s);
      for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(back[ch], c[ch], 2e-4f * c[ch] + 2e-6f) << x << " channel " << ch;
    }
    // And the other way: display values through the inverse and back.
    for (int k = 1; k < 100; ++k) {
      const float d = static_cast<float>(k) / 100;
      const Vec3 y = tonemap(tonemap_inverse(Vec3{d, d, d}, s), s);
      if (s.op == ToneOperator::clamp) continue;
      ASSERT_NEAR(y.y, d, 1e-5f) << d;
    }
  }
  EXPECT_FLOAT_EQ(reinhard_inverse(0.5f), 1.0f);
  EXPECT_FLOAT_EQ(reinhard_white_inverse(1.0f, 4.0f), 4.0f);
  EXPECT_NEAR(hable_inverse(1.0f), 11.2f, 1e-3f);
}

TEST(Tonemap, Srgb8PipelineBatchedEqualsScalar) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<float> rgb;
  for (int i = 0; i < 1237; ++i) {
    rgb.push_back(std::exp2(-12.0f + 20.0f * unit(rng)));
    rgb.push_back(unit(rng) < 0.01f ? std::numeric_limits<float>::quiet_NaN() : std::exp2(-12.0f + 20.0f * unit(rng)));
    rgb.push_back(unit(rng) < 0.01f ? -1.0f : std::exp2(-12.0f + 20.0f * unit(rng)));
  }
  for (const KernelChoice kernels : {KernelChoice::automatic, KernelChoice::portable}) {
    for (int i = 0; i < kToneOperatorCount; ++i) {
      TonemapSettings s;
      s.op = static_cast<ToneOperator>(i);
      std::vector<std::uint32_t> out(rgb.size() / 3);
      tonemap_to_srgb8(rgb, 0.7f, s, out, kernels);
      for (std::size_t p = 0; p < out.size(); ++p) {
        ASSERT_EQ(out[p], tonemap_to_srgb8(Vec3{rgb[3 * p], rgb[3 * p + 1], rgb[3 * p + 2]}, 0.7f, s)) << p;
        ASSERT_EQ(out[p] >> 24, 255u);
      }
    }
  }
  // Reinhard of exposure 1 on 1.0 is 0.5 -> sRGB code round(255 * V(0.5)) = 188.
  TonemapSettings reinhard_settings;
  reinhard_settings.op = ToneOperator::reinhard;
  EXPECT_EQ(tonemap_to_srgb8(Vec3{1, 1, 1}, 1.0f, reinhard_settings) & 0xffu, 188u);
}

}  // namespace
}  // namespace probekit
