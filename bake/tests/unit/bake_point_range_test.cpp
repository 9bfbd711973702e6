// Points far from the origin: the tracer refuses rays Embree would abort on (recording an Error
// instead), and every library entry that takes a capture point, a sphere centre or a camera
// checks it against the world limit before tracing.
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "bake_test_scenes.h"
#include "probekit/bake/bake.h"
#include "probekit/bake/env_map.h"
#include "probekit/bake/preview.h"
#include "probekit/bake/publish.h"
#include "probekit/bake/rng.h"
#include "probekit/bake/traced_scene.h"
#include "probekit/bake/tracer.h"
#include "probekit/scene/volume_description.h"
#include "probekit/testing/shared_data.h"

namespace probekit::bake {
namespace {

namespace fs = std::filesystem;
using testing::add_material;
using testing::add_quad;
using testing::finish;

constexpr Vec3 kFar{1.0e19f, 0.0f, 0.0f};  // Embree asserts on origins this far out

scene::Scene one_quad() {
  scene::Scene s;
  const auto m = add_material(s, {0.5f, 0.5f, 0.5f});
  add_quad(s, m, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  finish(s);
  return s;
}

std::unique_ptr<TracedScene> traced(const scene::Scene& s) {
  auto t = TracedScene::create(s, Sky::uniform({1, 1, 1}), PathSettings{});
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().to_string());
  return std::move(t.value());
}

TEST(RayRange, AcceptsWhatEmbreeTakesAndNothingElse) {
  RTCRay r{};
  set_ray(r, {1, 2, 3}, {0, 0, 1}, kInfinity);
  EXPECT_TRUE(ray_in_range(r));
  set_ray(r, {kMaxRayComponent, -kMaxRayComponent, 0}, {0, 0, 1}, kInfinity);
  EXPECT_TRUE(ray_in_range(r));
  for (const Vec3& bad : {kFar, Vec3{0, std::nanf(""), 0}, Vec3{0, 0, -kInfinity}}) {
    set_ray(r, bad, {0, 0, 1}, kInfinity);
    EXPECT_FALSE(ray_in_range(r)) << bad.x << " " << bad.y << " " << bad.z;
    set_ray(r, {0, 0, 0}, bad, kInfinity);
    EXPECT_FALSE(ray_in_range(r));
  }
  set_ray(r, {0, 0, 0}, {0, 0, 1}, std::nanf(""));
  EXPECT_FALSE(ray_in_range(r));
  set_ray(r, {0, 0, 0}, {0, 0, 1}, 1.0f);
  r.tnear = -1.0f;
  EXPECT_FALSE(ray_in_range(r));
}

TEST(RayRange, TheTracerRefusesAFarRayWithAnErrorInsteadOfAborting) {
  const scene::Scene s = one_quad();
  auto tracer = Tracer::create(s);
  ASSERT_TRUE(tracer.ok());
  const Tracer& t = **tracer;
  Ray far;
  far.origin = kFar;
  far.direction = {0, 0, -1};
  EXPECT_FALSE(t.intersect(far).valid());
  EXPECT_FALSE(t.occluded(far));
  const auto error = t.first_error();
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->kind, ErrorKind::invalid_argument);
  EXPECT_EQ(error->element, "ray");
}

TEST(RayRange, BatchesTraceTheirGoodRaysAndSkipTheRefusedOnes) {
  const scene::Scene s = one_quad();
  auto tracer = Tracer::create(s);
  ASSERT_TRUE(tracer.ok());
  const Tracer& t = **tracer;
  for (const RayCoherence coherence : {RayCoherence::coherent, RayCoherence::incoherent}) {
    std::vector<RTCRayHit> hits(3);
    set_ray_hit(hits[0], {0.5f, 0.5f, 1.0f}, {0, 0, -1});
    set_ray_hit(hits[1], kFar, {0, 0, -1});
    set_ray_hit(hits[2], {0.25f, 0.25f, 2.0f}, {0, 0, -1});
    t.intersect(std::span<RTCRayHit>(hits), coherence);
    EXPECT_EQ(hits[0].hit.geomID, 0u);
    EXPECT_EQ(hits[1].hit.geomID, RTC_INVALID_GEOMETRY_ID);
    EXPECT_EQ(hits[2].hit.geomID, 0u);
    EXPECT_NEAR(hits[2].ray.tfar, 2.0f, 1e-5f);

    std::vector<RTCRay> shadows(2);
    set_ray(shadows[0], {0.5f, 0.5f, 1.0f}, {0, 0, -1}, 5.0f);
    set_ray(shadows[1], {0, std::nanf(""), 0}, {0, 0, -1}, 5.0f);
    t.occluded(std::span<RTCRay>(shadows), coherence);
    EXPECT_EQ(shadows[0].tfar, -kInfinity);
    EXPECT_EQ(shadows[1].tfar, 5.0f);  // not traced: left as given
  }
  ASSERT_TRUE(t.first_error().has_value());
  EXPECT_EQ(t.first_error()->kind, ErrorKind::invalid_argument);
}

TEST(RayRange, ACaptureAtAFarPointIsRefused) {
  const scene::Scene s = one_quad();
  const auto t = traced(s);
  probekit::testing::ScratchDir dir("probekit-point-range");
  RayCounts counts;
  EnvMapSettings settings;
  settings.face_size = 4;
  settings.samples_per_texel = 1;
  // The entry point checks the point first.
  auto checked = bake_environment_map(t->paths(), kFar, settings, 1, dir / "far.exr", counts);
  ASSERT_FALSE(checked.ok());
  EXPECT_EQ(checked.error().kind, ErrorKind::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "far.exr"));
  EXPECT_FALSE(t->tracer().first_error().has_value());  // nothing was traced
  // A direct capture (no check of its own) ends, and the tracer holds the error.
  capture_radiance_cube(t->paths(), kFar, 2, 1, hash_key({7}), counts);
  ASSERT_TRUE(t->tracer().first_error().has_value());
  EXPECT_EQ(t->tracer().first_error()->kind, ErrorKind::invalid_argument);
}

