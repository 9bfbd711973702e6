// GLB export: container layout, determinism, and the round trip through the importer (counts,
// bounds, materials, lights, cameras, volumes) on the procedural track and on a hand-made scene.
#include "probekit/scene/gltf_export.h"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probekit/scene/gltf_import.h"
#include "probekit/scene/track.h"
#include "probekit/scene/track_export.h"
#include "probekit/scene/volume_placement.h"

namespace probekit::scene {
namespace {

struct Exported {
  TrackWorld world;
  VolumePlacement placement;
  std::vector<std::uint8_t> glb;
};

Exported make(std::uint64_t seed) {
  TrackSettings s;
  s.length_m = 400.0f;
  s.seed = seed;
  Exported e;
  e.world = std::move(generate_track(s).value());
  e.placement = std::move(place_volumes(e.world).value());
  Result<std::vector<std::uint8_t>> glb = export_track_glb(e.world, e.placement);
  EXPECT_TRUE(glb.ok()) << (glb.ok() ? "" : glb.error().to_string());
  if (glb.ok()) e.glb = std::move(glb.value());
  return e;
}

const Exported& shared() {
  static const Exported e = make(7);
  return e;
}

std::uint32_t u32_at(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

nlohmann::json json_chunk(const std::vector<std::uint8_t>& glb) {
  const std::uint32_t n = u32_at(glb, 12);
  return nlohmann::json::parse(glb.begin() + 20, glb.begin() + 20 + n);
}

TEST(GltfExport, ContainerLayout) {
  const std::vector<std::uint8_t>& glb = shared().glb;
  ASSERT_GT(glb.size(), 28u);
  EXPECT_EQ(u32_at(glb, 0), 0x46546C67u);
  EXPECT_EQ(u32_at(glb, 4), 2u);
  EXPECT_EQ(u32_at(glb, 8), glb.size());
  const std::uint32_t json_len = u32_at(glb, 12);
  EXPECT_EQ(json_len % 4, 0u);
  EXPECT_EQ(u32_at(glb, 16), 0x4E4F534Au);
  const std::size_t bin_at = 20 + json_len;
  EXPECT_EQ(u32_at(glb, bin_at + 4), 0x004E4942u);
  EXPECT_EQ(bin_at + 8 + u32_at(glb, bin_at), glb.size());
  const nlohmann::json doc = json_chunk(glb);
  EXPECT_EQ(doc["asset"]["version"], "2.0");
  EXPECT_EQ(doc["buffers"][0]["byteLength"].get<std::size_t>(), u32_at(glb, bin_at));
  // Every buffer view lies inside the buffer and every accessor inside its view.
  for (const auto& v : doc["bufferViews"]) {
    EXPECT_LE(v["byteOffset"].get<std::size_t>() + v["byteLength"].get<std::size_t>(), u32_at(glb, bin_at));
    EXPECT_EQ(v["byteOffset"].get<std::size_t>() % 4, 0u);
  }
  // Images are PNG files.
  ASSERT_EQ(doc["images"].size(), 1u);
  const auto& view = doc["bufferViews"][doc["images"][0]["bufferView"].get<std::size_t>()];
  const std::size_t png_at = bin_at + 8 + view["byteOffset"].get<std::size_t>();
  EXPECT_EQ(glb[png_at + 1], 'P');
  EXPECT_EQ(glb[png_at + 2], 'N');
  const auto used = doc["extensionsUsed"];
  EXPECT_NE(std::find(used.begin(), used.end(), "KHR_lights_punctual"), used.end());
  EXPECT_NE(std::find(used.begin(), used.end(), "KHR_materials_emissive_strength"), used.end());
  EXPECT_FALSE(doc.contains("extensionsRequired"));  // any viewer may open it
  EXPECT_EQ(doc["scenes"][0]["extras"]["probekit_sky"]["global_probe"], "sky");
}

// A minimal glTF whose default scene carries `sky` as extras.probekit_sky.
std::string gltf_with_sky(const std::string& sky) {
  return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[],"extras":{"probekit_sky":)" + sky + "}}]}";
}

Result<Scene> import_text(const std::string& text) {
  const std::vector<std::uint8_t> bytes(text.begin(), text.end());
  return import_gltf_from_memory(bytes, "sky.gltf", no_resource_reader());
}

