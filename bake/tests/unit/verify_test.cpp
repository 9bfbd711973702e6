// Verification (verify.h): in an open sky-only scene whose world holds the sky's own SH the world
// error equals the SH floor; a deliberately wrong world and a world that leaks light through a
// wall are caught (and the leak shows as interpolation error, not as SH floor); points inside
// geometry are redrawn; the reference estimator meets closed forms; results do not depend on the
// thread count.
#include "probekit/bake/verify.h"

#include <cmath>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "bake_test_scenes.h"
#include "probekit/bake/rng.h"
#include "probekit/bake/sampling.h"
#include "probekit/bake/traced_scene.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/latlong.h"

namespace probekit::bake {
namespace {

using testing::add_box;
using testing::add_material;
using testing::add_quad;
using testing::finish;

const Vec3 kSun = normalize(Vec3{0.4f, 0.8f, -0.3f});

// A sky with structure L2 cannot hold exactly: a broad bright lobe over a dim gradient.
Sky lobe_sky() {
  io::EnvironmentImage env;
  env.layout = io::EnvironmentLayout::latlong;
  env.image = io::ImageRgb(128, 64);
  for (int j = 0; j < 64; ++j) {
    for (int i = 0; i < 128; ++i) {
      const Vec3 d = latlong_pixel_direction(i, j, 128, 64);
      const float lobe = std::pow(std::max(0.0f, dot(d, kSun)), 8.0f);
      env.image.set(i, j, Vec3{0.2f, 0.3f, 0.5f} * (1.0f + 0.5f * d.y) + Vec3{6.0f, 5.0f, 4.0f} * lobe);
    }
  }
  auto sky = Sky::environment(std::move(env), 1.0f, 0.0f, "lobe sky");
  EXPECT_TRUE(sky.ok());
  return *sky;
}

scene::Scene empty_scene() {
  scene::Scene s;
  finish(s);
  return s;
}

std::unique_ptr<TracedScene> traced(const scene::Scene& s, Sky sky, unsigned bounces = 2) {
  PathSettings ps;
  ps.max_bounces = bounces;
  auto t = TracedScene::create(s, std::move(sky), ps);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().to_string());
  return std::move(t.value());
}

ProbeWorld uniform_world(const OrientedBox& box, const ProbeGridDims& density, const RadianceSh& sh) {
  ProbeWorld w;
  w.global_probe = sh;
  w.volumes.push_back(make_probe_volume(box, density, {0.25f, 0.25f, 0.25f}, sh));
  return w;
}

VerifySettings small_settings() {
  VerifySettings s;
  s.points = 12;
  s.normals = 4;
  s.reference_samples = 1024;
  s.floor_face_size = 8;
  s.floor_samples_per_texel = 4;
  s.seed = 5;
  return s;
}

TEST(Verify, ErrorStatsUseNearestRank) {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  const ErrorStats s = error_stats(v);
  EXPECT_EQ(s.median, 50.0);
  EXPECT_EQ(s.p95, 95.0);
  EXPECT_EQ(s.max, 100.0);
  EXPECT_DOUBLE_EQ(s.mean, 50.5);
  EXPECT_EQ(error_stats({}).max, 0.0);
  EXPECT_EQ(error_stats({3.0}).median, 3.0);
}

TEST(Verify, FibonacciDirectionsAreUnitAndBalanced) {
  const auto dirs = fibonacci_directions(64);
  ASSERT_EQ(dirs.size(), 64u);
  Vec3 sum{};
  for (const Vec3& d : dirs) {
    EXPECT_NEAR(length(d), 1.0f, 1e-5f);
    sum += d;
  }
  EXPECT_LT(length(sum) / 64.0f, 0.01f);  // the mean direction is near zero
}

TEST(Verify, ReferenceIrradianceMeetsClosedForms) {
  // Open scene under a uniform sky L: E = pi L for any normal, with no variance at all.
  {
    const auto s = empty_scene();
    const auto t = traced(s, Sky::uniform({1.0f, 2.0f, 3.0f}));
    PathWorkspace ws;
    RayCounts counts;
    float se = -1.0f;
    const Vec3 e = reference_irradiance(t->paths(), {0, 0, 0}, normalize(Vec3{1, 2, 3}), 64, true, 7, ws, counts, &se);
    EXPECT_NEAR(e.x, kPi, 1e-4f);
    EXPECT_NEAR(e.z, 3.0f * kPi, 1e-4f);
    EXPECT_NEAR(se, 0.0f, 1e-5f);
    EXPECT_EQ(counts.intersect, 64u);
  }
  // A point light of I candela at distance d above a point: E = I cos / d^2, shadowed by a slab.
  {
    scene::Scene s;
    scene::Light light;
    light.type = scene::LightType::point;
    light.intensity = 8.0f;
    light.position = {0.0f, 2.0f, 0.0f};
    s.lights.push_back(light);
    const auto black = add_material(s, {0, 0, 0});
    add_quad(s, black, {1.0f, 1.0f, -1.0f}, {1.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 2.0f});  // x in [1, 2] at y = 1
    finish(s);
    const auto t = traced(s, {});
    RayCounts counts;
    const Vec3 up = punctual_direct_irradiance(t->paths(), {0, 0, 0}, {0, 1, 0}, counts);
    EXPECT_NEAR(up.y, 2.0f, 1e-4f);  // 8 / 2^2
    const Vec3 tilted = punctual_direct_irradiance(t->paths(), {0, 0, 0}, normalize(Vec3{1, 1, 0}), counts);
    EXPECT_NEAR(tilted.y, 2.0f * std::sqrt(0.5f), 1e-4f);
    EXPECT_EQ(punctual_direct_irradiance(t->paths(), {0, 0, 0}, {0, -1, 0}, counts).y, 0.0f);
    // From (3, 0, 0) the light is seen through x = 1.5 at y = 1: behind the quad.
    EXPECT_EQ(punctual_direct_irradiance(t->paths(), {3.0f, 0.0f, 0.0f}, {0, 1, 0}, counts).y, 0.0f);
    EXPECT_GT(punctual_direct_irradiance(t->paths(), {-3.0f, 0.0f, 0.0f}, {0, 1, 0}, counts).y, 0.1f);
  }
}

TEST(Verify, ExactWorldInOpenSkyHasOnlyTheShFloor) {
  const auto s = empty_scene();
  const Sky sky = lobe_sky();
  const auto t = traced(s, sky);
  const ProbeWorld world = uniform_world({{0, 1, 0}, {}, {3, 1, 3}}, {3, 2, 3}, sky.radiance_sh());
  VerifySettings vs = small_settings();
  vs.floor_face_size = 16;  // the floor's cube close to the sky image's own projection
  auto report = verify_world(t->paths(), world, vs);
  ASSERT_TRUE(report.ok()) << report.error().to_string();
  EXPECT_EQ(report->points_used, 12u);
  EXPECT_EQ(report->candidates_rejected, 0u);
  EXPECT_EQ(report->samples.size(), 48u);
  // The sky's lobe is beyond L2: the floor is clearly above zero ...
  EXPECT_GT(report->floor.max, 0.01);
  // ... and the world (the sky's SH everywhere) adds nothing to it: its error is the floor's,
  // up to the floor capture's discretisation (a 8 x 8 x 6 cube of the same sky).
  EXPECT_LT(report->interpolation.max, 0.01);
  EXPECT_NEAR(report->world.median, report->floor.median, 0.01);
  EXPECT_NEAR(report->world.max, report->floor.max, 0.01);
  for (const VerifySample& x : report->samples) {
    EXPECT_NEAR(x.world_error, x.floor_error, 0.01f);
    EXPECT_LE(std::fabs(x.position.x), 3.0f);
    EXPECT_LE(std::fabs(x.position.y - 1.0f), 1.0f);
  }
  // The reference's noise estimate (independent-sample formula; stratification does better).
  EXPECT_GT(report->median_reference_noise, 0.0);
  EXPECT_LT(report->median_reference_noise, 0.05);
  const std::string table = format_verify_table(*report);
  EXPECT_NE(table.find("world lookup vs reference"), std::string::npos);
  const std::string json = verify_report_json(*report);
  EXPECT_NE(json.find("\"interpolation\""), std::string::npos);
  EXPECT_EQ(report->worst.size(), 8u);
  EXPECT_GE(report->samples[report->worst[0]].world_error, report->samples[report->worst[7]].world_error);
}

TEST(Verify, DetectsAWrongWorld) {
  const auto s = empty_scene();
  const Sky sky = lobe_sky();
  const auto t = traced(s, sky);
  // Half the light everywhere: the error is about 50 % while the floor stays small.
  const ProbeWorld world = uniform_world({{0, 1, 0}, {}, {3, 1, 3}}, {2, 2, 2}, sky.radiance_sh() * 0.5f);
  auto report = verify_world(t->paths(), world, small_settings());
  ASSERT_TRUE(report.ok()) << report.error().to_string();
  EXPECT_GT(report->world.median, 0.4);
  EXPECT_LT(report->world.median, 0.6);
  EXPECT_LT(report->floor.median, 0.1);
  EXPECT_GT(report->interpolation.median, 0.4);
  EXPECT_LT(report->world_bias, -0.4);  // too dark
}

// Two closed rooms side by side, split by a wall at x = 0; only the left one has a lamp.
scene::Scene two_rooms() {
  scene::Scene s;
  const auto white = add_material(s, {0.6f, 0.6f, 0.6f});
  const auto lamp = add_material(s, {0.0f, 0.0f, 0.0f}, {5.0f, 5.0f, 5.0f});
  add_box(s, white, {-2.0f, 0.0f, -1.0f}, {0.0f, 2.0f, 1.0f}, /*inward=*/true);
  add_box(s, white, {0.0f, 0.0f, -1.0f}, {2.0f, 2.0f, 1.0f}, /*inward=*/true);
  add_quad(s, lamp, {-1.5f, 1.99f, -0.5f}, {1.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f});  // faces down
  finish(s);
  return s;
}

TEST(Verify, LightLeakingThroughAWallIsInterpolationErrorNotShFloor) {
  const auto s = two_rooms();
  const auto t = traced(s, {}, 1);
  // A coarse volume over both rooms: two probes along x at -1 and +1, captured where they are.
  ProbeWorld world;
  world.volumes.push_back(
      make_probe_volume({{0.0f, 1.0f, 0.0f}, {}, {1.0f, 0.5f, 0.5f}}, {2, 1, 1}, {0.2f, 0.2f, 0.2f}));
  CaptureSettings cs;
  cs.face_size = 8;
  cs.samples_per_texel = 4;
  CaptureWorkspace ws;
  ProbeVolume& v = world.volumes[0];
  for (std::uint32_t i = 0; i < 2; ++i)
    v.probes[i] = capture_probe(t->paths(), v.probe_position(i, 0, 0), cs, 100 + i, ws).sh;
  ASSERT_TRUE(validate_world(world).ok());
  VerifySettings vs = small_settings();
  vs.points = 16;
  vs.reference_samples = 256;
  auto report = verify_world(t->paths(), world, vs);
  ASSERT_TRUE(report.ok()) << report.error().to_string();
  // Points in the dark room near the wall receive the lit room's light from the interpolation.
  double worst_dark = 0.0;
  for (const VerifySample& x : report->samples) {
    if (x.position.x > 0.05f) {
      EXPECT_LT(luminance(x.reference), 1e-4f);  // a closed dark room
      worst_dark = std::max(worst_dark, static_cast<double>(x.interpolation_error));
    }
  }
  EXPECT_GT(worst_dark, 1.0);
  EXPECT_GT(report->interpolation.max, 1.0);
  EXPECT_GT(report->world.p95, 3.0 * report->floor.p95);
}

TEST(Verify, PointsInsideGeometryAreRedrawn) {
  // A solid block (outward faces) fills the middle of an open-sky volume.
  scene::Scene s;
  const auto grey = add_material(s, {0.5f, 0.5f, 0.5f});
  add_box(s, grey, {-1.0f, -1.0f, -1.0f}, {1.0f, 1.0f, 1.0f}, /*inward=*/false);
  finish(s);
  const auto t = traced(s, Sky::uniform({1, 1, 1}), 1);
  const ProbeWorld world =
      uniform_world({{0, 0, 0}, {}, {1.5f, 1.5f, 1.5f}}, {2, 2, 2}, Sky::uniform({1, 1, 1}).radiance_sh());
  VerifySettings vs = small_settings();
  vs.points = 24;
  vs.reference_samples = 64;
  auto report = verify_world(t->paths(), world, vs);
  ASSERT_TRUE(report.ok()) << report.error().to_string();
  // The block is 8 of the volume's 27 cubic metres: about 30 % of the candidates land inside.
  EXPECT_GT(report->candidates_rejected, 2u);
  EXPECT_EQ(report->points_used, 24u);
  for (const VerifySample& x : report->samples) {
    const Vec3 a{std::fabs(x.position.x), std::fabs(x.position.y), std::fabs(x.position.z)};
    EXPECT_FALSE(a.x < 0.99f && a.y < 0.99f && a.z < 0.99f) << "point inside the block";
  }
}

TEST(Verify, PointsOutsideTheWorldAreRedrawnOnRequest) {
  // One small floor tile in open sky, in a volume ten times wider: most of the volume is far
  // from every surface (beyond the default reach of four cell diagonals, 1.4 m here).
  scene::Scene s;
  const auto grey = add_material(s, {0.5f, 0.5f, 0.5f});
  add_quad(s, grey, {-0.25f, 0.0f, 0.25f}, {0.5f, 0.0f, 0.0f}, {0.0f, 0.0f, -0.5f});  // faces +Y
  finish(s);
  const auto t = traced(s, Sky::uniform({1, 1, 1}), 1);
  const ProbeWorld world =
      uniform_world({{0, 0.5f, 0}, {}, {5.0f, 0.5f, 5.0f}}, {21, 2, 21}, Sky::uniform({1, 1, 1}).radiance_sh());
  VerifySettings vs = small_settings();
  vs.reference_samples = 16;
  vs.max_attempts = 1000;
  auto all = verify_world(t->paths(), world, vs);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->candidates_rejected, 0u);
  vs.reject_outside_world = true;
  auto near = verify_world(t->paths(), world, vs);
  ASSERT_TRUE(near.ok()) << near.error().to_string();
  EXPECT_GT(near->candidates_rejected, 10u);
  const float reach = volume_reach(world.volumes[0], ValiditySettings{});
  for (const VerifySample& x : near->samples) EXPECT_LT(length(x.position), reach + 0.5f);
}

