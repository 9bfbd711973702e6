// Direct light at a probe and the first bounce, against closed forms:
//  - punctual lights seen from a probe are exact delta SH (E Y_i(d)), shadowed by geometry and
//    left out with include_direct = false;
//  - a large Lambertian floor of albedo r under a directional light of E lux from straight
//    above has radiance r E / pi, so a probe above it sees a uniform lower hemisphere; the
//    irradiance of a uniform hemisphere, pi L (1 + n.down) / 2, is linear in n, so its L2
//    projection is exact: r E facing down, r E / 2 facing sideways, 0 facing up;
//  - next-event estimation towards emitters with MIS and plain BSDF sampling agree.
#include <cmath>

#include <gtest/gtest.h>

#include "bake_test_scenes.h"
#include "probekit/bake/capture.h"
#include "probekit/bake/rng.h"
#include "probekit/runtime/sh/lights.h"

namespace probekit::bake {
namespace {

using testing::add_box;
using testing::add_material;
using testing::add_quad;
using testing::finish;
using testing::irradiance;
using testing::TraceRig;

scene::Light directional_down(float lux) {
  scene::Light l;
  l.type = scene::LightType::directional;
  l.intensity = lux;
  l.direction = {0.0f, -1.0f, 0.0f};
  return l;
}

float max_abs_difference(const RadianceSh& a, const RadianceSh& b) {
  float m = 0.0f;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) m = std::max(m, std::fabs(a.at(c, i) - b.at(c, i)));
  }
  return m;
}

CaptureSettings small_capture() {
  CaptureSettings cs;
  cs.face_size = 8;
  cs.samples_per_texel = 1;
  return cs;
}

TEST(DirectLight, PunctualLightsAreExactDeltaShAndCastShadows) {
  scene::Scene s;
  const auto m = add_material(s, {0.5f, 0.5f, 0.5f});
  // An occluder far to the side: it blocks the point light for probes behind it only.
  add_quad(s, m, {10.0f, 0.0f, -1.0f}, {0.0f, 0.0f, 2.0f}, {0.0f, 2.0f, 0.0f});
  scene::Light point;
  point.type = scene::LightType::point;
  point.intensity = 40.0f;
  point.color = {1.0f, 0.5f, 0.25f};
  point.position = {12.0f, 1.0f, 0.0f};
  s.lights = {directional_down(3.0f), point};
  finish(s);
  PathSettings ps;
  ps.max_bounces = 0;  // the probe only sees black sky and the grey quad, unlit by nothing
  TraceRig rig(s, ps);
  CaptureWorkspace ws;
  RayCounts counts;

  // In front of the occluder (x < 10, seen from the light at x = 12: shadowed).
  const Vec3 shadowed{8.0f, 1.0f, 0.0f};
  RadianceSh expected = sh_directional_light({0, 1, 0}, {3, 3, 3});
  EXPECT_LT(max_abs_difference(rig.paths->punctual_direct_sh(shadowed, counts), expected), 1e-6f);
  // Beyond the light (x = 14): both lights reach it; the point light from -X at 2 m.
  const Vec3 open{14.0f, 1.0f, 0.0f};
  expected += sh_directional_light({-1, 0, 0}, Vec3{1.0f, 0.5f, 0.25f} * (40.0f / 4.0f));
  EXPECT_LT(max_abs_difference(rig.paths->punctual_direct_sh(open, counts), expected), 1e-5f);

  // A capture adds exactly that to what its cubemap holds (nothing lit here: the quad is
  // dark at zero bounces) and leaves it out on request.
  CaptureSettings cs = small_capture();
  const ProbeCapture with = capture_probe(*rig.paths, open, cs, 1, ws);
  EXPECT_LT(max_abs_difference(with.sh, expected), 1e-5f);
  cs.include_direct = false;
  const ProbeCapture without = capture_probe(*rig.paths, open, cs, 1, ws);
  EXPECT_LT(max_abs_difference(without.sh, RadianceSh{}), 1e-7f);
}

TEST(DirectLight, RealtimeLightsAreNotBaked) {
  scene::Scene s;
  const auto m = add_material(s, {0.5f, 0.5f, 0.5f});
  add_quad(s, m, {-1, -1, -5}, {2, 0, 0}, {0, 2, 0});
  scene::Light l = directional_down(5.0f);
  l.baked = false;
  s.lights = {l};
  finish(s);
  TraceRig rig(s, PathSettings{});
  RayCounts counts;
  EXPECT_LT(max_abs_difference(rig.paths->punctual_direct_sh({0, 0, 0}, counts), RadianceSh{}), 1e-9f);
}

