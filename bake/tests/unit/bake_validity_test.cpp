// Invalid probes: classification, relocation candidates, neighbour fill, and the whole repair
// inside bake() on a room with a solid block in it.
#include <cmath>

#include <gtest/gtest.h>

#include "bake_test_scenes.h"
#include "probekit/bake/bake.h"
#include "probekit/bake/validity.h"

namespace probekit::bake {
namespace {

using testing::add_box;
using testing::add_material;
using testing::add_quad;
using testing::finish;

TEST(Validity, ClassifiesByBackFaceShareAndReach) {
  CaptureStats s;
  s.rays = 100;
  s.hits = 100;
  s.back_hits = 25;
  s.front_hits_in_reach = 75;
  EXPECT_EQ(classify_probe(s, 0.25f), InvalidReason::none);  // at the threshold: still valid
  s.back_hits = 26;
  EXPECT_EQ(classify_probe(s, 0.25f), InvalidReason::inside_geometry);
  s.back_hits = 0;
  s.front_hits_in_reach = 0;
  EXPECT_EQ(classify_probe(s, 0.25f), InvalidReason::outside_world);
  s.front_hits_in_reach = 1;
  EXPECT_EQ(classify_probe(s, 0.25f), InvalidReason::none);
  EXPECT_EQ(classify_probe(CaptureStats{}, 0.25f), InvalidReason::outside_world);
}

TEST(Validity, CellSpacingAndReach) {
  ProbeVolume v = make_probe_volume({{0, 0, 0}, {}, {2.0f, 1.0f, 3.0f}}, {5, 1, 4}, {0.5f, 0.5f, 0.5f});
  const Vec3 s = cell_spacing(v);
  EXPECT_FLOAT_EQ(s.x, 1.0f);  // 4 m over 4 gaps
  EXPECT_FLOAT_EQ(s.y, 2.0f);  // one slice: the whole edge
  EXPECT_FLOAT_EQ(s.z, 2.0f);  // 6 m over 3 gaps
  ValiditySettings vs;
  EXPECT_FLOAT_EQ(volume_reach(v, vs), kDefaultReachCells * 3.0f);
  vs.reach = 7.5f;
  EXPECT_FLOAT_EQ(volume_reach(v, vs), 7.5f);
}

TEST(Validity, RelocationCandidatesStayWithinTheCellBound) {
  OrientedBox box;
  box.rotation = quat_from_axis_angle(normalize(Vec3{1, 2, 3}), 0.7f);
  box.half_extents = {2, 2, 2};
  const Vec3 spacing{1.0f, 0.5f, 2.0f};
  CaptureStats s;
  s.nearest_back = 3.0f;  // far: the step through it is clamped
  s.nearest_back_direction = normalize(Vec3{1, -1, 0.5f});
  s.nearest_front = 0.1f;
  s.nearest_front_direction = normalize(Vec3{0, 1, 0});
  const auto candidates = relocation_candidates(s, box, spacing, 0.45f);
  ASSERT_EQ(candidates.size(), 1u + 2u + 52u);
  const Mat3 to_local = transpose(to_mat3(box.rotation));
  for (const Vec3& c : candidates) {
    const Vec3 l = to_local * c;
    EXPECT_LE(std::fabs(l.x), 0.45f * spacing.x + 1e-5f);
    EXPECT_LE(std::fabs(l.y), 0.45f * spacing.y + 1e-5f);
    EXPECT_LE(std::fabs(l.z), 0.45f * spacing.z + 1e-5f);
    EXPECT_GT(length(c), 0.0f);
  }
  // The first candidate goes the way of the nearest back face.
  EXPECT_GT(dot(normalize(candidates[0]), s.nearest_back_direction), 0.99f);
  EXPECT_TRUE(relocation_candidates(s, box, spacing, 0.0f).empty());
}

// A road deck over the ground: two single-sided quads facing up, at y = 0 and y = 1. A probe
// between them sees the deck's underside above it (back faces) and the ground below.
scene::Scene deck_over_ground() {
  scene::Scene s;
  const auto m = add_material(s, {0.5f, 0.5f, 0.5f});
  add_quad(s, m, {-20.0f, 0.0f, -20.0f}, {0.0f, 0.0f, 40.0f}, {40.0f, 0.0f, 0.0f});
  add_quad(s, m, {-20.0f, 1.0f, -20.0f}, {0.0f, 0.0f, 40.0f}, {40.0f, 0.0f, 0.0f});
  finish(s);
  return s;
}

TEST(Validity, RelocationPlanKeepsOnlyCandidatesThatLeaveTheSolid) {
  const scene::Scene s = deck_over_ground();
  auto tracer = Tracer::create(s);
  ASSERT_TRUE(tracer.ok());
  const Tracer& t = **tracer;
  const OrientedBox box{{0, 0, 0}, {}, {10, 10, 10}};
  const Vec3 p{0.0f, 0.4f, 0.0f};
  RayCounts rays;
  const CaptureStats stats = survey_probe(t, p, 8, 100.0f, 7, rays);
  ASSERT_EQ(classify_probe(stats, kDefaultBackFaceThreshold), InvalidReason::inside_geometry);
  ValiditySettings settings;

  // A 2 m cell: 45 % reaches 0.9 m up, through the deck at 0.6 m.
  const Vec3 tall{4.0f, 2.0f, 4.0f};
  RayCounts plan_rays;
  const std::vector<Vec3> plan =
      plan_relocation(t, p, stats, InvalidReason::inside_geometry, box, tall, settings, plan_rays);
  const std::vector<Vec3> all = relocation_candidates(stats, box, tall, settings.max_relocation);
  EXPECT_GE(plan_rays.intersect, all.size());  // a few rays per candidate
  EXPECT_LE(plan_rays.intersect, 4 * all.size());
  ASSERT_FALSE(plan.empty());
  EXPECT_LE(plan.size(), kMaxRelocationSurveys);
  for (const Vec3& c : plan) EXPECT_GT(p.y + c.y, 1.0f) << "a kept candidate passes through the deck";
  // Nothing that was dropped would have been valid: every candidate left out stays under the
  // deck or goes under the ground.
  for (const Vec3& c : all) {
    if (p.y + c.y > 1.0f) continue;
    const CaptureStats cs = survey_probe(t, p + c, 8, 100.0f, 9, rays);
    EXPECT_NE(classify_probe(cs, kDefaultBackFaceThreshold), InvalidReason::none);
  }
  // The first kept candidate is valid.
  EXPECT_EQ(classify_probe(survey_probe(t, p + plan[0], 8, 100.0f, 9, rays), kDefaultBackFaceThreshold),
            InvalidReason::none);

  // A 1 m cell: 45 % reaches 0.45 m, short of the deck. No candidate can leave: no survey.
  const Vec3 short_cell{4.0f, 1.0f, 4.0f};
  EXPECT_TRUE(
      plan_relocation(t, p, stats, InvalidReason::inside_geometry, box, short_cell, settings, plan_rays).empty());
  for (const Vec3& c : relocation_candidates(stats, box, short_cell, settings.max_relocation)) {
    const CaptureStats cs = survey_probe(t, p + c, 8, 100.0f, 9, rays);
    EXPECT_NE(classify_probe(cs, kDefaultBackFaceThreshold), InvalidReason::none);
  }

  // Near the deck's edge, moving sideways out from under it is the way out: those candidates
  // are kept, the ones that stay under the deck are not.
  const Vec3 edge{18.6f, 0.4f, 0.0f};
  const CaptureStats edge_stats = survey_probe(t, edge, 8, 100.0f, 7, rays);
  ASSERT_EQ(classify_probe(edge_stats, kDefaultBackFaceThreshold), InvalidReason::inside_geometry);
  ASSERT_GE(edge_stats.back_face_ratio(), kParallaxShare * kDefaultBackFaceThreshold);
  const std::vector<Vec3> edge_plan =
      plan_relocation(t, edge, edge_stats, InvalidReason::inside_geometry, box, short_cell, settings, plan_rays);
  ASSERT_FALSE(edge_plan.empty());
  for (const Vec3& c : edge_plan) EXPECT_GT(edge.x + c.x, 20.0f);

  // A probe that sees back faces only a little above the threshold may still be saved by
  // moving inside its pocket: then the open candidates are kept (after the crossing ones),
  // but never those that go under the ground.
  CaptureStats slanted = stats;
  slanted.back_hits = static_cast<std::uint32_t>(0.3f * static_cast<float>(slanted.rays));
  const std::vector<Vec3> open =
      plan_relocation(t, p, slanted, InvalidReason::inside_geometry, box, short_cell, settings, plan_rays);
  EXPECT_FALSE(open.empty());
  for (const Vec3& c : open) EXPECT_GE(p.y + c.y, 0.0f);

  // Outside the world: the candidates as they are, capped.
  const std::vector<Vec3> outside =
      plan_relocation(t, p, stats, InvalidReason::outside_world, box, tall, settings, plan_rays);
  EXPECT_EQ(outside.size(), std::min(all.size(), kMaxRelocationSurveys));
  for (std::size_t i = 0; i < outside.size(); ++i) EXPECT_EQ(outside[i], all[i]);
}

TEST(Validity, FillSpreadsRingByRingWithInverseSquareWeights) {
  ProbeVolume v = make_probe_volume({{0, 0, 0}, {}, {2.0f, 1.0f, 0.5f}}, {5, 1, 1}, {0.5f, 0.5f, 0.5f});
  // Probes 0 and 1 valid with c0 = 1 and 3; 2, 3 and 4 invalid.
  for (auto& p : v.probes) p = {};
  v.probes[0].ch[0][0] = 1.0f;
  v.probes[1].ch[0][0] = 3.0f;
  const std::uint8_t usable[5] = {1, 1, 0, 0, 0};
  std::size_t unfilled = 99;
  const std::size_t filled = fill_invalid_probes(v, v.probes, usable, RadianceSh{}, &unfilled);
  EXPECT_EQ(filled, 3u);
  EXPECT_EQ(unfilled, 0u);
  // Ring 1: probe 2 sees only probe 1; ring 2: probe 3 sees probe 2; and so on.
  EXPECT_FLOAT_EQ(v.probes[2].ch[0][0], 3.0f);
  EXPECT_FLOAT_EQ(v.probes[3].ch[0][0], 3.0f);
  EXPECT_FLOAT_EQ(v.probes[4].ch[0][0], 3.0f);

  // A centre probe between 1 (left, 1 m) and 9 (right, 1 m) and 5 two slices up (not a
  // neighbour): weights 1 and 1.
  ProbeVolume g = make_probe_volume({{0, 0, 0}, {}, {1.0f, 1.0f, 0.5f}}, {3, 1, 1}, {0.5f, 0.5f, 0.5f});
  g.probes[0].ch[1][0] = 1.0f;
  g.probes[2].ch[1][0] = 9.0f;
  const std::uint8_t u3[3] = {1, 0, 1};
  EXPECT_EQ(fill_invalid_probes(g, g.probes, u3, RadianceSh{}, nullptr), 1u);
  EXPECT_FLOAT_EQ(g.probes[1].ch[1][0], 5.0f);

  // Nothing usable: everything takes the fallback.
  RadianceSh fallback;
  fallback.ch[2][0] = 7.0f;
  const std::uint8_t none[3] = {0, 0, 0};
  EXPECT_EQ(fill_invalid_probes(g, g.probes, none, fallback, &unfilled), 0u);
  EXPECT_EQ(unfilled, 3u);
  EXPECT_FLOAT_EQ(g.probes[1].ch[2][0], 7.0f);
}

// A 6 m room (inward faces) lit by a bright ceiling panel, with a solid block (outward faces).
scene::Scene room_with_block(float block_half) {
  scene::Scene s;
  const auto wall = add_material(s, {0.6f, 0.6f, 0.6f});
  const auto lamp = add_material(s, {0, 0, 0}, {10, 10, 10});
  const auto block = add_material(s, {0.3f, 0.5f, 0.3f});
  add_box(s, wall, {-3, -3, -3}, {3, 3, 3}, /*inward=*/true);
  add_quad(s, lamp, {-1.0f, 2.9f, -1.0f}, {2.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 2.0f});
  add_box(s, block, {-block_half, -block_half, -block_half}, {block_half, block_half, block_half}, /*inward=*/false);
  finish(s);
  return s;
}

BakeSettings fast_settings() {
  BakeSettings s;
  s.capture.face_size = 6;
  s.capture.samples_per_texel = 1;
  s.path.max_bounces = 1;
  return s;
}

scene::VolumeDescription grid(const Vec3& half, ProbeGridDims density) {
  scene::VolumeDescription d;
  d.name = "grid";
  d.source = "test";
  d.box.half_extents = half;
  d.density = density;
  d.fade_distance = {0.25f, 0.25f, 0.25f};
  return d;
}

TEST(Validity, ProbeInsideASmallBlockIsRelocatedOutOfIt) {
  const scene::Scene s = room_with_block(0.3f);
  BakeInputs in;
  in.scene = &s;
  in.volumes = {grid({2, 2, 2}, {5, 5, 5})};  // 1 m spacing; the centre probe is in the block
  auto r = bake(in, fast_settings());
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const ProbeVolume& v = r->world.volumes[0];
  const std::size_t centre = v.probe_index(2, 2, 2);
  const VolumeReport& vr = r->report.volumes[0];
  EXPECT_EQ(vr.inside_geometry, 1u);
  EXPECT_EQ(vr.outside_world, 0u);
  EXPECT_EQ(vr.relocated, 1u);
  EXPECT_EQ(vr.valid, 125u);
  EXPECT_EQ(v.validity[centre], 1);
  // Relocated light is real light: brighter than black, close to its neighbours'.
  const float c0 = v.probes[centre].ch[1][0];
  const float n0 = v.probes[v.probe_index(1, 2, 2)].ch[1][0];
  EXPECT_GT(c0, 0.2f * n0);
}

TEST(Validity, ProbesDeepInsideABigBlockAreFilledAndStayInvalid) {
  const scene::Scene s = room_with_block(1.2f);
  BakeInputs in;
  in.scene = &s;
  in.volumes = {grid({2, 2, 2}, {5, 5, 5})};
  auto r = bake(in, fast_settings());
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const ProbeVolume& v = r->world.volumes[0];
  const VolumeReport& vr = r->report.volumes[0];
  // The 27 probes with coordinates in {-1, 0, 1} m are inside the block. The 26 with a
  // coordinate of +-1 are 0.2 m from a face of it, and relocation (up to 0.45 m, 45 % of the
  // 1 m cell) takes them out; the centre one is 1.2 m deep, stays invalid and is filled.
  EXPECT_EQ(vr.inside_geometry, 27u);
  EXPECT_EQ(vr.relocated, 26u);
  EXPECT_EQ(vr.filled, 1u);
  const std::size_t centre = v.probe_index(2, 2, 2);
  EXPECT_EQ(v.validity[centre], 0);
  EXPECT_EQ(vr.valid + vr.filled + vr.unfilled, 125u);
  // Filled light comes from the (relocated, valid) neighbours, not the black inside.
  EXPECT_GT(v.probes[centre].ch[1][0], 0.0f);
  // With relocation and fill off, the inside probes keep their (black) capture, flagged.
  BakeSettings off = fast_settings();
  off.validity.relocate = false;
  off.validity.fill = false;
  auto r2 = bake(in, off);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->report.volumes[0].valid, 125u - 27u);
  EXPECT_EQ(r2->report.volumes[0].relocated, 0u);
  EXPECT_EQ(r2->world.volumes[0].validity[centre], 0);
  EXPECT_NEAR(r2->world.volumes[0].probes[centre].ch[1][0], 0.0f, 1e-6f);
}

TEST(Validity, ProbesFarFromEverySurfaceAreOutsideTheWorld) {
  scene::Scene s;
  const auto m = add_material(s, {0.5f, 0.5f, 0.5f});
  add_quad(s, m, {-5.0f, 0.0f, -5.0f}, {0.0f, 0.0f, 10.0f}, {10.0f, 0.0f, 0.0f});  // floor, facing up
  finish(s);
  BakeInputs in;
  in.scene = &s;
  scene::VolumeDescription d = grid({0.5f, 10.0f, 0.5f}, {1, 3, 1});  // probes at y = 0 +- 10
  d.box.centre = {0.0f, 10.5f, 0.0f};                                 // so at 0.5, 10.5, 20.5
  in.volumes = {d};
  BakeSettings st = fast_settings();
  st.validity.reach = 5.0f;
  auto r = bake(in, st);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const VolumeReport& vr = r->report.volumes[0];
  EXPECT_EQ(vr.outside_world, 2u);  // 10.5 m and 20.5 m above the floor, reach 5 m
  EXPECT_EQ(vr.inside_geometry, 0u);
  EXPECT_EQ(r->world.volumes[0].validity[0], 1);
  EXPECT_EQ(r->world.volumes[0].validity[1], 0);
  EXPECT_EQ(r->world.volumes[0].validity[2], 0);
  // With the default reach (4 cell diagonals: the cell is 1 x 10 x 1 m), all are in reach.
  st.validity.reach = 0.0f;
  auto r2 = bake(in, st);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->report.volumes[0].invalid_found(), 0u);
}

}  // namespace
}  // namespace probekit::bake
