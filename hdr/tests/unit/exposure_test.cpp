// Pre-exposure state (first frame, history, camera cuts, bad measurements), the luminance
// averages (log-average, histogram percentile window) and frame-rate independent adaptation.
#include "probekit/hdr/exposure.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/hdr/luminance.h"

namespace probekit {
namespace {

std::vector<float> grey_pixels(std::initializer_list<float> ys) {
  std::vector<float> rgb;
  for (float y : ys) rgb.insert(rgb.end(), {y, y, y});
  return rgb;
}

TEST(PreExposure, FirstFrameUsesTheFirstFrameExposureThenFollowsThePreviousAverage) {
  PreExposureSettings s;
  s.expected_exposure = 0.5f;
  s.first_frame_exposure = 2.0f;
  PreExposure pre(s);
  EXPECT_FALSE(pre.has_history());
  EXPECT_EQ(pre.exposure(), 2.0f);
  // Frame 1 was stored with exposure 2 and the target averaged 8: the scene averaged 4.
  pre.end_frame(8.0f);
  EXPECT_TRUE(pre.has_history());
  EXPECT_FLOAT_EQ(pre.previous_average(), 4.0f);
  EXPECT_FLOAT_EQ(pre.exposure(), 0.5f / 4.0f);
  // Frame 2, stored with 1/8: the target averaged 0.5 -> the scene still 4: stable.
  pre.end_frame(0.5f);
  EXPECT_FLOAT_EQ(pre.exposure(), 0.125f);
  // A black or broken measurement keeps the state.
  for (float bad : {0.0f, -1.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    pre.end_frame(bad);
    EXPECT_FLOAT_EQ(pre.exposure(), 0.125f);
  }
  pre.set_previous_average(0.01f);
  EXPECT_FLOAT_EQ(pre.exposure(), 50.0f);
  pre.reset();
  EXPECT_FALSE(pre.has_history());
  EXPECT_EQ(pre.exposure(), 2.0f);
  // Clamping.
  EXPECT_EQ(pre_exposure_for(1e-30f, s), s.max_exposure);
  EXPECT_EQ(pre_exposure_for(1e30f, s), s.min_exposure);
  EXPECT_EQ(pre_exposure_for(std::numeric_limits<float>::quiet_NaN(), s), 2.0f);
  EXPECT_FLOAT_EQ(display_exposure_for_target(0.18f, 0.5f), 0.36f);
}

TEST(PreExposure, ApplyScalesAndReplacesNan) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> v = {1.0f, -2.0f, nan, std::numeric_limits<float>::infinity(), 0.0f, 3.0f};
  apply_pre_exposure(v, 0.5f, v);  // in place
  EXPECT_EQ(v[0], 0.5f);
  EXPECT_EQ(v[1], -1.0f);
  EXPECT_EQ(v[2], 0.0f);
  EXPECT_TRUE(std::isinf(v[3]));
  EXPECT_EQ(v[5], 1.5f);
}

TEST(Luminance, LogAverageIsTheGeometricMeanAndSkipsNonFinitePixels) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto rgb = grey_pixels({1.0f, 4.0f, 16.0f, nan, std::numeric_limits<float>::infinity()});
  const LogAverage a = log_average(rgb, 1e-9f);
  EXPECT_NEAR(a.luminance, 4.0f, 4e-5f);
  EXPECT_EQ(a.finite_pixels, 3u);
  EXPECT_EQ(a.nonfinite_pixels, 2u);
  EXPECT_NEAR(log_average_luminance(grey_pixels({0.0f, 0.0f}), 1e-4f), 1e-4f, 1e-9f);
  EXPECT_EQ(log_average_luminance({}), 0.0f);
  // Luminance weights (DESIGN.md): pure green counts 0.7152.
  EXPECT_NEAR(log_average_luminance(std::vector<float>{0, 1, 0}, 1e-9f), 0.7152f, 1e-5f);
}

TEST(Luminance, HistogramAverageUsesThePercentileWindow) {
  // 80 pixels at 2^0, 10 at 2^-8 (darkest 10%), 10 at 2^8 (brightest 10%).
  std::vector<float> rgb;
  for (int i = 0; i < 80; ++i) rgb.insert(rgb.end(), {1, 1, 1});
  for (int i = 0; i < 10; ++i) rgb.insert(rgb.end(), {0x1p-8f, 0x1p-8f, 0x1p-8f});
  for (int i = 0; i < 10; ++i) rgb.insert(rgb.end(), {256, 256, 256});
  rgb.insert(rgb.end(), {std::numeric_limits<float>::quiet_NaN(), 0, 0});
  LuminanceHistogramSettings s;
  s.min_log2 = -10;
  s.max_log2 = 10;
  s.bins = 20;  // 1-stop bins: 2^0 falls in the bin [0, 1), centre 0.5
  const LuminanceHistogram h = build_luminance_histogram(rgb, s);
  EXPECT_EQ(h.total, 100u);
  EXPECT_EQ(h.nonfinite, 1u);
  EXPECT_EQ(h.counts[10], 80u);
  EXPECT_EQ(h.counts[2], 10u);
  EXPECT_EQ(h.counts[18], 10u);
  // The 10-90% window holds only the 2^0 pixels: 2^0.5 (their bin centre).
  EXPECT_NEAR(histogram_average_luminance(h, 10, 90), std::sqrt(2.0f), 1e-5f);
  // 0-100% is the mean of all bin centres: (80 * 0.5 + 10 * -7.5 + 10 * 8.5) / 100 = 0.5.
  EXPECT_NEAR(histogram_average_luminance(h, 0, 100), std::exp2(0.5f), 1e-5f);
  // 0-90%: (80 * 0.5 + 10 * -7.5) / 90.
  EXPECT_NEAR(histogram_average_luminance(h, 0, 90), std::exp2((40.0f - 75.0f) / 90.0f), 1e-5f);
  // Out-of-range pixels land in the end bins; black in bin 0.
  const LuminanceHistogram e = build_luminance_histogram(grey_pixels({0.0f, 1e-30f, 1e30f}), s);
  EXPECT_EQ(e.counts[0], 2u);
  EXPECT_EQ(e.counts[19], 1u);
  EXPECT_EQ(histogram_average_luminance(build_luminance_histogram({}, s)), 0.0f);
}

TEST(EyeAdaptation, IsFrameRateIndependent) {
  for (const auto& [from, to] : {std::pair{0.05f, 3.0f}, std::pair{3.0f, 0.05f}, std::pair{1.0f, 1.5f}}) {
    float stepped = from;
    for (int i = 0; i < 60; ++i) stepped = adapt_luminance(stepped, to, 1.0f / 60.0f);
    const float once = adapt_luminance(from, to, 1.0f);
    EXPECT_NEAR(stepped / once, 1.0f, 1e-5f) << from << " -> " << to;
    // It moved most of the way, exponentially in stops: speed 3 (brighter) or 1 (darker).
    const float speed = to > from ? 3.0f : 1.0f;
    const float expected = std::exp2(std::log2(to) + (std::log2(from) - std::log2(to)) * std::exp(-speed));
    EXPECT_NEAR(once / expected, 1.0f, 1e-5f);
  }
  // Brightening is faster than darkening with the default speeds.
  const float up = adapt_luminance(1.0f, 16.0f, 0.1f), down = adapt_luminance(16.0f, 1.0f, 0.1f);
  const float stops_up = std::log2(up) - 0.0f, stops_down = 4.0f - std::log2(down);
  EXPECT_GT(stops_up, stops_down);
  EXPECT_EQ(adapt_luminance(2.0f, 8.0f, 0.0f), 2.0f);
  EXPECT_EQ(adapt_luminance(2.0f, std::numeric_limits<float>::quiet_NaN(), 1.0f), 2.0f);
  EXPECT_EQ(adapt_luminance(0.0f, 8.0f, 1.0f), 8.0f);

  EyeAdaptation eye;
  EXPECT_FALSE(eye.has_history());
  EXPECT_EQ(eye.update(5.0f, 1.0f / 60), 5.0f);  // first frame snaps
  const float next = eye.update(10.0f, 1.0f / 60);
  EXPECT_GT(next, 5.0f);
  EXPECT_LT(next, 10.0f);
  EXPECT_EQ(eye.update(std::numeric_limits<float>::quiet_NaN(), 1.0f / 60), next);
  eye.reset();
  EXPECT_EQ(eye.update(0.5f, 1.0f / 60), 0.5f);
}

}  // namespace
}  // namespace probekit
