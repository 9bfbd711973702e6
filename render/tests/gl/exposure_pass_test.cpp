// The GPU exposure reduction against hdr/luminance.h's log_average on the same read-back pixels:
// two views of one target holding different HDR content (a bright gradient with a black corner,
// a dim noise field), plus non-finite pixels, which both sides skip.
//
// Tolerance 1e-4 relative: the shader sums log2 in float (about 900 values per invocation, then
// a tree of 256), the C++ in double; the mean of log2 differs by ~1e-6 of its magnitude.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "gl/gl_test_util.h"
#include "probekit/hdr/luminance.h"
#include "probekit/render/exposure_pass.h"
#include "probekit/render/targets.h"

namespace probekit::render {
namespace {

constexpr int kWidth = 96, kHeight = 40;

std::vector<float> rgb_of_rect(const std::vector<float>& rgba, const Viewport& r) {
  std::vector<float> rgb;
  for (int y = r.y; y < r.y + r.height; ++y) {
    for (int x = r.x; x < r.x + r.width; ++x) {
      const std::size_t i = 4 * static_cast<std::size_t>(y * kWidth + x);
      rgb.insert(rgb.end(), {rgba[i], rgba[i + 1], rgba[i + 2]});
    }
  }
  return rgb;
}

TEST(ExposurePass, MatchesLogAverageLuminancePerView) {
  PROBEKIT_REQUIRE_GL();
  std::vector<float> pixels(4 * kWidth * kHeight);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> noise(0.0f, 0.05f);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      float* p = &pixels[4 * static_cast<std::size_t>(y * kWidth + x)];
      if (x < kWidth / 2) {
        const float v = x < 4 && y < 4 ? 0.0f : std::exp2(static_cast<float>(x + y) * 0.25f - 6.0f);
        p[0] = v;
        p[1] = 0.8f * v;
        p[2] = 0.5f * v;
      } else {
        p[0] = noise(rng);
        p[1] = noise(rng);
        p[2] = noise(rng);
      }
      p[3] = 1.0f;
    }
  }
  pixels[4 * (5 * kWidth + 60)] = std::numeric_limits<float>::infinity();
  pixels[4 * (7 * kWidth + 61) + 1] = std::numeric_limits<float>::quiet_NaN();

  TargetSet targets;
  ASSERT_TRUE(targets.ensure("hdr", TargetFormat::rgba16f, {kWidth, kHeight}).ok());
  upload_rgba32f(*targets.find("hdr"), pixels);
  const std::vector<float> stored = read_rgba32f(*targets.find("hdr"));  // as halves

  ExposurePassSettings settings;
  settings.views = {{0, 0, kWidth / 2, kHeight}, {kWidth / 2, 0, kWidth / 2, kHeight}};
  Result<std::unique_ptr<ExposurePass>> pass = ExposurePass::create(settings);
  ASSERT_TRUE(pass.ok()) << pass.error().to_string();
  ASSERT_TRUE((*pass)->run(targets).ok());
  const std::vector<ViewLuminance> gpu = (*pass)->results();
  ASSERT_EQ(gpu.size(), 2u);
  for (std::size_t v = 0; v < 2; ++v) {
    const LogAverage cpu = log_average(rgb_of_rect(stored, settings.views[v]));
    EXPECT_NEAR(gpu[v].log_average, cpu.luminance, 1e-4f * cpu.luminance) << "view " << v;
    EXPECT_EQ(gpu[v].finite_pixels, cpu.finite_pixels) << "view " << v;
    EXPECT_EQ(gpu[v].nonfinite_pixels, cpu.nonfinite_pixels) << "view " << v;
  }
  EXPECT_EQ(gpu[1].nonfinite_pixels, 2u);
  // The views measure different content: a bright gradient and dim noise.
  EXPECT_GT(gpu[0].log_average, 10.0f * gpu[1].log_average);
}

}  // namespace
}  // namespace probekit::render
