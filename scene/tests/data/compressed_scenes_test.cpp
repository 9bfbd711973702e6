// Compressed glTF files against the same scenes decoded by another tool (../shared/data/scenes,
// see each folder's PROVENANCE.md): the importer must give the same geometry and materials from
// both.
//  - hotel-room: original/scene.glb (EXT_meshopt_compression, millimetres) against
//    hotel-room-decoded.glb (meshopt decoded by glTF-Transform, under a root node scaling by
//    0.001). Same JPEG textures in both: pixels identical.
//  - japanese-bridge-garden: original/scene.glb (meshopt, KHR_materials_pbrSpecularGlossiness)
//    against japanese-bridge-garden-decoded.glb (glTF-Transform's metalRough(): diffuse as base
//    colour, metallic 0, roughness 1 - glossiness).
//  - truck-town: original/town_model.gltf (EXT_texture_webp, percent-encoded image URIs) against
//    truck-town-png.glb (WebP decoded by sharp, i.e. libwebp with its default upsampling, and
//    stored as PNG): pixels identical.
// And the assimp-testmodels Draco sample (KHR_draco_mesh_compression), against the counts its
// own accessors declare.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probekit/scene/gltf_import.h"
#include "probekit/testing/shared_data.h"

namespace probekit::scene {
namespace {

Scene load(const std::filesystem::path& path) {
  auto scene = import_gltf(path);
  EXPECT_TRUE(scene.ok()) << scene.error().to_string();
  if (!scene.ok()) return {};
  auto valid = validate_scene(*scene);
  EXPECT_TRUE(valid.ok()) << valid.error().to_string();
  return std::move(*scene);
}

float distance(const Vec3& a, const Vec3& b) { return length(a - b); }

// Mesh by mesh, vertex by vertex: `compressed` scaled by `scale` against `decoded`, within
// `tolerance` (metres, after scaling).
void expect_same_geometry(const Scene& compressed, const Scene& decoded, float scale, float tolerance) {
  EXPECT_EQ(compressed.triangle_count(), decoded.triangle_count());
  ASSERT_EQ(compressed.meshes.size(), decoded.meshes.size());
  float worst = 0.0f;
  for (std::size_t m = 0; m < compressed.meshes.size(); ++m) {
    const Mesh& a = compressed.meshes[m];
    const Mesh& b = decoded.meshes[m];
    ASSERT_EQ(a.indices, b.indices) << a.name;
    ASSERT_EQ(a.positions.size(), b.positions.size()) << a.name;
    EXPECT_EQ(a.material, b.material) << a.name;
    EXPECT_EQ(a.normals.size(), b.normals.size()) << a.name;
    for (std::size_t v = 0; v < a.positions.size(); ++v) {
      worst = std::max(worst, distance(a.positions[v] * scale, b.positions[v]));
    }
    for (std::size_t v = 0; v < std::min(a.normals.size(), b.normals.size()); ++v) {
      EXPECT_LT(distance(a.normals[v], b.normals[v]), 1e-4f) << a.name << " vertex " << v;
    }
  }
  EXPECT_LE(worst, tolerance);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(compressed.bounds.min[axis] * scale, decoded.bounds.min[axis], tolerance) << "axis " << axis;
    EXPECT_NEAR(compressed.bounds.max[axis] * scale, decoded.bounds.max[axis], tolerance) << "axis " << axis;
  }
}

// Two materials' colours and textures, the pixels within `pixel_tolerance`.
void expect_same_material(const Scene& sa, const Material& a, const Scene& sb, const Material& b, int pixel_tolerance) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_NEAR(a.base_color_factor.r, b.base_color_factor.r, 1e-6f) << a.name;
  EXPECT_NEAR(a.base_color_factor.g, b.base_color_factor.g, 1e-6f) << a.name;
  EXPECT_NEAR(a.base_color_factor.b, b.base_color_factor.b, 1e-6f) << a.name;
  EXPECT_NEAR(a.base_color_factor.a, b.base_color_factor.a, 1e-6f) << a.name;
  EXPECT_NEAR(a.metallic_factor, b.metallic_factor, 1e-6f) << a.name;
  EXPECT_NEAR(a.roughness_factor, b.roughness_factor, 1e-6f) << a.name;
  EXPECT_EQ(a.double_sided, b.double_sided) << a.name;
  EXPECT_EQ(a.alpha_mode, b.alpha_mode) << a.name;
  ASSERT_EQ(a.base_color_texture.present(), b.base_color_texture.present()) << a.name;
  if (!a.base_color_texture.present()) return;
  const ImageRgba8& ia = sa.textures[static_cast<std::size_t>(a.base_color_texture.texture)].image;
  const ImageRgba8& ib = sb.textures[static_cast<std::size_t>(b.base_color_texture.texture)].image;
  ASSERT_EQ(ia.width, ib.width) << a.name;
  ASSERT_EQ(ia.height, ib.height) << a.name;
  ASSERT_EQ(ia.pixels.size(), ib.pixels.size());
  int worst = 0;
  for (std::size_t i = 0; i < ia.pixels.size(); ++i) worst = std::max(worst, std::abs(ia.pixels[i] - ib.pixels[i]));
  EXPECT_LE(worst, pixel_tolerance) << a.name << " (" << ia.width << " x " << ia.height << ")";
}