TEST(Verify, SameReportWithOneOrTwoThreads) {
  const auto s = empty_scene();
  const Sky sky = lobe_sky();
  const auto t = traced(s, sky);
  const ProbeWorld world = uniform_world({{0, 1, 0}, {}, {3, 1, 3}}, {2, 2, 2}, sky.radiance_sh());
  VerifySettings vs = small_settings();
  vs.reference_samples = 64;
  std::vector<float> one, two;
  for (const int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    auto report = verify_world(t->paths(), world, vs);
    ASSERT_TRUE(report.ok());
    auto& out = threads == 1 ? one : two;
    for (const VerifySample& x : report->samples) {
      out.insert(out.end(), {x.position.x, x.normal.y, x.reference.x, x.world.y, x.floor.z, x.world_error});
    }
  }
  EXPECT_EQ(one, two);
}

TEST(Verify, RegionAndHeightBandLimitWherePointsGo) {
  // A floor facing up at y = 0 under an open sky; the volume reaches from the floor to 2 m.
  scene::Scene s;
  const auto grey = add_material(s, {0.5f, 0.5f, 0.5f});
  add_quad(s, grey, {-5.0f, 0.0f, 5.0f}, {10.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -10.0f});
  finish(s);
  const auto t = traced(s, Sky::uniform({1, 1, 1}), 1);
  const ProbeWorld world = uniform_world({{0, 1, 0}, {}, {3, 1, 3}}, {2, 2, 2}, Sky::uniform({1, 1, 1}).radiance_sh());
  VerifySettings vs = small_settings();
  vs.reference_samples = 16;
  vs.floor_face_size = 2;
  vs.floor_samples_per_texel = 1;
  vs.region = Aabb{{1.0f, -1.0f, -5.0f}, {9.0f, 9.0f, 0.0f}};  // the +x, -z quarter of the volume
  vs.height_band = std::array<float, 2>{0.25f, 0.5f};
  auto report = verify_world(t->paths(), world, vs);
  ASSERT_TRUE(report.ok()) << report.error().to_string();
  EXPECT_EQ(report->points_used, 12u);
  EXPECT_GT(report->candidates_outside, 0u);  // most of the region's height is outside the band
  for (const VerifySample& x : report->samples) {
    EXPECT_GE(x.position.x, 1.0f);
    EXPECT_LE(x.position.x, 3.0f);
    EXPECT_LE(x.position.z, 0.0f);
    EXPECT_GE(x.position.y, 0.25f - 1e-4f);
    EXPECT_LE(x.position.y, 0.5f + 1e-4f);
  }
  EXPECT_NE(format_verify_table(*report).find("above the surface below"), std::string::npos);
  // A region beside every volume, or a band no point reaches, is said so.
  vs.region = Aabb{{10.0f, 0.0f, 10.0f}, {11.0f, 1.0f, 11.0f}};
  auto missed = verify_world(t->paths(), world, vs);
  ASSERT_FALSE(missed.ok());
  EXPECT_NE(missed.error().message.find("meets no volume"), std::string::npos);
  vs.region.reset();
  vs.height_band = std::array<float, 2>{5.0f, 6.0f};
  vs.max_attempts = 8;
  auto above = verify_world(t->paths(), world, vs);
  ASSERT_FALSE(above.ok());
  EXPECT_NE(above.error().message.find("height band"), std::string::npos);
  vs.height_band = std::array<float, 2>{2.0f, 1.0f};
  EXPECT_FALSE(validate_verify_settings(vs).ok());
}

