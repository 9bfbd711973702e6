// Automatic volume placement on small scenes built in code: flat ground, a ramp and a step, a
// roofed room, a followed road, a path, a probe budget, a region, and the errors.
#include "probekit/scene/auto_volumes.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "probekit/scene/gltf_export.h"
#include "probekit/scene/volume_placement.h"

namespace probekit::scene {
namespace {

// A quad a, b, c, d (counter-clockwise seen from its front) as a mesh.
Mesh quad(const std::string& name, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
          std::uint32_t material = 0) {
  Mesh m;
  m.name = name;
  m.material = material;
  m.positions = {a, b, c, d};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

// A horizontal quad facing up (or down) from (x0, z0) to (x1, z1) at height y.
Mesh flat(const std::string& name, float x0, float z0, float x1, float z1, float y, bool up = true) {
  if (up) return quad(name, {x0, y, z0}, {x0, y, z1}, {x1, y, z1}, {x1, y, z0});
  return quad(name, {x0, y, z0}, {x1, y, z0}, {x1, y, z1}, {x0, y, z1});
}

Scene scene_of(std::vector<Mesh> meshes) {
  Scene s;
  s.source = "test.glb";
  Material material;
  material.name = "stone";
  s.materials.push_back(material);
  s.meshes = std::move(meshes);
  update_bounds(s);
  EXPECT_TRUE(validate_scene(s).ok()) << validate_scene(s).error().to_string();
  return s;
}

AutoVolumePlacement place(const Scene& scene, const AutoVolumeSettings& settings = {}) {
  Result<AutoVolumePlacement> placed = auto_place_volumes(scene, settings);
  EXPECT_TRUE(placed.ok()) << placed.error().to_string();
  return placed.ok() ? std::move(*placed) : AutoVolumePlacement{};
}

// The world height range of a volume's inner box (axis-aligned volumes).
float inner_top(const VolumeDescription& v) { return v.box.centre.y + v.box.half_extents.y - v.fade_distance.y; }
float inner_bottom(const VolumeDescription& v) { return v.box.centre.y - v.box.half_extents.y + v.fade_distance.y; }

bool covered(const AutoVolumePlacement& p, const Vec3& point) {
  for (const VolumeDescription& v : p.volumes) {
    if (inside_inner_box(v, point)) return true;
  }
  return false;
}

TEST(AutoVolumes, FlatGroundIsFullyCoveredByALayerOfTheStatedHeight) {
  const Scene scene = scene_of({flat("ground", -20, -20, 20, 20, 0)});
  const AutoVolumePlacement p = place(scene);
  ASSERT_FALSE(p.volumes.empty());
  EXPECT_GT(p.report.coverage(), 0.999);
  EXPECT_NEAR(p.report.target_area_m2, 1600.0, 1.0);
  EXPECT_EQ(p.count(AutoVolumeKind::ground), p.volumes.size());
  float top = -1e30f, bottom = 1e30f;
  for (const VolumeDescription& v : p.volumes) {
    top = std::max(top, inner_top(v));
    bottom = std::min(bottom, inner_bottom(v));
    EXPECT_EQ(v.name.rfind("auto-ground-", 0), 0u) << v.name;
    EXPECT_EQ(v.priority, 0);
  }
  // band_high_m above the surface (plus at most the slope slack of half a cell), band_low_m under it.
  EXPECT_GE(top, 4.0f);
  EXPECT_LE(top, 4.5f);
  EXPECT_LE(bottom, -0.5f);
  EXPECT_GE(bottom, -1.0f);
  // A fine layer near the ground and a coarser one above it.
  std::uint32_t coarse_columns = 0, fine_columns = 0;
  for (const VolumeDescription& v : p.volumes) {
    (inner_bottom(v) > 1.0f ? coarse_columns : fine_columns) += v.density.x * v.density.z;
  }
  EXPECT_GT(coarse_columns, 0u);
  EXPECT_LT(coarse_columns, fine_columns);
  for (float x = -19.5f; x <= 19.5f; x += 1.5f) {
    EXPECT_TRUE(covered(p, {x, 0.0f, 0.3f * x}));
    EXPECT_TRUE(covered(p, {x, 3.9f, -0.5f * x}));
  }
}

TEST(AutoVolumes, FollowsARampAndAStep) {
  // Ground at 0 for x < 0, a 20 m ramp up to 5 m (14 degrees), a 0.3 m step onto a platform.
  const Scene scene =
      scene_of({flat("ground", -20, -5, 0, 5, 0), quad("ramp", {0, 0, -5}, {0, 0, 5}, {20, 5, 5}, {20, 5, -5}),
                flat("platform", 20, -5, 30, 5, 5.3f)});
  const AutoVolumePlacement p = place(scene);
  EXPECT_GT(p.report.coverage(), 0.99);
  for (float x = -19.0f; x < 30.0f; x += 0.5f) {
    const float y = x < 0 ? 0.0f : (x < 20 ? x * 0.25f : 5.3f);
    EXPECT_TRUE(covered(p, {x, y, 1.0f})) << x;
    EXPECT_TRUE(covered(p, {x, y + 3.5f, -1.0f})) << x;
  }
}

TEST(AutoVolumes, TooSteepSurfacesAreNotCovered) {
  // A 60-degree slope is not walkable: the target is the ground alone.
  const Scene scene = scene_of({flat("ground", -10, -10, 10, 10, 0),
                                quad("cliff", {10, 0, -10}, {10, 0, 10}, {15, 8.66f, 10}, {15, 8.66f, -10})});
  const AutoVolumePlacement p = place(scene);
  EXPECT_NEAR(p.report.target_area_m2, 400.0, 1.0);
  EXPECT_FALSE(covered(p, {14.0f, 7.0f, 0.0f}));
}

TEST(AutoVolumes, ARoofedRoomGetsAnInteriorVolumeUnderItsCeiling) {
  // A 10 m x 10 m room with a ceiling at 3 m (facing down), in a 40 m field.
  const Scene scene = scene_of({flat("field", -20, -20, 20, 20, 0), flat("ceiling", -5, -5, 5, 5, 3.0f, false),
                                flat("roof", -5, -5, 5, 5, 3.2f)});
  const AutoVolumePlacement p = place(scene);
  ASSERT_GT(p.count(AutoVolumeKind::interior), 0u);
  EXPECT_GT(p.count(AutoVolumeKind::ground), 0u);
  for (std::size_t i = 0; i < p.volumes.size(); ++i) {
    const VolumeDescription& v = p.volumes[i];
    if (p.kinds[i] != AutoVolumeKind::interior) continue;
    EXPECT_EQ(v.name.rfind("auto-interior-", 0), 0u);
    EXPECT_EQ(v.priority, 1);
    EXPECT_LE(inner_top(v), 3.0f - 0.1f + 1e-3f);
    EXPECT_GT(inner_top(v), 2.5f);
    // Interiors are sampled finer than the open field: a third of the 3 m clearance.
    EXPECT_LE(v.spacing->x, 1.01f);
  }
  EXPECT_TRUE(covered(p, {0.0f, 2.5f, 0.0f}));
  EXPECT_TRUE(covered(p, {15.0f, 3.5f, 15.0f}));
  // The roof's top is a floor too, but a 10 m x 10 m one over the room: covered above the roof.
  EXPECT_TRUE(covered(p, {0.0f, 5.0f, 0.0f}));
  EXPECT_GT(p.report.coverage(), 0.99);
}

TEST(AutoVolumes, ABridgeDeckGivesALayerOnItAndAnInteriorUnderIt) {
  // A 10 m wide double-sided deck at 5 m across a 40 m field: the field under it is roofed.
  Scene scene = scene_of({flat("field", -20, -20, 20, 20, 0), flat("deck", -5, -20, 5, 20, 5.0f)});
  scene.materials[0].double_sided = true;
  const AutoVolumePlacement p = place(scene);
  bool interior = false, on_deck = false;
  for (std::size_t i = 0; i < p.volumes.size(); ++i) {
    const VolumeDescription& v = p.volumes[i];
    if (p.kinds[i] == AutoVolumeKind::interior) {
      interior = true;
      EXPECT_LE(inner_top(v), 4.9f + 1e-3f);
    } else if (inner_bottom(v) > 3.5f) {
      on_deck = on_deck || inner_top(v) >= 9.0f;
    }
  }
  EXPECT_TRUE(interior);
  EXPECT_TRUE(on_deck);
  EXPECT_TRUE(covered(p, {0.0f, 4.0f, 0.0f}));
  EXPECT_TRUE(covered(p, {0.0f, 8.5f, 0.0f}));
  EXPECT_GT(p.report.coverage(), 0.99);
}

TEST(AutoVolumes, RoofedRoadPiecesAreTunnels) {
  Scene scene = scene_of({flat("road", -60, -4, 60, 4, 0), flat("tunnel roof", -30, -6, 30, 6, 5.0f, false)});
  AutoVolumeSettings settings;
  settings.follow = {"road"};
  const AutoVolumePlacement p = place(scene, settings);
  ASSERT_GT(p.count(AutoVolumeKind::tunnel), 0u);
  ASSERT_GT(p.count(AutoVolumeKind::road), 0u);
  for (std::size_t i = 0; i < p.volumes.size(); ++i) {
    const VolumeDescription& v = p.volumes[i];
    EXPECT_GT(std::fabs(to_mat3(v.box.rotation).column(2).x), 0.99f) << v.name;
    if (p.kinds[i] != AutoVolumeKind::tunnel) continue;
    EXPECT_EQ(v.name.rfind("auto-tunnel-", 0), 0u);
    EXPECT_EQ(v.priority, 1);
    EXPECT_LE(inner_top(v), 4.9f + 1e-3f);
  }
  EXPECT_TRUE(covered(p, {0.0f, 3.9f, 0.0f}));
  EXPECT_GT(p.report.coverage(), 0.999);
}

TEST(AutoVolumes, FollowedRoadGetsBoxesOrientedAlongIt) {
  // A field with a road 8 m wide and 90 m long running diagonally, 5 cm above it.
  const Vec3 along = normalize(Vec3{1.0f, 0.0f, 1.0f}), across = normalize(Vec3{1.0f, 0.0f, -1.0f});
  const Vec3 a = along * -45.0f, b = along * 45.0f;
  const Vec3 lift{0.0f, 0.05f, 0.0f};
  Scene scene = scene_of({flat("field", -50, -50, 50, 50, 0)});
  Material asphalt;
  asphalt.name = "Asphalt";
  scene.materials.push_back(asphalt);
  scene.meshes.push_back(quad("track/road_mesh", a - across * 4.0f + lift, a + across * 4.0f + lift,
                              b + across * 4.0f + lift, b - across * 4.0f + lift, 1));
  if (cross(scene.meshes.back().positions[1] - scene.meshes.back().positions[0],
            scene.meshes.back().positions[2] - scene.meshes.back().positions[0])
          .y < 0.0f) {
    std::swap(scene.meshes.back().indices[1], scene.meshes.back().indices[2]);
    std::swap(scene.meshes.back().indices[4], scene.meshes.back().indices[5]);
  }
  update_bounds(scene);
  AutoVolumeSettings settings;
  settings.follow = {"asphalt"};  // the material's name, any case
  const AutoVolumePlacement p = place(scene, settings);
  EXPECT_EQ(p.report.followed_meshes, 1u);
  ASSERT_GE(p.volumes.size(), 3u);
  EXPECT_EQ(p.count(AutoVolumeKind::road), p.volumes.size());
  for (const VolumeDescription& v : p.volumes) {
    const Vec3 z = to_mat3(v.box.rotation).column(2);
    EXPECT_GT(std::fabs(dot(z, along)), 0.98f) << v.name;
    // Narrow across the road: 8 m plus a cell, fades aside.
    EXPECT_LT(v.box.half_extents.x - v.fade_distance.x, 5.0f) << v.name;
    EXPECT_LT(std::fabs(dot(v.box.centre, across)), 1.0f) << v.name;
  }
  EXPECT_GT(p.report.coverage(), 0.99);
  EXPECT_NEAR(p.report.target_area_m2, 720.0, 10.0);
  EXPECT_FALSE(covered(p, {-40.0f, 1.0f, 40.0f}));  // the field away from the road
}

TEST(AutoVolumes, BoxesAlongAPath) {
  const Scene scene = scene_of({flat("ground", -50, -10, 50, 10, 0)});
  AutoVolumeSettings settings;
  settings.path = {{-40, 1.5f, 0}, {0, 1.5f, 0}, {40, 1.5f, 8}};
  const AutoVolumePlacement p = place(scene, settings);
  EXPECT_EQ(p.count(AutoVolumeKind::path), p.volumes.size());
  EXPECT_GE(p.volumes.size(), 3u);
  EXPECT_GT(p.report.coverage(), 0.999);
  EXPECT_NEAR(p.report.target_area_m2, 40.0 + std::sqrt(40.0 * 40.0 + 64.0), 1.0);
  EXPECT_TRUE(covered(p, {-20.0f, 0.0f, 3.0f}));
  EXPECT_TRUE(covered(p, {-20.0f, 3.9f, -3.0f}));
  EXPECT_FALSE(covered(p, {-20.0f, 0.5f, 8.0f}));
}

TEST(AutoVolumes, ABudgetGrowsTheSpacingUntilTheCountFits) {
  const Scene scene = scene_of({flat("ground", -100, -100, 100, 100, 0)});
  const AutoVolumePlacement free = place(scene);
  ASSERT_GT(free.probe_count(), 800u);
  AutoVolumeSettings settings;
  settings.probe_budget = 800;
  const AutoVolumePlacement p = place(scene, settings);
  EXPECT_LE(p.probe_count(), 800u);
  EXPECT_GT(p.probe_count(), 200u);
  EXPECT_GT(p.report.spacing_scale, 1.0f);
  EXPECT_GT(p.report.coverage(), 0.999);
  settings.probe_budget = 3;
  const Result<AutoVolumePlacement> tiny = auto_place_volumes(scene, settings);
  ASSERT_FALSE(tiny.ok());
  EXPECT_NE(tiny.error().message.find("budget of 3 probes"), std::string::npos) << tiny.error().message;
}

TEST(AutoVolumes, NothingIsPlacedOutsideTheRegion) {
  const Scene scene = scene_of({flat("ground", -50, -50, 50, 50, 0)});
  AutoVolumeSettings settings;
  settings.region = Aabb{{0, -1, 0}, {30, 10, 30}};
  const AutoVolumePlacement p = place(scene, settings);
  ASSERT_FALSE(p.volumes.empty());
  for (const VolumeDescription& v : p.volumes) {
    const Aabb a = world_aabb(v.box);
    // Inner boxes stay inside; only the fades reach over the region's faces.
    EXPECT_GE(a.min.x, 0.0f - v.fade_distance.x - 0.02f);
    EXPECT_GE(a.min.z, 0.0f - v.fade_distance.z - 0.02f);
    EXPECT_LE(a.max.x, 30.0f + v.fade_distance.x + 0.02f);
    EXPECT_LE(a.max.z, 30.0f + v.fade_distance.z + 0.02f);
  }
  EXPECT_NEAR(p.report.target_area_m2, 900.0, 18.0);  // sampled: about 2 % at the region's edges
  EXPECT_GT(p.report.coverage(), 0.999);
  EXPECT_FALSE(covered(p, {-10.0f, 1.0f, -10.0f}));
}

TEST(AutoVolumes, FloorsWithoutClearanceAndSmallIslandsAreLeftOut) {
  // A 1 m x 1 m table top at 0.8 m over the ground: the table is an island, the ground under it
  // has no room for an agent.
  const Scene scene = scene_of({flat("ground", -10, -10, 10, 10, 0), flat("table", 2, 2, 3, 3, 0.8f)});
  const AutoVolumePlacement p = place(scene);
  EXPECT_NEAR(p.report.dropped_area_m2, 2.0, 0.6);
  EXPECT_NEAR(p.report.target_area_m2, 399.0, 0.6);
}

TEST(AutoVolumes, DoubleSidedSurfacesFacingDownAreFloorsToo) {
  Scene scene = scene_of({flat("deck", -10, -10, 10, 10, 0, false)});
  EXPECT_FALSE(auto_place_volumes(scene).ok());  // single-sided and facing down: a ceiling only
  scene.materials[0].double_sided = true;
  const AutoVolumePlacement p = place(scene);
  EXPECT_GT(p.report.coverage(), 0.999);
}

TEST(AutoVolumes, IsDeterministicAndWritesASidecarThatReadsBack) {
  const Scene scene = scene_of({flat("ground", -20, -20, 20, 20, 0), flat("ceiling", -5, -5, 5, 5, 3.0f, false)});
  const std::string a = volumes_sidecar_json(place(scene).volumes);
  EXPECT_EQ(a, volumes_sidecar_json(place(scene).volumes));
  const Result<std::vector<VolumeDescription>> back =
      read_volumes_json_from_memory({reinterpret_cast<const std::uint8_t*>(a.data()), a.size()}, "auto.json");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(back->size(), place(scene).volumes.size());
}

TEST(AutoVolumes, ErrorsNameWhatIsWrong) {
  const Scene scene = scene_of({flat("ground", -20, -20, 20, 20, 0)});
  AutoVolumeSettings settings;
  settings.follow = {"road"};
  Result<AutoVolumePlacement> r = auto_place_volumes(scene, settings);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, "test.glb");
  EXPECT_NE(r.error().message.find("'road'"), std::string::npos);
  EXPECT_NE(r.error().message.find("'ground'"), std::string::npos);  // the names it has
  settings = {};
  settings.spacing_m = 0.0f;
  r = auto_place_volumes(scene, settings);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().element, "spacing_m");
  EXPECT_EQ(r.error().kind, ErrorKind::invalid_argument);
  settings = {};
  settings.region = Aabb{{100, 0, 100}, {120, 10, 120}};
  r = auto_place_volumes(scene, settings);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no walkable surface"), std::string::npos);
  settings = {};
  settings.path = {{-450, 1, 0}, {450, 1, 0}};
  settings.segment_length_m = 1000.0f;
  settings.path_half_width_m = 500.0f;
  settings.spacing_m = 0.25f;
  r = auto_place_volumes(scene, settings);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::limit);
  EXPECT_NE(r.error().message.find("auto-path-0000 would hold"), std::string::npos) << r.error().message;
  Scene broken = scene;
  broken.meshes[0].material = 7;
  r = auto_place_volumes(broken, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().element, "meshes[0].material");
  settings = {};
  settings.band_high_m = -1.0f;
  EXPECT_EQ(auto_place_volumes(scene, settings).error().element, "band_high_m");
}

Result<std::vector<Vec3>> path_of(const std::string& text) {
  return read_path_json_from_memory({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}, "p.json");
}

TEST(AutoVolumes, PathFiles) {
  ASSERT_TRUE(path_of(R"({"points": [[0, 1, 2], [3, 4, 5]]})").ok());
  EXPECT_EQ(path_of(R"([[0, 1, 2], [3, 4, 5], [6, 7, 8]])")->size(), 3u);
  EXPECT_EQ(path_of(R"({"points": [[0, 1, 2]]})").error().message, "a path needs at least 2 points");
  EXPECT_EQ(path_of(R"({"points": [[0, 1, 2], [3, 4]]})").error().element, "points[1]");
  EXPECT_EQ(path_of(R"({"points": [[0, 1, 2], [3, 4, 1e9]]})").error().element, "points[1]");
  EXPECT_EQ(path_of(R"({"pts": []})").error().element, "pts");
  EXPECT_EQ(path_of("[1, 2").error().file, "p.json");
  const Scene scene = scene_of({flat("ground", -20, -20, 20, 20, 0)});
  EXPECT_FALSE(camera_path(scene).ok());
}

}  // namespace
}  // namespace probekit::scene