void expect_same_materials(const Scene& a, const Scene& b, int pixel_tolerance) {
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (std::size_t i = 0; i < a.materials.size(); ++i) {
    expect_same_material(a, a.materials[i], b, b.materials[i], pixel_tolerance);
  }
}

std::size_t warnings_containing(const Scene& s, const std::string& fragment) {
  return static_cast<std::size_t>(std::count_if(s.report.warnings.begin(), s.report.warnings.end(), [&](const auto& w) {
    return w.message.find(fragment) != std::string::npos;
  }));
}

TEST(CompressedScenes, HotelRoomMeshoptMatchesTheDecodedCopy) {
  const std::string original = "data/scenes/hotel-room/original/scene.glb";
  const std::string decoded = "data/scenes/hotel-room/hotel-room-decoded.glb";
  PROBEKIT_REQUIRE_SHARED(original);
  PROBEKIT_REQUIRE_SHARED(decoded);
  const Scene a = load(probekit::testing::shared_path(original));
  const Scene b = load(probekit::testing::shared_path(decoded));
  // PROVENANCE.md: 99,029 triangles, 11 materials, 6 JPEG textures.
  EXPECT_EQ(b.triangle_count() + b.report.degenerate_triangles_dropped, 99029u);
  EXPECT_EQ(a.materials.size(), 11u);
  EXPECT_EQ(a.textures.size(), 6u);
  // Millimetres against metres; float positions of a ~13 m scene.
  expect_same_geometry(a, b, 0.001f, 1e-5f);
  expect_same_materials(a, b, 0);
}

TEST(CompressedScenes, JapaneseGardenMeshoptAndSpecularGlossinessMatchTheConvertedCopy) {
  const std::string original = "data/scenes/japanese-bridge-garden/original/scene.glb";
  const std::string decoded = "data/scenes/japanese-bridge-garden/japanese-bridge-garden-decoded.glb";
  PROBEKIT_REQUIRE_SHARED(original);
  PROBEKIT_REQUIRE_SHARED(decoded);
  const Scene a = load(probekit::testing::shared_path(original));
  const Scene b = load(probekit::testing::shared_path(decoded));
  EXPECT_EQ(b.triangle_count() + b.report.degenerate_triangles_dropped, 21883u);
  EXPECT_EQ(a.materials.size(), 13u);
  expect_same_geometry(a, b, 1.0f, 0.0f);
  expect_same_materials(a, b, 0);
  EXPECT_EQ(warnings_containing(a, "KHR_materials_pbrSpecularGlossiness converted"), 13u);
  EXPECT_EQ(warnings_containing(b, "KHR_materials_pbrSpecularGlossiness"), 0u);
}

TEST(CompressedScenes, TruckTownWebpMatchesThePngCopy) {
  const std::string original = "data/scenes/truck-town/original/town_model.gltf";
  const std::string decoded = "data/scenes/truck-town/truck-town-png.glb";
  PROBEKIT_REQUIRE_SHARED(original);
  PROBEKIT_REQUIRE_SHARED(decoded);
  const Scene a = load(probekit::testing::shared_path(original));
  const Scene b = load(probekit::testing::shared_path(decoded));
  expect_same_geometry(a, b, 1.0f, 0.0f);
  // Both textures are read through their percent-encoded URIs ("textures%2Fgrass_lossy.webp").
  ASSERT_EQ(a.textures.size(), 2u);
  EXPECT_EQ(a.textures[0].name, "textures%2Fgrass_lossy.webp");
  expect_same_materials(a, b, 0);
}

// The Draco sample of Debian's assimp-testmodels: every primitive is compressed; the importer's
// triangles and vertices must add up to what the accessors declare.
TEST(CompressedScenes, DracoSampleImportsWithTheDeclaredCounts) {
  const std::filesystem::path file = "/usr/share/assimp/models/glTF2/draco/2CylinderEngine.gltf";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "Debian package assimp-testmodels is not installed";
  std::ifstream in(file);
  const nlohmann::json doc = nlohmann::json::parse(in);
  std::size_t declared_triangles = 0;
  std::size_t primitives = 0;
  std::vector<std::size_t> uses(doc["meshes"].size(), 0);
  for (const auto& node : doc["nodes"]) {
    if (node.contains("mesh")) ++uses[node["mesh"].get<std::size_t>()];
  }
  for (std::size_t m = 0; m < doc["meshes"].size(); ++m) {
    for (const auto& prim : doc["meshes"][m]["primitives"]) {
      ASSERT_TRUE(prim["extensions"].contains("KHR_draco_mesh_compression"));
      declared_triangles +=
          uses[m] * doc["accessors"][prim["indices"].get<std::size_t>()]["count"].get<std::size_t>() / 3;
      primitives += uses[m];
    }
  }
  const Scene s = load(file);
  EXPECT_EQ(s.meshes.size(), primitives);
  EXPECT_EQ(s.triangle_count() + s.report.degenerate_triangles_dropped, declared_triangles);
  EXPECT_GT(s.triangle_count(), 0u);
  for (const Mesh& m : s.meshes) EXPECT_FALSE(m.normals.empty()) << m.name;
  std::cout << "  2CylinderEngine: " << s.meshes.size() << " meshes, " << s.triangle_count() << " triangles, "
            << s.report.degenerate_triangles_dropped << " degenerate dropped\n";
}

}  // namespace
}  // namespace probekit::scene