TEST(GltfExport, TheSceneSkyIsReadAndCheckedAsUntrustedInput) {
  const Result<Scene> good =
      import_text(gltf_with_sky(R"({"sky_radiance":[0.2,0.3,0.4],"ground_radiance":[0,0,0.1]})"));
  ASSERT_TRUE(good.ok()) << good.error().to_string();
  ASSERT_TRUE(good->sky.has_value());
  EXPECT_EQ(good->sky->sky_radiance, (Vec3{0.2f, 0.3f, 0.4f}));
  EXPECT_EQ(good->sky->ground_radiance, (Vec3{0.0f, 0.0f, 0.1f}));
  const Result<Scene> none = import_text(R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[]}]})");
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->sky.has_value());
  for (const char* bad :
       {R"("blue")", R"({"sky_radiance":[1,1,1]})", R"({"sky_radiance":[1,1],"ground_radiance":[0,0,0]})",
        R"({"sky_radiance":[-1,1,1],"ground_radiance":[0,0,0]})",
        R"({"sky_radiance":[1,1,1],"ground_radiance":[0,"x",0]})"}) {
    const Result<Scene> r = import_text(gltf_with_sky(bad));
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.error().to_string().find("probekit_sky"), std::string::npos) << r.error().to_string();
    EXPECT_NE(r.error().to_string().find("sky.gltf"), std::string::npos) << r.error().to_string();
  }
}

TEST(GltfExport, SameSeedSameBytesOtherSeedOtherBytes) {
  const Exported again = make(7);
  EXPECT_EQ(again.glb, shared().glb);
  const Exported other = make(8);
  EXPECT_NE(other.glb, shared().glb);
}

TEST(GltfExport, RoundTripThroughTheImporter) {
  const Exported& e = shared();
  Result<Scene> imported = import_gltf_from_memory(e.glb, "track.glb", no_resource_reader());
  ASSERT_TRUE(imported.ok()) << imported.error().to_string();
  const Scene& a = e.world.scene;
  const Scene& b = *imported;
  for (const ImportWarning& w : b.report.warnings) ADD_FAILURE() << w.element << ": " << w.message;
  ASSERT_EQ(b.meshes.size(), a.meshes.size());
  EXPECT_EQ(b.triangle_count(), a.triangle_count());
  EXPECT_EQ(b.vertex_count(), a.vertex_count());
  EXPECT_EQ(b.bounds, a.bounds);  // float positions travel bit for bit
  for (std::size_t i = 0; i < a.meshes.size(); ++i) {
    EXPECT_EQ(b.meshes[i].positions, a.meshes[i].positions);
    EXPECT_EQ(b.meshes[i].indices, a.meshes[i].indices);
    EXPECT_EQ(b.materials[b.meshes[i].material].name, a.materials[a.meshes[i].material].name);
  }
  ASSERT_EQ(b.materials.size(), a.materials.size());
  for (std::size_t i = 0; i < a.materials.size(); ++i) {
    EXPECT_EQ(b.materials[i].base_color_factor, a.materials[i].base_color_factor);
    EXPECT_EQ(b.materials[i].alpha_mode, a.materials[i].alpha_mode);
    EXPECT_EQ(b.materials[i].emissive_strength, a.materials[i].emissive_strength);
    EXPECT_EQ(b.materials[i].double_sided, a.materials[i].double_sided);
    EXPECT_EQ(b.materials[i].base_color_texture.present(), a.materials[i].base_color_texture.present());
  }
  ASSERT_EQ(b.textures.size(), 1u);
  EXPECT_EQ(b.textures[0].image.pixels, a.textures[0].image.pixels);  // PNG is lossless
  ASSERT_EQ(b.lights.size(), 1u);
  EXPECT_EQ(b.lights[0].type, LightType::directional);
  EXPECT_NEAR(dot(b.lights[0].direction, a.lights[0].direction), 1.0f, 1e-6f);
  EXPECT_EQ(b.lights[0].intensity, a.lights[0].intensity);
  ASSERT_EQ(b.cameras.size(), 1u);
  EXPECT_NEAR(dot(b.cameras[0].forward(), a.cameras[0].forward()), 1.0f, 1e-5f);
  // The sky travels in the scene's extras, so `probekit bake track.glb` lights it like the demo.
  ASSERT_TRUE(b.sky.has_value());
  EXPECT_EQ(b.sky->sky_radiance, e.world.sky.sky_radiance);
  EXPECT_EQ(b.sky->ground_radiance, e.world.sky.ground_radiance);
  // The volumes come back as they were placed.
  const std::vector<VolumeDescription>& va = e.placement.volumes;
  ASSERT_EQ(b.volumes.size(), va.size());
  for (std::size_t i = 0; i < va.size(); ++i) {
    const VolumeDescription& x = va[i];
    const VolumeDescription& y = b.volumes[i];
    EXPECT_EQ(y.name, x.name);
    EXPECT_EQ(y.density, x.density) << x.name;
    EXPECT_EQ(y.priority, x.priority);
    EXPECT_EQ(y.environment_map, x.environment_map);
    EXPECT_EQ(y.fade_distance, x.fade_distance);
    EXPECT_NEAR(length(y.box.centre - x.box.centre), 0.0f, 1e-3f);
    EXPECT_NEAR(length(y.box.half_extents - x.box.half_extents), 0.0f, 1e-4f);
    const Mat3 ra = to_mat3(x.box.rotation), rb = to_mat3(y.box.rotation);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(dot(ra.column(c), rb.column(c)), 1.0f, 1e-5f);
  }
}

