// The tone-mapping pass (shaders/tonemap.glsl) against hdr/tonemap.h, every operator, over a
// ramp of scene values rendered into a float target and read back.
//
// Tolerance: 2e-6 absolute on the display-referred [0, 1] output, about 1/2000 of an 8-bit
// step. The GLSL is float throughout; the C++ evaluates Hable's curve in double and the rest
// in float, and the driver may contract a * b + c into fused multiply-adds, so the two agree to a
// few float ulps, not bit for bit. Inputs are finite (GLSL does not promise IEEE NaN and
// infinity handling); negatives are included.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "gl/gl_test_util.h"
#include "probekit/hdr/srgb.h"
#include "probekit/hdr/tonemap.h"
#include "probekit/render/frame.h"
#include "probekit/render/tonemap_pass.h"

namespace probekit::render {
namespace {

constexpr int kWidth = 256, kHeight = 4;
constexpr float kTolerance = 2e-6f;

// Scene values from -1 to 1e4: zero, negatives, a log ramp, and values around reinhard-white's
// white point (4) and Hable's (11.2), where the curves change branch.
std::vector<float> ramp_values() {
  std::vector<float> v = {0.0f, -1.0f, -1e-3f, 3.999f, 4.0f, 4.001f, 11.2f, 11.21f, 1e4f};
  const std::size_t n = static_cast<std::size_t>(kWidth * kHeight) - v.size();
  for (std::size_t i = 0; i < n; ++i) {
    v.push_back(std::pow(10.0f, -4.0f + 8.0f * static_cast<float>(i) / static_cast<float>(n - 1)));
  }
  return v;
}

// RGB channels take the ramp in three different orders, so Hill's channel-mixing matrices see
// unequal channels.
std::vector<float> ramp_pixels(const std::vector<float>& v) {
  std::vector<float> rgba;
  const std::size_t n = v.size();
  for (std::size_t k = 0; k < n; ++k) {
    rgba.insert(rgba.end(), {v[k], v[(k * 7 + 3) % n], v[(k * 13 + 5) % n], 1.0f});
  }
  return rgba;
}

struct Rendered {
  std::vector<float> input;
  std::vector<float> output;
  std::vector<std::uint8_t> display;
};

Rendered render_ramp(const TonemapPassSettings& base) {
  TargetSet targets;
  EXPECT_TRUE(targets.ensure("ramp", TargetFormat::rgba32f, {kWidth, kHeight}).ok());
  Rendered r;
  r.input = ramp_pixels(ramp_values());
  upload_rgba32f(*targets.find("ramp"), r.input);
  TonemapPassSettings float_out = base, display_out = base;
  float_out.source = display_out.source = "ramp";
  float_out.output = "out";
  float_out.output_format = TargetFormat::rgba32f;
  display_out.output = "display";
  display_out.output_format = TargetFormat::srgb8_alpha8;
  Frame frame(false);
  auto a = TonemapPass::create(float_out);
  auto b = TonemapPass::create(display_out);
  EXPECT_TRUE(a.ok() && b.ok()) << (a.ok() ? "" : a.error().to_string());
  if (!a.ok() || !b.ok()) return r;
  frame.add(std::move(*a));
  frame.add(std::move(*b));
  Result<FrameTimings> t = frame.render(targets);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().to_string());
  r.output = read_rgba32f(*targets.find("out"));
  const io::ImageRgb8 image = read_display_image(*targets.find("display"));
  // Back to GL row order, like input and output.
  const auto w = static_cast<std::size_t>(kWidth);
  for (int y = kHeight - 1; y >= 0; --y) {
    const auto* row = image.pixels.data() + static_cast<std::size_t>(y) * w * 3;
    r.display.insert(r.display.end(), row, row + w * 3);
  }
  return r;
}

TEST(TonemapTwin, EveryOperatorMatchesTheCpp) {
  PROBEKIT_REQUIRE_GL();
  for (int op = 0; op < kToneOperatorCount; ++op) {
    TonemapPassSettings settings;
    settings.exposure = 1.5f;
    settings.tonemap.op = static_cast<ToneOperator>(op);
    const Rendered r = render_ramp(settings);
    ASSERT_EQ(r.output.size(), r.input.size());
    float worst = 0.0f;
    int worst_8bit = 0;
    for (std::size_t p = 0; p < r.input.size() / 4; ++p) {
      const Vec3 rgb{r.input[4 * p], r.input[4 * p + 1], r.input[4 * p + 2]};
      const Vec3 expected = tonemap(rgb * settings.exposure, settings.tonemap);
      const Vec3 got{r.output[4 * p], r.output[4 * p + 1], r.output[4 * p + 2]};
      for (int c = 0; c < 3; ++c) {
        const float err = std::fabs(got[c] - expected[c]);
        worst = std::max(worst, err);
        EXPECT_LE(err, kTolerance) << to_string(settings.tonemap.op) << " pixel " << p << " channel " << c << " input "
                                   << rgb[c];
      }
      // The sRGB8 target: the hardware's sRGB encoding against hdr/srgb.h's, within one step.
      const std::uint32_t packed = tonemap_to_srgb8(rgb, settings.exposure, settings.tonemap);
      for (int c = 0; c < 3; ++c) {
        const int want = static_cast<int>((packed >> (8 * c)) & 0xFFu);
        const int have = r.display[3 * p + static_cast<std::size_t>(c)];
        worst_8bit = std::max(worst_8bit, std::abs(want - have));
      }
    }
    EXPECT_LE(worst_8bit, 1) << to_string(settings.tonemap.op);
    std::printf("%-15s max |GLSL - C++| = %.3g, sRGB8 max step difference %d\n",
                std::string(to_string(settings.tonemap.op)).c_str(), static_cast<double>(worst), worst_8bit);
  }
}

}  // namespace
}  // namespace probekit::render