TEST(PointRange, SettingsRefusePointsBeyondTheWorldLimit) {
  EXPECT_TRUE(scene::within_world_limit({kMaxWorldCoordinate, -kMaxWorldCoordinate, 0}));
  EXPECT_FALSE(scene::within_world_limit({2.0e6f, 0, 0}));
  EXPECT_FALSE(scene::within_world_limit({0, std::nanf(""), 0}));

  BakeSettings bake;
  bake.global.source = GlobalProbeSource::point;
  bake.global.point = {0, 2.0e6f, 0};
  const Status b = validate_bake_settings(bake);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().kind, ErrorKind::invalid_argument);

  PreviewSettings preview;
  preview.sphere_centres = {{0, 0, 0}, kFar};
  EXPECT_FALSE(validate_preview_settings(preview).ok());
}

TEST(PointRange, EnvironmentMapPlansRefuseFarCapturePoints) {
  scene::VolumeDescription v = testing::single_probe_volume({0, 0, 0});
  v.environment_map = true;
  v.environment_capture_point = kFar;  // built by hand: no parser saw it
  EnvMapBakeSettings settings;
  settings.global = GlobalEnvMapSource::none;
  auto plan = plan_environment_maps(std::span(&v, 1), "w.probes", settings, 0);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.error().element, "probe");
  v.environment_capture_point = {0, 0, 0};
  settings.global = GlobalEnvMapSource::point;
  settings.global_point = {0, 0, -3.0e6f};
  plan = plan_environment_maps(std::span(&v, 1), "w.probes", settings, 0);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.error().element, "global environment map");
  EXPECT_EQ(plan.error().kind, ErrorKind::invalid_argument);
}

TEST(PointRange, AFarCapturePointLeavesNoStagingFolder) {
  const scene::Scene s = one_quad();
  const auto t = traced(s);
  probekit::testing::ScratchDir dir("probekit-point-range");
  std::vector<scene::VolumeDescription> volumes = {testing::single_probe_volume({0.5f, 0.5f, 0.5f})};
  volumes[0].environment_map = true;
  volumes[0].environment_capture_point = kFar;
  ProbeWorld world;
  world.volumes.push_back(scene::to_probe_volume(volumes[0]));
  EnvMapBakeSettings settings;
  settings.map.face_size = 4;
  settings.map.samples_per_texel = 1;
  {
    Publication publication("w");
    auto maps = publication.capture_environment_maps(t->paths(), volumes, world, dir / "w.probes", settings);
    ASSERT_FALSE(maps.ok());
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(PointRange, APreviewCameraBeyondTheWorldLimitIsRefused) {
  const scene::Scene s = one_quad();
  const auto t = traced(s);
  ProbeWorld world;
  world.volumes.push_back(scene::to_probe_volume(testing::single_probe_volume({0.5f, 0.5f, 0.5f})));
  PreviewSettings settings;
  settings.width = 64;
  settings.height = 16;
  settings.spheres = 0;
  PreviewCamera camera = camera_look_at(kFar, {0, 0, 0}, 45.0f);
  auto r = render_preview(t->paths(), world, camera, settings);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().element, "camera");
}

}  // namespace
}  // namespace probekit::bake