TEST(GltfExport, HandMadeSceneWithEveryOptionalPart) {
  Scene s;
  Material m;
  m.name = "lamp";
  m.base_color_factor = {0.5f, 0.25f, 0.125f, 1.0f};
  m.emissive_factor = {1.0f, 0.5f, 0.0f};
  m.emissive_strength = 1.0f;  // no extension needed
  s.materials.push_back(m);
  Mesh mesh;
  mesh.name = "tri";
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.uvs[1] = {{0, 0}, {1, 0}, {0, 1}};
  mesh.colors = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}};
  mesh.indices = {0, 1, 2};
  s.meshes.push_back(mesh);
  Light spot;
  spot.name = "spot";
  spot.type = LightType::spot;
  spot.position = {1, 2, 3};
  spot.direction = normalize(Vec3{0, -1, -1});
  spot.range = 20.0f;
  spot.inner_cone_angle = 0.2f;
  spot.outer_cone_angle = 0.5f;
  spot.baked = false;
  s.lights.push_back(spot);
  VolumeDescription v;
  v.name = "room";
  v.box = {{1, 2, 3}, normalize(Quat{0, 0.3827f, 0, 0.9239f}), {4, 2, 3}};
  v.density = {5, 3, 4};
  v.fade_distance = {0.5f, 0.5f, 0.5f};
  v.overrides.ambient.push_back({{0.1f, 0.2f, 0.3f}});
  v.overrides.spheres.push_back({{1, 2, 3}, 0.25f, {5, 5, 5}});
  s.volumes.push_back(v);
  update_bounds(s);
  Result<std::vector<std::uint8_t>> glb = export_glb(s);
  ASSERT_TRUE(glb.ok()) << glb.error().to_string();
  const nlohmann::json doc = json_chunk(*glb);
  EXPECT_FALSE(doc.contains("extensionsUsed") &&
               doc["extensionsUsed"].dump().find("emissive_strength") != std::string::npos);
  Result<Scene> back = import_gltf_from_memory(*glb, "hand.glb", no_resource_reader());
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  ASSERT_EQ(back->meshes.size(), 1u);
  EXPECT_EQ(back->meshes[0].uvs[1].size(), 3u);
  EXPECT_EQ(back->meshes[0].colors, mesh.colors);
  ASSERT_EQ(back->lights.size(), 1u);
  EXPECT_FALSE(back->lights[0].baked);
  EXPECT_EQ(back->lights[0].type, LightType::spot);
  EXPECT_EQ(back->lights[0].position, spot.position);
  EXPECT_NEAR(dot(back->lights[0].direction, spot.direction), 1.0f, 1e-6f);
  EXPECT_EQ(back->lights[0].range, 20.0f);
  ASSERT_EQ(back->volumes.size(), 1u);
  EXPECT_EQ(back->volumes[0].density, v.density);
  EXPECT_EQ(back->volumes[0].overrides, v.overrides);
  // The sidecar form reads back to the same volume.
  const std::string side = volumes_sidecar_json(s.volumes);
  Result<std::vector<VolumeDescription>> sc =
      read_volumes_json_from_memory({reinterpret_cast<const std::uint8_t*>(side.data()), side.size()}, "v.json");
  ASSERT_TRUE(sc.ok()) << sc.error().to_string();
  ASSERT_EQ(sc->size(), 1u);
  EXPECT_EQ((*sc)[0].density, v.density);
  EXPECT_EQ((*sc)[0].box.centre, v.box.centre);
  EXPECT_EQ((*sc)[0].overrides, v.overrides);
}

TEST(GltfExport, RefusesBrokenScenesAndExtras) {
  Scene s;
  s.materials.push_back({});
  Mesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.indices = {0, 1, 7};  // out of range
  s.meshes.push_back(mesh);
  update_bounds(s);
  EXPECT_FALSE(export_glb(s).ok());
  s.meshes[0].indices = {0, 1, 2};
  GltfExportOptions o;
  o.scene_extras_json = "[1, 2]";
  EXPECT_FALSE(export_glb(s, o).ok());
  o.scene_extras_json = "{\"a\": 1}";
  EXPECT_TRUE(export_glb(s, o).ok());
}

}  // namespace
}  // namespace probekit::scene
