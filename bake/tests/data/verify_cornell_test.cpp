// Verification, environment maps and the preview on the Cornell box (../shared/data/scenes/
// cornell-box): a small bake of the room is measured against path tracing (a sane world stays
// near the SH floor, a broken one does not), the reflection map at the room's centre sees the
// lamp where it is and as bright as it is, and the preview places its spheres in the room.
// Sizes are small so the whole file runs in seconds; tolerances are stated where they are used.
#include <cmath>

#include <gtest/gtest.h>

#include "probekit/bake/bake.h"
#include "probekit/bake/env_map.h"
#include "probekit/bake/preview.h"
#include "probekit/bake/rng.h"
#include "probekit/bake/traced_scene.h"
#include "probekit/bake/verify.h"
#include "probekit/runtime/sh/cubemap.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/testing/shared_data.h"

namespace probekit::bake {
namespace {

constexpr const char* kCornell = "data/scenes/cornell-box/CornellBox-Original.gltf";

// The room (x in [-1, 1], y in [0, 1.99], z in [-1.04, 0.99]) in one volume whose outer probes
// lie just behind the walls (the bake relocates them inside, as docs/verification.md does).
scene::VolumeDescription room_volume() {
  scene::VolumeDescription d;
  d.name = "room";
  d.source = "test";
  d.box.centre = {0.0f, 0.995f, -0.025f};
  d.box.half_extents = {1.1f, 1.1f, 1.1f};
  d.density = {5, 5, 5};
  d.fade_distance = {0.1f, 0.1f, 0.1f};
  return d;
}

struct Cornell {
  scene::Scene scene;
  std::unique_ptr<TracedScene> traced;
  ProbeWorld world;
};

std::unique_ptr<Cornell> bake_cornell() {
  auto c = std::make_unique<Cornell>();
  auto s = scene::import_gltf(::probekit::testing::shared_path(kCornell));
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().to_string());
  if (!s.ok()) return nullptr;
  c->scene = std::move(*s);
  BakeInputs inputs;
  inputs.scene = &c->scene;
  inputs.volumes = {room_volume()};
  BakeSettings settings;
  settings.capture.face_size = 8;
  settings.capture.samples_per_texel = 4;
  settings.seed = 3;
  auto baked = bake(inputs, settings);
  EXPECT_TRUE(baked.ok()) << (baked.ok() ? "" : baked.error().to_string());
  if (!baked.ok()) return nullptr;
  c->world = std::move(baked->world);
  auto t = TracedScene::create(c->scene, Sky{}, settings.path);
  EXPECT_TRUE(t.ok());
  if (!t.ok()) return nullptr;
  c->traced = std::move(*t);
  return c;
}

VerifySettings quick_verify() {
  VerifySettings v;
  v.points = 16;
  v.normals = 4;
  v.reference_samples = 256;
  v.floor_face_size = 8;
  v.floor_samples_per_texel = 4;
  v.seed = 11;
  return v;
}

TEST(VerifyCornell, ABakedRoomStaysNearTheShFloorAndABrokenOneDoesNot) {
  PROBEKIT_REQUIRE_SHARED(kCornell);
  const auto c = bake_cornell();
  ASSERT_NE(c, nullptr);
  auto report = verify_world(c->traced->paths(), c->world, quick_verify());
  ASSERT_TRUE(report.ok()) << report.error().to_string();
  EXPECT_EQ(report->points_used, 16u);
  // Points behind the walls (the volume reaches 10 cm beyond them) see back faces and are redrawn.
  EXPECT_GT(report->candidates_rejected, 0u);
  // Measured with the full defaults in docs/verification.md: floor median about 6 %, world median
  // about 15 %. With 16 points and 256 paths (about 8 % noise per sample) the bounds leave room:
  EXPECT_LT(report->floor.median, 0.2);
  EXPECT_LT(report->world.median, 0.45);

  // The same world with every probe black and invalid except one corner: the lookup falls back
  // to the global probe (black) nearly everywhere.
  ProbeWorld broken = c->world;
  for (auto& p : broken.volumes[0].probes) p = RadianceSh{};
  auto bad = verify_world(c->traced->paths(), broken, quick_verify());
  ASSERT_TRUE(bad.ok());
  EXPECT_GT(bad->world.median, 0.9);
  EXPECT_LT(bad->world_bias, -0.9);
  EXPECT_LT(bad->floor.median, 0.2);  // the floor does not depend on the world
}

TEST(VerifyCornell, EnvironmentMapSeesTheLampOverhead) {
  PROBEKIT_REQUIRE_SHARED(kCornell);
  const auto c = bake_cornell();
  ASSERT_NE(c, nullptr);
  RayCounts rays;
  const int n = 32;
  const io::EnvironmentImage cube =
      capture_radiance_cube(c->traced->paths(), {0.0f, 1.0f, -0.03f}, n, 1, hash_key({5}), rays);
  // The lamp emits (17, 12, 4) (the scene's README); texels fully inside it see that plus what
  // the lamp's own diffuse albedo reflects of the room's light (under 1 in these units).
  float best = 0.0f;
  Vec3 best_dir{};
  for (int face = 0; face < 6; ++face) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const Vec3 v = cube.image.at(x, face * n + y);
        if (v.x > best) {
          best = v.x;
          best_dir = cube_texel_direction(CubeLayout::gl, face, x, y, n);
        }
      }
    }
  }
  EXPECT_GT(best, 16.9f);
  EXPECT_LT(best, 19.0f);
  EXPECT_GT(best_dir.y, 0.85f);  // within about 30 degrees of straight up
  // Prefiltered, the lamp spreads: the roughest levels hold much less than the lamp's radiance
  // but keep the mean.
  auto chain = prefilter_ggx(cube, {});
  ASSERT_TRUE(chain.ok());
  float peak = 0.0f;
  for (std::size_t i = 0; i < chain->back().image.pixels.size(); i += 3)
    peak = std::max(peak, chain->back().image.pixels[i]);
  EXPECT_LT(peak, 5.0f);
}

TEST(VerifyCornell, PreviewPlacesItsSpheresInTheRoom) {
  PROBEKIT_REQUIRE_SHARED(kCornell);
  const auto c = bake_cornell();
  ASSERT_NE(c, nullptr);
  PreviewSettings settings;
  settings.width = 240;
  settings.antialias = 1;
  settings.reference_face_size = 8;
  settings.reference_samples_per_texel = 1;
  const PreviewCamera camera = preview_camera(c->scene, 4.0f / 3.0f);
  auto r = render_preview(c->traced->paths(), c->world, camera, settings);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->image.width, 240);
  EXPECT_EQ(r->view.height, 180);
  EXPECT_GE(r->spheres.size(), 4u);
  for (const PreviewSphere& s : r->spheres) {
    EXPECT_TRUE(s.on_screen);
    EXPECT_GT(s.centre.y, s.radius);
    EXPECT_LT(s.centre.y, 1.99f - s.radius);
    EXPECT_LT(std::fabs(s.centre.x), 1.0f - s.radius);
    EXPECT_LT(s.probe_error, 1.0f);  // a sane bake is far from "all wrong"
  }
}

}  // namespace
}  // namespace probekit::bake
