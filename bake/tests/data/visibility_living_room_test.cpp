// Probe visibility on a real interior: Godot's living room (../shared/data/scenes/living-room),
// a room with double-sided walls lit through a window by the sky and sun, baked with one volume
// that spans the room and the yard outside its windowed wall, as a user who places one box
// would. Without occluder planes the bright probes outside are interpolated through the wall
// into the room; with them the room keeps its own light.
#include <gtest/gtest.h>

#include "../unit/bake_test_scenes.h"
#include "probekit/bake/bake.h"
#include "probekit/bake/traced_scene.h"
#include "probekit/bake/verify.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/testing/shared_data.h"

namespace probekit::bake {
namespace {

constexpr const char* kLivingRoom = "data/scenes/living-room/living_room.glb";

struct Baked {
  BakeResult result;
  VerifyReport report;
};

Baked bake_and_verify(const scene::Scene& s, const Sky& sky, bool visibility) {
  BakeInputs in;
  in.scene = &s;
  in.sky = sky;
  scene::VolumeDescription v = testing::grid_volume("room and yard", {0, 1.25f, 1.5f}, {4.5f, 2, 3.5f}, {7, 4, 6});
  v.fade_distance = {0.5f, 0.5f, 0.5f};
  in.volumes = {v};
  BakeSettings bs;
  bs.capture.face_size = 8;
  bs.capture.samples_per_texel = 4;
  bs.path.max_bounces = 2;
  bs.visibility = visibility;
  bs.keep_traced_scene = true;
  auto r = bake(in, bs);
  EXPECT_TRUE(r.ok()) << r.error().to_string();
  Baked out{std::move(*r), {}};
  VerifySettings vs;
  vs.points = 96;
  vs.normals = 4;
  vs.reference_samples = 256;
  vs.floor_face_size = 8;
  vs.floor_samples_per_texel = 4;
  vs.region = Aabb{{-3.9f, -0.9f, -1.9f}, {3.9f, 3.2f, 1.9f}};  // inside the room, clear of its walls
  auto report = verify_world(out.result.traced_scene->paths(), out.result.world, vs);
  EXPECT_TRUE(report.ok()) << report.error().to_string();
  out.report = std::move(*report);
  return out;
}

TEST(LivingRoomVisibility, TheYardsLightStaysOutOfTheRoom) {
  PROBEKIT_REQUIRE_SHARED(kLivingRoom);
  auto s = scene::import_gltf(::probekit::testing::shared_path(kLivingRoom));
  ASSERT_TRUE(s.ok()) << s.error().to_string();
  auto sky = Sky::analytic({});
  ASSERT_TRUE(sky.ok());
  const Baked with = bake_and_verify(*s, *sky, true);
  const Baked without = bake_and_verify(*s, *sky, false);
  const auto& w = with.report.world;
  const auto& o = without.report.world;
  std::printf(
      "living room, points in the room: world error median %.1f %% -> %.1f %%, p95 %.1f %% -> %.1f %%, "
      "leak share %.1f %% -> %.1f %% (floor median %.1f %%)\n",
      100 * o.median, 100 * w.median, 100 * o.p95, 100 * w.p95, 100 * without.report.leak_share,
      100 * with.report.leak_share, 100 * with.report.floor.median);
  // The same light in the probes; only the lookup differs.
  EXPECT_EQ(with.result.world.volumes[0].probes, without.result.world.volumes[0].probes);
  EXPECT_LT(w.median, 0.75 * o.median);
  EXPECT_LT(with.report.leak_share, without.report.leak_share);
}

}  // namespace
}  // namespace probekit::bake