TEST(Verify, VolumeKindsDropATrailingNumber) {
  EXPECT_EQ(volume_kind("road 3"), "road");
  EXPECT_EQ(volume_kind("overpass ramp 0"), "overpass ramp");
  EXPECT_EQ(volume_kind("tunnel_12"), "tunnel");
  EXPECT_EQ(volume_kind("paddock sheet"), "paddock sheet");
  EXPECT_EQ(volume_kind("probes"), "probes");
  EXPECT_EQ(volume_kind(""), "volume");
  EXPECT_EQ(volume_kind("7"), "volume");
}

TEST(Verify, ReportsLeaksPerKindAndWhatLitTheWorstPoints) {
  const auto s = empty_scene();
  const Sky sky = lobe_sky();
  const auto t = traced(s, sky);
  // Half the light in the "road" volumes (a wrong world: far worse than the floor), the sky's own
  // SH in the "tunnel" one (the floor's error only).
  ProbeWorld world;
  world.global_probe = sky.radiance_sh();
  world.volumes.push_back(
      make_probe_volume({{-4, 1, 0}, {}, {1, 1, 1}}, {2, 2, 2}, {0.25f, 0.25f, 0.25f}, sky.radiance_sh() * 0.5f));
  world.volumes.push_back(
      make_probe_volume({{0, 1, 0}, {}, {1, 1, 1}}, {2, 2, 2}, {0.25f, 0.25f, 0.25f}, sky.radiance_sh() * 0.5f));
  world.volumes.push_back(
      make_probe_volume({{4, 1, 0}, {}, {1, 1, 1}}, {2, 2, 2}, {0.25f, 0.25f, 0.25f}, sky.radiance_sh()));
  world.volumes[0].name = "road 0";
  world.volumes[1].name = "road 1";
  world.volumes[2].name = "tunnel 0";
  VerifySettings vs = small_settings();
  vs.points = 24;
  vs.reference_samples = 256;
  vs.floor_face_size = 16;
  auto report = verify_world(t->paths(), world, vs);
  ASSERT_TRUE(report.ok()) << report.error().to_string();
  ASSERT_EQ(report->kinds.size(), 2u);
  const VerifyGroup& road = report->kinds[0];
  const VerifyGroup& tunnel = report->kinds[1];
  EXPECT_EQ(road.kind, "road");
  EXPECT_EQ(road.volumes, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(tunnel.kind, "tunnel");
  EXPECT_EQ(road.points + tunnel.points, report->points_used);
  ASSERT_GT(road.points, 0u);
  ASSERT_GT(tunnel.points, 0u);
  EXPECT_GT(road.world.median, 0.3);
  EXPECT_GT(road.leak_share, 0.6);  // all but points in the fade bands, where the sky's global probe mixes in
  EXPECT_LT(tunnel.leak_share, road.leak_share);
  EXPECT_LT(tunnel.world.median, road.world.median);
  EXPECT_GT(report->leak_share, 0.5 * road.leak_share * road.points / report->points_used);
  EXPECT_LE(report->leak_share, 1.0);
  // The worst points are in the roads, lit by their own volume (and the global probe in the fade).
  ASSERT_EQ(report->worst_lit_by.size(), report->worst.size());
  for (std::size_t k = 0; k < report->worst.size(); ++k) {
    const VerifyLitBy& l = report->worst_lit_by[k];
    float total = l.global;
    for (const VerifyLitBy::Share& v : l.volumes) total += v.effective;
    EXPECT_NEAR(total, 1.0f, 1e-3f);
    ASSERT_FALSE(l.volumes.empty());
    EXPECT_EQ(l.volumes[0].volume, report->samples[report->worst[k]].volume);
  }
  const std::string table = format_verify_table(*report);
  EXPECT_NE(table.find("per volume kind"), std::string::npos);
  EXPECT_NE(table.find("lit by volume"), std::string::npos);
  EXPECT_NE(table.find("leaks (world error above 3x"), std::string::npos);
  const std::string json = verify_report_json(*report);
  EXPECT_NE(json.find("\"leak_share\""), std::string::npos);
  EXPECT_NE(json.find("\"lit_by\""), std::string::npos);
  EXPECT_NE(json.find("\"kind\": \"tunnel\""), std::string::npos);
}

TEST(Verify, BadInputIsAnError) {
  const auto s = empty_scene();
  const auto t = traced(s, Sky::uniform({1, 1, 1}));
  VerifySettings vs = small_settings();
  vs.points = 0;
  EXPECT_FALSE(verify_world(t->paths(), uniform_world({}, {1, 1, 1}, {}), vs).ok());
  vs = small_settings();
  vs.normals = 1000;
  EXPECT_FALSE(validate_verify_settings(vs).ok());
  ProbeWorld empty;
  auto e = verify_world(t->paths(), empty, small_settings());
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("no volumes"), std::string::npos);
  ProbeWorld broken = uniform_world({}, {2, 2, 2}, {});
  broken.volumes[0].probes.pop_back();
  EXPECT_FALSE(verify_world(t->paths(), broken, small_settings()).ok());
}

}  // namespace
}  // namespace probekit::bake
