// Probe visibility in the bake: occluder planes fitted from short rays (probe_visibility.h) and
// what they do to the baked world's lookup beside a wall.
#include <cmath>

#include <gtest/gtest.h>

#include "bake_test_scenes.h"
#include "probekit/bake/bake.h"
#include "probekit/bake/probe_visibility.h"
#include "probekit/runtime/world/lookup.h"

namespace probekit::bake {
namespace {

using testing::add_box;
using testing::add_material;
using testing::add_quad;
using testing::finish;
using testing::grid_volume;

BakeSettings fast_settings() {
  BakeSettings s;
  s.capture.face_size = 6;
  s.capture.samples_per_texel = 1;
  s.path.max_bounces = 1;
  return s;
}

// A closed, dark, double-sided room (x in [-3, -1]) beside open space lit by a lamp wall at
// x = 3. The volume's probes sit at x = -2 (in the room), 0 and 2 (outside).
scene::Scene room_beside_a_lamp() {
  scene::Scene s;
  const auto wall = add_material(s, {0.5f, 0.5f, 0.5f}, {}, true);
  const auto lamp = add_material(s, {0, 0, 0}, {4, 4, 4});
  add_box(s, wall, {-3, -1, -2}, {-1, 3, 2}, true);
  add_quad(s, lamp, {3, -1, -2}, {0, 0, 4}, {0, 4, 0});
  finish(s);
  return s;
}

BakeInputs room_inputs(const scene::Scene& s) {
  BakeInputs in;
  in.scene = &s;
  in.volumes = {grid_volume("room and yard", {0, 1, 0}, {2, 1, 1}, {3, 2, 2})};
  return in;
}

TEST(BakeVisibility, PlanesAreFittedToTheWallAProbeSees) {
  const scene::Scene s = room_beside_a_lamp();
  auto t = Tracer::create(s);
  ASSERT_TRUE(t.ok());
  const OrientedBox box{{0, 1, 0}, Quat{}, {2, 1, 1}};
  const Vec3 cell{2, 2, 2};
  const float diagonal = length(cell);
  RayCounts rays;
  // Outside, 1 m from the room's wall at x = -1: the octants towards -x hold that wall.
  const Vec3 p{0, 1, 0};
  const auto words = fit_occluder_planes(**t, p, p, box, cell, diagonal, rays);
  EXPECT_EQ(rays.intersect, std::uint64_t{8 * kVisibilityRaysPerOctant});
  for (int octant = 0; octant < kOctantsPerProbe; ++octant) {
    if (octant & 1) continue;  // +x: towards the lamp, nothing close enough to hide
    const std::uint32_t word = words[static_cast<std::size_t>(octant)];
    ASSERT_NE(word, kClearOctant) << octant;
    const OccluderPlane plane = decode_occluder_plane(word, diagonal);
    EXPECT_GT(plane.normal.x, 0.99f) << octant;
    EXPECT_NEAR(plane.offset, 1.0f, 0.01f) << octant;
  }
  EXPECT_EQ(words[1], kClearOctant);
}

TEST(BakeVisibility, ASheetsPlanesCoverOnlyTheSlabItsLookupReads) {
  // A sheet of probes (one slice along y, half extent 0.5 m) 0.8 m above a floor: the lookup
  // reads at most 0.5 m below a probe, so the floor is beyond every point it asks about.
  scene::Scene s;
  const auto grey = add_material(s, {0.5f, 0.5f, 0.5f});
  add_quad(s, grey, {-10, -0.8f, 10}, {20, 0, 0}, {0, 0, -20});
  finish(s);
  auto t = Tracer::create(s);
  ASSERT_TRUE(t.ok());
  ProbeVolume sheet = make_probe_volume({{0, 0, 0}, Quat{}, {2, 0.5f, 2}}, {3, 1, 3}, {0.5f, 0.25f, 0.5f});
  const Vec3 p = sheet.probe_position(1, 0, 1);
  RayCounts rays;
  const auto words = fit_occluder_planes(**t, p, p, sheet.box, octant_cell_extent(sheet), cell_diagonal(sheet), rays);
  for (int octant = 0; octant < kOctantsPerProbe; ++octant) EXPECT_EQ(words[octant], kClearOctant) << octant;
  // Over the whole spacing (2 h) the floor would have been taken for a wall the probe stops at.
  const auto wide = fit_occluder_planes(**t, p, p, sheet.box, probe_spacing(sheet), cell_diagonal(sheet), rays);
  EXPECT_NE(wide[octant_index(true, false, true)], kClearOctant);
}

TEST(BakeVisibility, TheRoomBesideTheLightStaysDark) {
  const scene::Scene s = room_beside_a_lamp();
  const BakeInputs in = room_inputs(s);
  BakeSettings with = fast_settings(), without = fast_settings();
  without.visibility = false;
  auto a = bake(in, with);
  auto b = bake(in, without);
  ASSERT_TRUE(a.ok()) << a.error().to_string();
  ASSERT_TRUE(b.ok()) << b.error().to_string();
  ASSERT_EQ(a->world.volumes[0].visibility.size(), 12u * kOctantsPerProbe);
  EXPECT_TRUE(b->world.volumes[0].visibility.empty());
  EXPECT_EQ(a->world.volumes[0].probes, b->world.volumes[0].probes);  // the same light, only the lookup differs
  const WorldLookup walled(a->world), open(b->world);
  const float outside = open.sample_sh({0.5f, 1.0f, 0.0f}).ch[1][0];  // in the yard, inside the fade
  ASSERT_GT(outside, 0.1f) << a->report.volumes[0].valid << " valid, " << a->report.volumes[0].inside_geometry
                           << " inside, " << a->report.volumes[0].outside_world << " outside";
  // In the room, 0.4 m from its wall: without the planes 30 % of the yard's light comes in.
  const Vec3 in_room{-1.4f, 0.5f, 0.0f};
  EXPECT_GT(open.sample_sh(in_room).ch[1][0], 0.2f * outside);
  EXPECT_LT(std::fabs(walled.sample_sh(in_room).ch[1][0]), 0.01f * outside);
  // In the yard nothing lies between the probes: both lookups agree.
  for (const float x : {0.0f, 0.7f, 1.3f}) {
    const Vec3 p{x, 0.6f, 0.2f};
    EXPECT_NEAR(walled.sample_sh(p).ch[1][0], open.sample_sh(p).ch[1][0], 1e-3f * outside) << x;
  }
}

}  // namespace
}  // namespace probekit::bake
