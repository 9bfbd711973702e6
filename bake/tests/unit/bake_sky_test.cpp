// Skies (uniform, environment image with rotation and intensity, Preetham analytic) and light
// rigs for the global probe.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "bake_test_scenes.h"
#include "probekit/bake/capture.h"
#include "probekit/bake/light_rig.h"
#include "probekit/bake/sampling.h"
#include "probekit/bake/sky.h"
#include "probekit/runtime/sh/latlong.h"
#include "probekit/runtime/sh/lights.h"
#include "probekit/runtime/sh/project.h"
#include "probekit/runtime/sh/rotate.h"

namespace probekit::bake {
namespace {

float max_abs_difference(const RadianceSh& a, const RadianceSh& b) {
  float m = 0.0f;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) m = std::max(m, std::fabs(a.at(c, i) - b.at(c, i)));
  }
  return m;
}

// A lat-long map whose radiance is a smooth function of direction: (1 + x, 1 + y, 1 + z) / 2.
io::EnvironmentImage gradient_latlong(int w, int h) {
  io::EnvironmentImage env;
  env.layout = io::EnvironmentLayout::latlong;
  env.image = io::ImageRgb(w, h);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const Vec3 d = latlong_pixel_direction(i, j, w, h);
      env.image.set(i, j, (Vec3{1, 1, 1} + d) * 0.5f);
    }
  }
  return env;
}

scene::Scene empty_scene() {
  scene::Scene s;
  s.source = "empty";
  return s;
}

TEST(Sky, UniformSkyIsCapturedWithoutBias) {
  const scene::Scene s = empty_scene();
  testing::TraceRig rig(s, PathSettings{}, Sky::uniform({0.5f, 1.0f, 2.0f}));
  CaptureSettings cs;
  cs.face_size = 8;
  cs.samples_per_texel = 16;
  CaptureWorkspace ws;
  const ProbeCapture c = capture_probe(*rig.paths, {0, 0, 0}, cs, 1, ws);
  // Every ray sees the same radiance; what varies is each sample's solid-angle weight in its
  // texel (capture.h), whose mean is 1: with 4 x 4 strata a texel's weights average to 1
  // within 0.3 %, and over the sphere to far less.
  const RadianceSh expected = rig.sky.radiance_sh();
  for (int ch = 0; ch < 3; ++ch) {
    EXPECT_NEAR(c.sh.at(ch, 0) / expected.at(ch, 0), 1.0f, 1e-3f);
    for (int i = 1; i < kShCoeffCount; ++i) EXPECT_LT(std::fabs(c.sh.at(ch, i)), 2e-3f * expected.at(ch, 0));
  }
  EXPECT_NEAR(expected.ch[2][0], 2.0f * 2.0f * std::sqrt(kPi), 1e-5f);
  EXPECT_EQ(c.stats.hits, 0u);
}

// A sky brighter than the half range: the capture pre-exposes the cube, so the SH keeps every
// bit of the radiance; only the cube handed back (the atlas's) saturates.
TEST(Sky, RadianceBeyondTheHalfRangeIsCapturedWithoutSaturating) {
  const scene::Scene s = empty_scene();
  testing::TraceRig rig(s, PathSettings{}, Sky::uniform({1e5f, 3e5f, 5e4f}));
  CaptureSettings cs;
  cs.face_size = 4;
  cs.samples_per_texel = 4;
  CaptureWorkspace ws;
  const ProbeCapture c = capture_probe(*rig.paths, {0, 0, 0}, cs, 1, ws);
  EXPECT_EQ(c.stats.saturated_values, 0u);
  const RadianceSh expected = rig.sky.radiance_sh();
  for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(c.sh.at(ch, 0) / expected.at(ch, 0), 1.0f, 2e-3f) << ch;

  std::vector<std::uint16_t> cube(cubemap_value_count(cs.face_size));
  const ProbeCapture kept = capture_probe(*rig.paths, {0, 0, 0}, cs, 1, ws, cube);
  EXPECT_EQ(kept.stats.saturated_values, cube.size() / 3 * 2);  // red and green, not blue
  EXPECT_EQ(max_abs_difference(kept.sh, c.sh), 0.0f);
}

