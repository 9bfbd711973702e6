// Punctual-light units and falloffs (KHR_lights_punctual), and the emissive-triangle
// distribution used for next-event estimation.
#include <cmath>

#include <gtest/gtest.h>

#include "bake_test_scenes.h"
#include "probekit/bake/lights.h"
#include "probekit/bake/rng.h"

namespace probekit::bake {
namespace {

scene::Light light(scene::LightType type, float intensity) {
  scene::Light l;
  l.type = type;
  l.intensity = intensity;
  l.color = {1.0f, 0.5f, 0.25f};
  l.position = {0.0f, 2.0f, 0.0f};
  l.direction = {0.0f, -1.0f, 0.0f};
  return l;
}

TEST(PunctualLight, DirectionalIsIlluminanceFromWhereItShinesFrom) {
  const PunctualLight l = make_punctual_light(light(scene::LightType::directional, 3.0f));
  LightIncidence inc;
  ASSERT_TRUE(punctual_incidence(l, {5.0f, -7.0f, 1.0f}, inc));
  EXPECT_FLOAT_EQ(inc.direction.y, 1.0f);  // the light shines down: it is up
  EXPECT_TRUE(std::isinf(inc.distance));
  EXPECT_FLOAT_EQ(inc.irradiance.x, 3.0f);
  EXPECT_FLOAT_EQ(inc.irradiance.y, 1.5f);
  EXPECT_FLOAT_EQ(inc.irradiance.z, 0.75f);
}

TEST(PunctualLight, PointFollowsTheInverseSquareLaw) {
  const PunctualLight l = make_punctual_light(light(scene::LightType::point, 100.0f));
  for (const float d : {0.5f, 1.0f, 2.0f, 10.0f}) {
    LightIncidence inc;
    ASSERT_TRUE(punctual_incidence(l, {d, 2.0f, 0.0f}, inc));
    EXPECT_FLOAT_EQ(inc.distance, d);
    EXPECT_FLOAT_EQ(inc.direction.x, -1.0f);
    EXPECT_NEAR(inc.irradiance.x, 100.0f / (d * d), 1e-4f * 100.0f / (d * d));
  }
}

TEST(PunctualLight, RangeUsesTheGltfWindow) {
  scene::Light s = light(scene::LightType::point, 100.0f);
  s.range = 4.0f;
  const PunctualLight l = make_punctual_light(s);
  for (const float d : {1.0f, 2.0f, 3.0f, 3.9f}) {
    LightIncidence inc;
    ASSERT_TRUE(punctual_incidence(l, {d, 2.0f, 0.0f}, inc));
    const float r = d / 4.0f;
    EXPECT_NEAR(inc.irradiance.x, 100.0f / (d * d) * (1.0f - r * r * r * r), 1e-3f);
  }
  LightIncidence inc;
  EXPECT_FALSE(punctual_incidence(l, {4.0f, 2.0f, 0.0f}, inc));
  EXPECT_FALSE(punctual_incidence(l, {9.0f, 2.0f, 0.0f}, inc));
}

TEST(PunctualLight, SpotConeFollowsTheReferenceCurve) {
  scene::Light s = light(scene::LightType::spot, 50.0f);
  s.inner_cone_angle = 0.2f;
  s.outer_cone_angle = 0.6f;
  const PunctualLight l = make_punctual_light(s);
  // On the axis, one metre below: full intensity.
  LightIncidence inc;
  ASSERT_TRUE(punctual_incidence(l, {0.0f, 1.0f, 0.0f}, inc));
  EXPECT_NEAR(inc.irradiance.x, 50.0f, 1e-3f);
  // Between the cones: ((cos a - cos outer) / (cos inner - cos outer))^2.
  const float a = 0.4f;
  const Vec3 p{std::sin(a), 2.0f - std::cos(a), 0.0f};  // one metre from the light at angle a
  ASSERT_TRUE(punctual_incidence(l, p, inc));
  const float t = (std::cos(a) - std::cos(0.6f)) / (std::cos(0.2f) - std::cos(0.6f));
  EXPECT_NEAR(inc.irradiance.x, 50.0f * t * t, 1e-3f);
  // Inside the inner cone: full; outside the outer cone: nothing.
  EXPECT_FLOAT_EQ(spot_cone_attenuation(l, std::cos(0.1f)), 1.0f);
  EXPECT_FLOAT_EQ(spot_cone_attenuation(l, std::cos(0.7f)), 0.0f);
  EXPECT_FALSE(punctual_incidence(l, {2.0f, 1.9f, 0.0f}, inc));
}

TEST(LightSet, LeavesRealtimeLightsOutAndAddsTheSun) {
  scene::Scene s;
  const auto m = testing::add_material(s, {0.5f, 0.5f, 0.5f});
  testing::add_quad(s, m, {-1, 0, -1}, {0, 0, 2}, {2, 0, 0});
  scene::Light baked = light(scene::LightType::point, 10.0f);
  scene::Light realtime = baked;
  realtime.baked = false;
  s.lights = {baked, realtime};
  testing::finish(s);
  auto tracer = Tracer::create(s);
  ASSERT_TRUE(tracer.ok());
  PunctualLight sun;
  sun.type = scene::LightType::directional;
  sun.intensity = {1, 1, 1};
  sun.to_light = {0, 1, 0};
  sun.from_sky = true;
  const PunctualLight extras[] = {sun};
  const LightSet set(**tracer, extras);
  ASSERT_EQ(set.punctual().size(), 2u);
  EXPECT_EQ(set.realtime_lights_skipped(), 1u);
  EXPECT_FALSE(set.punctual()[0].from_sky);
  EXPECT_TRUE(set.punctual()[1].from_sky);
  EXPECT_FALSE(set.has_emitters());
}

TEST(LightSet, EmitterSamplesFollowAreaTimesPower) {
  scene::Scene s;
  const auto dim = testing::add_material(s, {0, 0, 0}, {1, 1, 1});
  const auto bright = testing::add_material(s, {0, 0, 0}, {3, 3, 3});
  const auto plain = testing::add_material(s, {0.5f, 0.5f, 0.5f});
  testing::add_quad(s, dim, {0, 0, 0}, {1, 0, 0}, {0, 0, 1});     // area 1, power 1
  testing::add_quad(s, bright, {2, 0, 0}, {1, 0, 0}, {0, 0, 2});  // area 2, power 3
  testing::add_quad(s, plain, {5, 0, 0}, {1, 0, 0}, {0, 0, 1});
  testing::finish(s);
  auto tracer = Tracer::create(s);
  ASSERT_TRUE(tracer.ok());
  const LightSet set(**tracer);
  ASSERT_TRUE(set.has_emitters());
  EXPECT_EQ(set.emitter_count(), 4u);
  // Densities: the total weight is 1 + 6 = 7, spread uniformly over each emitter's area.
  EXPECT_NEAR(set.emitter_pdf_area(0, 0), 1.0f / 7.0f, 1e-6f);
  EXPECT_NEAR(set.emitter_pdf_area(1, 1), 3.0f / 7.0f, 1e-6f);
  EXPECT_EQ(set.emitter_pdf_area(2, 0), 0.0f);
  Rng r(hash_key({3}));
  int on_bright = 0;
  constexpr int kN = 70000;
  for (int i = 0; i < kN; ++i) {
    const EmitterSample e = set.sample_emitter(r.next_float(), r.next_float(), r.next_float());
    ASSERT_NE(e.mesh, 2u);
    EXPECT_NEAR(e.pdf_area, set.emitter_pdf_area(e.mesh, e.triangle), 1e-6f);
    if (e.mesh == 1) {
      ++on_bright;
      EXPECT_NEAR(e.emission.x, 3.0f, 1e-5f);
      EXPECT_GE(e.position.x, 2.0f - 1e-5f);
      EXPECT_LE(e.position.x, 3.0f + 1e-5f);
    }
  }
  // P(bright) = 6/7: binomial sigma over 70000 draws is 93.
  EXPECT_NEAR(on_bright, kN * 6 / 7, 465);
}

}  // namespace
}  // namespace probekit::bake