// A probe 1 m above a 2 km square floor of this albedo (front face up: it fills the lower
// hemisphere but for a sliver of 1e-3 rad at the horizon), lit by `lights` suns straight above
// sharing `lux` between them; one bounce, the direct light left out.
ProbeCapture capture_floor_under_suns(float albedo, float lux, int lights) {
  scene::Scene s;
  const auto m = add_material(s, {albedo, albedo, albedo});
  add_quad(s, m, {-1000.0f, 0.0f, -1000.0f}, {0.0f, 0.0f, 2000.0f}, {2000.0f, 0.0f, 0.0f});
  s.lights.assign(static_cast<std::size_t>(lights), directional_down(lux / static_cast<float>(lights)));
  finish(s);
  PathSettings ps;
  ps.max_bounces = 1;
  TraceRig rig(s, ps);
  CaptureSettings cs = small_capture();
  cs.include_direct = false;
  CaptureWorkspace ws;
  return capture_probe(*rig.paths, {0.0f, 1.0f, 0.0f}, cs, 3, ws);
}

TEST(DirectLight, FloorUnderTheSunGivesTheHemisphereClosedForm) {
  constexpr float kAlbedo = 0.6f;
  constexpr float kLux = 10.0f;
  const ProbeCapture c = capture_floor_under_suns(kAlbedo, kLux, 1);
  // Every floor hit gets exactly r E / pi (the light is straight above, unshadowed): no
  // noise; the remaining error is the cubemap quadrature and half rounding, below 1 %.
  const float down = irradiance(c.sh, {0, -1, 0}).x;
  EXPECT_NEAR(down / (kAlbedo * kLux), 1.0f, 0.01f);
  EXPECT_NEAR(irradiance(c.sh, {1, 0, 0}).x / (kAlbedo * kLux * 0.5f), 1.0f, 0.01f);
  EXPECT_NEAR(irradiance(c.sh, {0, 1, 0}).x / (kAlbedo * kLux), 0.0f, 0.01f);
  // Half of the rays hit the floor's front face, none a back face.
  EXPECT_EQ(c.stats.back_hits, 0u);
  EXPECT_EQ(c.stats.hits * 2, c.stats.rays);
}

// 64 suns of E/64 light the floor as one sun of E does: the 192 floor hits queue 12,288 shadow
// rays in one bounce, more than a workspace holds (kShadowBatch), so they are traced in batches.
TEST(DirectLight, ManyLightsTracedInBatchesAddUpToOne) {
  constexpr float kLux = 10.0f;
  const ProbeCapture one = capture_floor_under_suns(0.6f, kLux, 1);
  const ProbeCapture many = capture_floor_under_suns(0.6f, kLux, 64);
  ASSERT_GT(static_cast<std::size_t>(many.stats.hits) * 64, kShadowBatch);
  EXPECT_LT(max_abs_difference(one.sh, many.sh), 1e-4f * kLux);
  EXPECT_NEAR(irradiance(many.sh, {0, -1, 0}).x / (0.6f * kLux), 1.0f, 0.01f);
}

TEST(DirectLight, EmitterSamplingAndBsdfSamplingAgree) {
  // A grey room lit by a small bright panel under its ceiling. Facing down, a probe receives
  // only light that bounced, mostly once off the floor: exactly the light that next-event
  // estimation and BSDF sampling share through the MIS weights.
  scene::Scene s;
  const auto wall = add_material(s, {0.5f, 0.5f, 0.5f});
  const auto lamp = add_material(s, {0.0f, 0.0f, 0.0f}, {20.0f, 20.0f, 20.0f});
  add_box(s, wall, {-1, -1, -1}, {1, 1, 1}, /*inward=*/true);
  add_quad(s, lamp, {-0.25f, 0.95f, -0.25f}, {0.5f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.5f});  // faces down
  finish(s);
  CaptureSettings cs;
  cs.face_size = 16;
  CaptureWorkspace ws;
  float down[2] = {};
  for (int nee = 0; nee < 2; ++nee) {
    PathSettings ps;
    ps.max_bounces = 2;
    ps.sample_emitters = nee == 1;
    cs.samples_per_texel = nee == 1 ? 4 : 144;  // BSDF sampling alone needs far more paths
    TraceRig rig(s, ps);
    const ProbeCapture c = capture_probe(*rig.paths, {0.2f, -0.3f, 0.1f}, cs, 17, ws);
    down[nee] = irradiance(c.sh, {0, -1, 0}).x;
  }
  // Relative standard deviations over 40 (12) seeds: 0.9 % with emitter sampling at 4 paths a
  // texel, 1.6 % without at 144 (12 % without at 4). The difference has a sigma of 1.8 %: 9 %
  // is 5 sigma, while dropping or doubling the MIS-weighted light share moves it by far more.
  EXPECT_NEAR(down[1] / down[0], 1.0f, 0.09f);
}

}  // namespace
}  // namespace probekit::bake