// The analytic sky in nits, the default one and a clear low sun (whose circumsolar sky exceeds
// the half range at face size 16): no texel saturates, and the SH is the sky's own projection.
// The cube kept as radiance (an atlas's) shows what the capture stored before pre-exposure.
TEST(Sky, AnalyticSkiesAreCapturedWithoutSaturating) {
  const scene::Scene s = empty_scene();
  AnalyticSkyParams low_sun;
  low_sun.sun_elevation_degrees = 15.0f;
  low_sun.turbidity = 2.0f;
  for (const AnalyticSkyParams& params : {AnalyticSkyParams{}, low_sun}) {
    auto sky = Sky::analytic(params);
    ASSERT_TRUE(sky.ok()) << sky.error().to_string();
    testing::TraceRig rig(s, PathSettings{}, *sky);
    CaptureSettings cs;
    cs.face_size = 16;
    cs.samples_per_texel = 4;
    cs.include_direct = false;
    CaptureWorkspace ws;
    const ProbeCapture c = capture_probe(*rig.paths, {0, 0, 0}, cs, 3, ws);
    EXPECT_EQ(c.stats.saturated_values, 0u);
    const RadianceSh expected = sky->radiance_sh();
    float worst = 0.0f;
    for (int ch = 0; ch < 3; ++ch) {
      for (int i = 0; i < kShCoeffCount; ++i)
        worst = std::max(worst, std::fabs(c.sh.at(ch, i) - expected.at(ch, i)) / expected.at(ch, 0));
    }
    std::vector<std::uint16_t> cube(cubemap_value_count(cs.face_size));
    const ProbeCapture kept = capture_probe(*rig.paths, {0, 0, 0}, cs, 3, ws, cube);
    std::printf("sun %g deg, turbidity %g: SH within %.4f of the sky's; radiance cube saturates %u values\n",
                static_cast<double>(params.sun_elevation_degrees), static_cast<double>(params.turbidity),
                static_cast<double>(worst), kept.stats.saturated_values);
    EXPECT_LT(worst, 0.02f);
  }
}

TEST(Sky, EnvironmentLookupRotatesAndScales) {
  auto sky = Sky::environment(gradient_latlong(256, 128), 2.0f, 90.0f, "gradient");
  ASSERT_TRUE(sky.ok()) << sky.error().to_string();
  // The image's +X (radiance (1, 0.5, 0.5)) turned by +90 degrees about +Y lands at R(+X) = -Z.
  const Vec3 at_minus_z = sky->radiance({0, 0, -1});
  EXPECT_NEAR(at_minus_z.x, 2.0f * 1.0f, 0.02f);
  EXPECT_NEAR(at_minus_z.y, 2.0f * 0.5f, 0.02f);
  EXPECT_NEAR(at_minus_z.z, 2.0f * 0.5f, 0.02f);
  // Up is unchanged by a turn about +Y.
  EXPECT_NEAR(sky->radiance({0, 1, 0}).y, 2.0f, 0.02f);
  // The sky's SH is the image's, rotated and scaled.
  const io::EnvironmentImage img = gradient_latlong(256, 128);
  const RadianceSh expected = rotate_sh(project_latlong(EnvImageView::rgb_f32(img.image.pixels.data(), 256, 128)),
                                        to_mat3(quat_from_axis_angle({0, 1, 0}, kPi / 2.0f))) *
                              2.0f;
  EXPECT_LT(max_abs_difference(sky->radiance_sh(), expected), 1e-5f);
  // And a probe in empty space captures that SH (the function is linear: L1 holds it exactly).
  const scene::Scene s = empty_scene();
  testing::TraceRig rig(s, PathSettings{}, *sky);
  CaptureSettings cs;
  cs.face_size = 16;
  cs.samples_per_texel = 1;
  CaptureWorkspace ws;
  const ProbeCapture c = capture_probe(*rig.paths, {0, 0, 0}, cs, 2, ws);
  EXPECT_LT(max_abs_difference(c.sh, expected), 0.01f * expected.ch[0][0]);
}

TEST(Sky, EnvironmentRejectsBadArguments) {
  EXPECT_FALSE(Sky::environment(io::EnvironmentImage{}, 1.0f, 0.0f, "empty").ok());
  EXPECT_FALSE(Sky::environment(gradient_latlong(8, 4), -1.0f, 0.0f, "x").ok());
  EXPECT_FALSE(Sky::environment(gradient_latlong(8, 4), 1.0f, NAN, "x").ok());
  // Radiance whose projection no float holds (3.4e38 in a row, or a finite image times a huge
  // intensity) is refused, naming the file, instead of becoming an infinite global probe.
  io::EnvironmentImage huge = gradient_latlong(8, 4);
  for (int x = 0; x < 8; ++x) huge.image.set(x, 1, {3.4e38f, 3.4e38f, 3.4e38f});
  const auto refused = Sky::environment(huge, 1.0f, 0.0f, "huge.exr");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().file, "huge.exr");
  EXPECT_NE(refused.error().message.find("overflows single precision"), std::string::npos);
  EXPECT_FALSE(Sky::environment(gradient_latlong(8, 4), 3e38f, 0.0f, "x").ok());
  EXPECT_TRUE(Sky::environment(gradient_latlong(8, 4), 1e30f, 0.0f, "x").ok());
}

TEST(Sky, AnalyticSkyIsPreethamWithADirectionalSun) {
  AnalyticSkyParams p;
  p.sun_elevation_degrees = 30.0f;
  p.sun_azimuth_degrees = 90.0f;  // towards +X
  p.turbidity = 3.0f;
  auto sky = Sky::analytic(p);
  ASSERT_TRUE(sky.ok()) << sky.error().to_string();
  // Zenith luminance: Preetham's formula in cd/m^2, and the Rec.709 luminance of the RGB
  // equals the model's Y (same primaries and white).
  const float theta_s = (90.0f - 30.0f) * kPi / 180.0f;
  const float chi = (4.0f / 9.0f - 3.0f / 120.0f) * (kPi - 2.0f * theta_s);
  const float yz = ((4.0453f * 3.0f - 4.9710f) * std::tan(chi) - 0.2155f * 3.0f + 2.4192f) * 1000.0f;
  const Vec3 zenith = sky->radiance({0, 1, 0});
  EXPECT_NEAR(luminance(zenith) / yz, 1.0f, 0.01f);
  // Blue sky: more blue than red overhead; brighter towards the sun than away from it.
  EXPECT_GT(zenith.z, zenith.x);
  const Vec3 towards = sky->radiance(normalize(Vec3{1.0f, 0.3f, 0.0f}));
  const Vec3 away = sky->radiance(normalize(Vec3{-1.0f, 0.3f, 0.0f}));
  EXPECT_GT(luminance(towards), luminance(away));
  // The sun is a directional light towards +X at 30 degrees.
  const auto sun = sky->sun();
  ASSERT_TRUE(sun.has_value());
  EXPECT_NEAR(sun->to_light.x, std::cos(kPi / 6.0f), 1e-5f);
  EXPECT_NEAR(sun->to_light.y, 0.5f, 1e-5f);
  EXPECT_NEAR(sun->intensity.x, 100000.0f, 1e-2f);
  // Below the horizon: uniform ground.
  EXPECT_FLOAT_EQ(sky->radiance({0, -1, 0}).x, sky->radiance(normalize(Vec3{1, -1, 0})).x);
  EXPECT_GT(sky->radiance({0, -1, 0}).x, 0.0f);
  // Parameter checks.
  p.sun_elevation_degrees = -5.0f;
  EXPECT_FALSE(Sky::analytic(p).ok());
  p.sun_elevation_degrees = 30.0f;
  p.turbidity = 20.0f;
  EXPECT_FALSE(Sky::analytic(p).ok());
}

TEST(LightRig, ParsesDirectionalAmbientAndHemisphereLights) {
  const char* text = R"({
    "version": 1,
    "directional": [{"direction": [0, 2, 0], "illuminance": [3, 2, 1]}],
    "ambient": [{"radiance": 0.5}],
    "hemisphere": [{"up": [0, 1, 0], "sky": [1, 1, 1], "ground": 0}]
  })";
  auto rig = parse_light_rig(text, "rig.json");
  ASSERT_TRUE(rig.ok()) << rig.error().to_string();
  const RadianceSh expected = sh_directional_light({0, 1, 0}, {3, 2, 1}) + sh_ambient_light({0.5f, 0.5f, 0.5f}) +
                              sh_hemisphere_light({0, 1, 0}, {1, 1, 1}, {0, 0, 0});
  EXPECT_LT(max_abs_difference(*rig, expected), 1e-6f);
  auto empty = parse_light_rig("{}", "empty.json");
  ASSERT_TRUE(empty.ok());
  EXPECT_LT(max_abs_difference(*empty, RadianceSh{}), 1e-9f);
}

TEST(LightRig, ErrorsNameTheElement) {
  struct Case {
    const char* text;
    const char* element;
  };
  const Case cases[] = {
      {"[1, 2]", ""},
      {"{\"directional\": [{\"direction\": [0, 0, 0], \"illuminance\": 1}]}", "directional[0].direction"},
      {"{\"directional\": [{\"direction\": [0, 1, 0]}]}", "directional[0].illuminance"},
      {"{\"directional\": [{\"direction\": [0, 1, 0], \"illuminance\": 1, \"colour\": 1}]}", "directional[0].colour"},
      {"{\"ambient\": [{\"radiance\": [1, 2]}]}", "ambient[0].radiance"},
      {"{\"ambient\": {\"radiance\": 1}}", "ambient"},
      {"{\"spot\": []}", "spot"},
      {"{\"version\": 2}", "version"},
      {"{\"hemisphere\": [{\"up\": [0, 1, 0], \"sky\": 1, \"ground\": 1e39}]}", "hemisphere[0].ground"},
      {"{\"ambient\": [", ""},
      {"{\"ambient\": [{\"radiance\": [1e400, 1, 1]}]}", ""},  // too large for a double: a JSON error
      // A key twice: the first light list, or the first radiance, would be dropped silently.
      {"{\"ambient\": [], \"ambient\": []}", "ambient"},
      {"{\"directional\": [{\"direction\": [0, 1, 0], \"illuminance\": 1, \"direction\": [1, 0, 0]}]}",
       "directional[0].direction"},
  };
  for (const Case& c : cases) {
    auto rig = parse_light_rig(c.text, "rig.json");
    ASSERT_FALSE(rig.ok()) << c.text;
    EXPECT_EQ(rig.error().file, "rig.json");
    EXPECT_EQ(rig.error().element, c.element) << c.text << ": " << rig.error().to_string();
  }
  EXPECT_FALSE(read_light_rig("/nonexistent/rig.json").ok());
}

}  // namespace
}  // namespace probekit::bake
