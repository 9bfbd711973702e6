// glTF import of small in-memory files: containers, transforms, primitive modes, repairs,
// instancing, materials and textures, lights, cameras, default-scene rules.
#include "probekit/scene/gltf_import.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "gltf_test_builder.h"
#include "image_test_util.h"
#include "probekit/scene/surface.h"
#include "probekit/testing/shared_data.h"

namespace probekit::scene {
namespace {

using testing::GltfBuilder;
using testing::import_bytes;
using testing::Json;
using testing::map_reader;
using testing::unit_triangle;

constexpr float kEps = 1e-5f;

void expect_vec(const Vec3& a, const Vec3& b, float eps = kEps) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

Scene import_ok(const std::vector<std::uint8_t>& bytes, const ImportOptions& options = {},
                const ResourceReader& reader = no_resource_reader()) {
  auto scene = import_bytes(bytes, options, reader);
  EXPECT_TRUE(scene.ok()) << scene.error().to_string();
  if (!scene.ok()) return {};
  auto valid = validate_scene(*scene);
  EXPECT_TRUE(valid.ok()) << valid.error().to_string();
  return std::move(*scene);
}

bool has_warning(const Scene& scene, const std::string& text) {
  for (const auto& w : scene.report.warnings) {
    if ((w.element + ": " + w.message).find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(GltfImport, SameSceneFromDataUriExternalFileAndGlb) {
  GltfBuilder b;
  b.add_node({{"mesh", b.add_triangles(unit_triangle(), {0, 1, 2})}, {"translation", {1, 2, 3}}});
  const Scene embedded = import_ok(b.gltf());
  const Scene external = import_ok(b.gltf_external("tri%20angle.bin"), {}, map_reader({{"tri angle.bin", b.bin}}));
  auto glb = import_gltf_from_memory(b.glb(), "test.glb", no_resource_reader());
  ASSERT_TRUE(glb.ok()) << glb.error().to_string();
  const Scene& binary = *glb;
  for (const Scene* s : {&embedded, &external, &binary}) {
    ASSERT_EQ(s->meshes.size(), 1u);
    EXPECT_EQ(s->triangle_count(), 1u);
    EXPECT_EQ(s->meshes[0].positions.size(), 3u);
    expect_vec(s->meshes[0].positions[1], {2, 2, 3});
    expect_vec(s->bounds.min, {1, 2, 3});
    expect_vec(s->bounds.max, {2, 3, 3});
    EXPECT_EQ(s->meshes[0].node, 0);
    ASSERT_EQ(s->materials.size(), 1u);  // the default material
    EXPECT_TRUE(s->materials[0].is_default);
    EXPECT_EQ(s->meshes[0].material, 0u);
  }
}

TEST(GltfImport, ComposesNodeHierarchyWithTrs) {
  GltfBuilder b;
  const int mesh = b.add_triangles(unit_triangle());
  const float s45 = std::sqrt(0.5f);
  b.add_node({{"translation", {10, 0, 0}}, {"children", {1}}});
  b.add_node({{"mesh", mesh}, {"rotation", {0, 0, s45, s45}}, {"scale", {2, 2, 2}}}, false);
  const Scene scene = import_ok(b.gltf());
  ASSERT_EQ(scene.meshes.size(), 1u);
  // (1, 0, 0): scaled to (2, 0, 0), turned 90 degrees about +Z to (0, 2, 0), moved by (10, 0, 0).
  expect_vec(scene.meshes[0].positions[1], {10, 2, 0});
  expect_vec(scene.meshes[0].positions[2], {8, 0, 0});
}

TEST(GltfImport, ReadsMatricesColumnMajor) {
  GltfBuilder b;
  const int mesh = b.add_triangles(unit_triangle());
  // A 90-degree turn about +Z and a translation (5, 6, 7), column by column.
  b.add_node({{"mesh", mesh}, {"matrix", {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1}}});
  const Scene scene = import_ok(b.gltf());
  expect_vec(scene.meshes[0].positions[1], {5, 7, 7});  // (1, 0, 0) -> (0, 1, 0) + t
  expect_vec(scene.meshes[0].positions[2], {4, 6, 7});  // (0, 1, 0) -> (-1, 0, 0) + t
}

TEST(GltfImport, TransformsNormalsWithTheInverseTranspose) {
  GltfBuilder b;
  const float r = std::sqrt(0.5f);
  const int mesh = b.add_triangles({1, 0, 0, 0, 1, 0, 1, 0, 1}, {}, {r, r, 0, r, r, 0, r, r, 0});
  b.add_node({{"mesh", mesh}, {"scale", {1, 4, 1}}});
  const Scene scene = import_ok(b.gltf());
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Vec3 expected = normalize(Vec3{1.0f, 0.25f, 0.0f});
  expect_vec(scene.meshes[0].normals[0], expected);
  const SurfacePoint p = surface_point(scene.meshes[0], 0, 0.3f, 0.3f);
  expect_vec(p.geometric_normal, expected);  // the normal stays perpendicular to the surface
  expect_vec(p.shading_normal, expected);
}

TEST(GltfImport, MirroredTransformsFlipTheWinding) {
  GltfBuilder b;
  const int mesh = b.add_triangles(unit_triangle(), {0, 1, 2}, {0, 0, 1, 0, 0, 1, 0, 0, 1});
  b.add_node({{"mesh", mesh}, {"scale", {-1, 1, 1}}});
  const Scene scene = import_ok(b.gltf());
  const SurfacePoint p = surface_point(scene.meshes[0], 0, 0.25f, 0.25f);
  expect_vec(p.geometric_normal, {0, 0, 1});
  expect_vec(p.shading_normal, {0, 0, 1});
  expect_vec(p.position, {-0.25f, 0.25f, 0});
}

TEST(GltfImport, ConvertsStripsAndFansKeepingTheWinding) {
  GltfBuilder b;
  const int strip_positions = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0}, 3);
  const int strip = b.add_mesh({{"attributes", {{"POSITION", strip_positions}}}, {"mode", 5}});
  const int fan_positions = b.add_floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, 3);
  const int fan = b.add_mesh(
      {{"attributes", {{"POSITION", fan_positions}}}, {"mode", 6}, {"indices", b.add_indices16({0, 1, 2, 3})}});
  b.add_node({{"mesh", strip}});
  b.add_node({{"mesh", fan}});
  const Scene scene = import_ok(b.gltf());
  ASSERT_EQ(scene.meshes.size(), 2u);
  EXPECT_EQ(scene.meshes[0].triangle_count(), 3u);
  EXPECT_EQ(scene.meshes[1].triangle_count(), 2u);
  for (const Mesh& m : scene.meshes) {
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
      expect_vec(surface_point(m, t, 0.3f, 0.3f).geometric_normal, {0, 0, 1});
  }
}

TEST(GltfImport, ReadsNonIndexedTrianglesAndSkipsPointsAndLines) {
  GltfBuilder b;
  const int positions = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1}, 3);
  b.json["meshes"] = Json::array({{{"primitives", Json::array({{{"attributes", {{"POSITION", positions}}}, {"mode", 0}},
                                                               {{"attributes", {{"POSITION", positions}}}, {"mode", 1}},
                                                               {{"attributes", {{"POSITION", positions}}}}})}}});
  b.add_node({{"mesh", 0}});
  const Scene scene = import_ok(b.gltf());
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].triangle_count(), 2u);
  EXPECT_EQ(scene.report.primitives_skipped, 2u);
  EXPECT_TRUE(has_warning(scene, "POINTS primitive skipped"));
  EXPECT_TRUE(has_warning(scene, "LINES primitive skipped"));
}

TEST(GltfImport, DropsDegenerateAndNonFiniteTrianglesAndUnusedVertices) {
  GltfBuilder b;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // 0-2: a good triangle; 3-5: collinear; 6: NaN; 7: unused.
  const int mesh = b.add_triangles({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 1, 2, 2, 2, nan, 0, 0, 9, 9, 9},
                                   {0, 1, 2, 3, 4, 5, 0, 0, 1, 0, 1, 6});
  b.add_node({{"mesh", mesh}});
  const Scene scene = import_ok(b.gltf());
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].triangle_count(), 1u);
  EXPECT_EQ(scene.meshes[0].positions.size(), 3u);
  EXPECT_EQ(scene.report.degenerate_triangles_dropped, 2u);
  EXPECT_EQ(scene.report.nonfinite_triangles_dropped, 1u);
  EXPECT_TRUE(has_warning(scene, "meshes[0].primitives[0]: 2 degenerate triangles dropped"));
  expect_vec(scene.bounds.max, {1, 1, 0});  // the NaN and the unused vertex are gone
}

TEST(GltfImport, ReplacesBrokenNormalsWithFaceNormals) {
  GltfBuilder b;
  const int mesh = b.add_triangles(unit_triangle(), {}, {0, 0, 1, 0, 0, 0, 0, 0, 1});
  b.add_node({{"mesh", mesh}});
  const Scene scene = import_ok(b.gltf());
  EXPECT_EQ(scene.report.normals_repaired, 1u);
  expect_vec(scene.meshes[0].normals[1], {0, 0, 1});
}

TEST(GltfImport, OutOfRangeIndicesFailStrictlyAndAreDroppedLeniently) {
  GltfBuilder b;
  b.add_node({{"mesh", b.add_triangles(unit_triangle(), {0, 1, 2, 0, 1, 7})}});
  auto strict = import_bytes(b.gltf());
  ASSERT_FALSE(strict.ok());
  EXPECT_EQ(strict.error().element, "meshes[0].primitives[0].indices");
  EXPECT_NE(strict.error().message.find("index 7 in triangle 1 is out of range"), std::string::npos);
  ImportOptions lenient;
  lenient.strict = false;
  const Scene scene = import_ok(b.gltf(), lenient);
  EXPECT_EQ(scene.triangle_count(), 1u);
  EXPECT_EQ(scene.report.out_of_range_triangles_dropped, 1u);
}

TEST(GltfImport, FlattensGpuInstances) {
  GltfBuilder b;
  const int mesh = b.add_triangles(unit_triangle());
  const float s45 = std::sqrt(0.5f);
  const int t = b.add_floats({0, 0, 0, 10, 0, 0, 0, 10, 0}, 3);
  const int r = b.add_floats({0, 0, 0, 1, 0, 0, s45, s45, 0, 0, 0, 1}, 4);
  const int s = b.add_floats({1, 1, 1, 1, 1, 1, 2, 2, 2}, 3);
  b.json["extensionsUsed"] = {"EXT_mesh_gpu_instancing"};
  b.add_node({{"mesh", mesh},
              {"translation", {0, 0, 5}},
              {"extensions",
               {{"EXT_mesh_gpu_instancing", {{"attributes", {{"TRANSLATION", t}, {"ROTATION", r}, {"SCALE", s}}}}}}}});
  const Scene scene = import_ok(b.gltf());
  ASSERT_EQ(scene.meshes.size(), 3u);
  EXPECT_EQ(scene.report.instances_expanded, 3u);
  for (std::uint32_t i = 0; i < 3; ++i) EXPECT_EQ(scene.meshes[i].instance, i);
  expect_vec(scene.meshes[0].positions[1], {1, 0, 5});
  expect_vec(scene.meshes[1].positions[1], {10, 1, 5});  // (1, 0, 0) turned to (0, 1, 0)
  expect_vec(scene.meshes[2].positions[1], {2, 10, 5});  // scaled by 2
  EXPECT_NE(scene.meshes[1].source.find("instance 1"), std::string::npos);
}

TEST(GltfImport, InstancingCountsMustAgreeAndRespectTheTriangleLimit) {
  GltfBuilder b;
  const int mesh = b.add_triangles(unit_triangle());
  const int t = b.add_floats({0, 0, 0, 10, 0, 0, 0, 10, 0}, 3);
  const int s = b.add_floats({1, 1, 1, 1, 1, 1}, 3);
  b.add_node({{"mesh", mesh},
              {"extensions", {{"EXT_mesh_gpu_instancing", {{"attributes", {{"TRANSLATION", t}, {"SCALE", s}}}}}}}});
  auto mismatch = import_bytes(b.gltf());
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.error().element.find("EXT_mesh_gpu_instancing.attributes.SCALE"), std::string::npos);

  b.json["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"]["attributes"].erase("SCALE");
  ImportOptions small;
  small.max_triangles = 2;
  auto limited = import_bytes(b.gltf(), small);
  ASSERT_FALSE(limited.ok());
  EXPECT_EQ(limited.error().kind, ErrorKind::limit);
  EXPECT_NE(limited.error().message.find("max_triangles"), std::string::npos);  // names the option
  small.max_triangles = 3;
  EXPECT_TRUE(import_bytes(b.gltf(), small).ok());
}

TEST(GltfImport, ImportsPunctualLightsWithTheirBakeMode) {
  GltfBuilder b;
  b.json["extensionsUsed"] = {"KHR_lights_punctual"};
  b.json["extensions"]["KHR_lights_punctual"]["lights"] = Json::array(
      {{{"type", "directional"}, {"intensity", 3.5}, {"color", {1, 0.5, 0.25}}, {"name", "sun"}},
       {{"type", "point"}, {"intensity", 20}, {"range", 4}},
       {{"type", "spot"}, {"intensity", 100}, {"spot", {{"innerConeAngle", 0.1}, {"outerConeAngle", 0.5}}}}});
  const float s45 = std::sqrt(0.5f);
  b.add_node({{"rotation", {-s45, 0, 0, s45}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  b.add_node({{"name", "rig"}, {"extras", {{"probekit_light", "realtime"}}}, {"children", {2, 3}}});
  b.add_node({{"name", "bulb"}, {"translation", {1, 2, 3}}, {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}},
             false);
  b.add_node({{"extras", {{"probekit_light", "baked"}}}, {"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}},
             false);
  const Scene scene = import_ok(b.gltf());
  ASSERT_EQ(scene.lights.size(), 3u);
  const Light& sun = scene.lights[0];
  EXPECT_EQ(sun.type, LightType::directional);
  EXPECT_EQ(sun.name, "sun");
  EXPECT_FLOAT_EQ(sun.intensity, 3.5f);
  expect_vec(sun.color, {1, 0.5f, 0.25f});
  expect_vec(sun.direction, {0, -1, 0});  // -Z turned -90 degrees about +X points down
  EXPECT_TRUE(sun.baked);
  EXPECT_TRUE(std::isinf(sun.range));
  const Light& bulb = scene.lights[1];
  EXPECT_EQ(bulb.type, LightType::point);
  EXPECT_EQ(bulb.name, "bulb");  // the light has no name: its node's
  expect_vec(bulb.position, {1, 2, 3});
  EXPECT_FLOAT_EQ(bulb.range, 4.0f);
  EXPECT_FALSE(bulb.baked);  // from the parent's extras
  const Light& spot = scene.lights[2];
  EXPECT_EQ(spot.type, LightType::spot);
  EXPECT_FLOAT_EQ(spot.inner_cone_angle, 0.1f);
  EXPECT_FLOAT_EQ(spot.outer_cone_angle, 0.5f);
  EXPECT_TRUE(spot.baked);  // its own node overrides the parent
  EXPECT_EQ(spot.light_index, 2);

  b.json["nodes"][1]["extras"]["probekit_light"] = "dynamic";
  auto bad = import_bytes(b.gltf());
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().element, "nodes[1].extras.probekit_light");
}

TEST(GltfImport, ImportsCameras) {
  GltfBuilder b;
  b.json["cameras"] = Json::array(
      {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"aspectRatio", 1.5}}}},
       {{"type", "orthographic"}, {"orthographic", {{"xmag", 2}, {"ymag", 1}, {"znear", 0}, {"zfar", 10}}}}});
  const float s45 = std::sqrt(0.5f);
  b.add_node({{"camera", 0}, {"translation", {0, 1, 5}}, {"scale", {3, 3, 3}}});
  b.add_node({{"camera", 1}, {"rotation", {0, s45, 0, s45}}});
  const Scene scene = import_ok(b.gltf());
  ASSERT_EQ(scene.cameras.size(), 2u);
  const Camera& c = scene.cameras[0];
  EXPECT_EQ(c.type, CameraType::perspective);
  EXPECT_FLOAT_EQ(c.yfov, 0.8f);
  EXPECT_FLOAT_EQ(c.aspect_ratio, 1.5f);
  EXPECT_TRUE(std::isinf(c.zfar));
  expect_vec(c.position, {0, 1, 5});
  expect_vec(c.forward(), {0, 0, -1});
  expect_vec(c.up(), {0, 1, 0});
  const Camera& o = scene.cameras[1];
  EXPECT_EQ(o.type, CameraType::orthographic);
  EXPECT_FLOAT_EQ(o.zfar, 10.0f);
  expect_vec(o.forward(), {-1, 0, 0});  // -Z turned 90 degrees about +Y
}

TEST(GltfImport, ImportsMaterialFactorsAndEmissiveStrength) {
  GltfBuilder b;
  b.json["extensionsUsed"] = {"KHR_materials_emissive_strength"};
  b.json["materials"] =
      Json::array({{{"name", "lamp"},
                    {"emissiveFactor", {1, 0.5, 0.25}},
                    {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 8}}}}},
                    {"pbrMetallicRoughness",
                     {{"baseColorFactor", {0.5, 0.25, 1, 0.75}}, {"metallicFactor", 0}, {"roughnessFactor", 0.3}}}},
                   {{"alphaMode", "MASK"}, {"alphaCutoff", 0.3}, {"doubleSided", true}},
                   {{"alphaMode", "BLEND"}}});
  b.add_node({{"mesh", b.add_triangles(unit_triangle(), {}, {}, 0)}});
  const Scene scene = import_ok(b.gltf());
  ASSERT_EQ(scene.materials.size(), 3u);
  const Material& lamp = scene.materials[0];
  EXPECT_EQ(lamp.name, "lamp");
  EXPECT_FLOAT_EQ(lamp.emissive_strength, 8.0f);
  expect_vec(lamp.emission_factor(), {8, 4, 2});
  EXPECT_TRUE(lamp.emissive());
  EXPECT_EQ(lamp.base_color_factor, (Rgba{0.5f, 0.25f, 1.0f, 0.75f}));
  EXPECT_FLOAT_EQ(lamp.metallic_factor, 0.0f);
  EXPECT_FLOAT_EQ(lamp.roughness_factor, 0.3f);
  EXPECT_EQ(lamp.alpha_mode, AlphaMode::opaque);
  EXPECT_FALSE(lamp.double_sided);
  EXPECT_EQ(scene.materials[1].alpha_mode, AlphaMode::mask);
  EXPECT_FLOAT_EQ(scene.materials[1].alpha_cutoff, 0.3f);
  EXPECT_TRUE(scene.materials[1].double_sided);
  EXPECT_EQ(scene.materials[2].alpha_mode, AlphaMode::blend);
  EXPECT_FALSE(scene.materials[2].emissive());
  const SurfacePoint p = surface_point(scene.meshes[0], 0, 0.2f, 0.2f);
  expect_vec(emission(scene, lamp, p), {8, 4, 2});
}

// A 2 x 2 texture: red, green / blue, white with alpha 0 at the bottom right.
std::vector<std::uint8_t> checker_png() {
  return testing::encode_png_rgba(2, 2, {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 0});
}

// One textured triangle whose UVs are (0.25, 0.25), (0.75, 0.25), (0.25, 0.75).
GltfBuilder textured_triangle(const Json& image, int uv_set = 0) {
  GltfBuilder b;
  b.json["images"] = Json::array({image});
  b.json["samplers"] = Json::array({{{"magFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33648}}});
  b.json["textures"] = Json::array({{{"source", 0}, {"sampler", 0}}});
  b.json["materials"] =
      Json::array({{{"alphaMode", "MASK"},
                    {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"texCoord", uv_set}}}}},
                    {"emissiveFactor", {1, 1, 1}},
                    {"emissiveTexture", {{"index", 0}}}}});
  const int uvs = b.add_floats({0.25f, 0.25f, 0.75f, 0.25f, 0.25f, 0.75f}, 2);
  b.add_mesh({{"attributes", {{"POSITION", b.add_floats(unit_triangle(), 3)}, {"TEXCOORD_0", uvs}}}, {"material", 0}});
  b.add_node({{"mesh", 0}});
  return b;
}

void expect_checker(const Scene& scene) {
  ASSERT_EQ(scene.textures.size(), 1u);  // base colour and emissive share the image
  const Material& m = scene.materials[0];
  ASSERT_TRUE(m.base_color_texture.present());
  EXPECT_EQ(m.base_color_texture.sampler.filter, TextureFilter::nearest);
  EXPECT_EQ(m.base_color_texture.sampler.wrap_s, WrapMode::clamp_to_edge);
  EXPECT_EQ(m.base_color_texture.sampler.wrap_t, WrapMode::mirrored_repeat);
  const Mesh& mesh = scene.meshes[0];
  // Corner 0 samples the top-left texel (red), corner 1 the top-right (green), corner 2 blue.
  EXPECT_EQ(base_color(scene, m, surface_point(mesh, 0, 0, 0)), (Rgba{1, 0, 0, 1}));
  EXPECT_EQ(base_color(scene, m, surface_point(mesh, 0, 1, 0)), (Rgba{0, 1, 0, 1}));
  EXPECT_EQ(base_color(scene, m, surface_point(mesh, 0, 0, 1)), (Rgba{0, 0, 1, 1}));
  expect_vec(emission(scene, m, surface_point(mesh, 0, 1, 0)), {0, 1, 0});
  SurfacePoint bottom_right = surface_point(mesh, 0, 0, 0);
  bottom_right.uv[0] = {0.75f, 0.75f};
  EXPECT_TRUE(is_cut_out(scene, m, bottom_right));
  EXPECT_FALSE(is_cut_out(scene, m, surface_point(mesh, 0, 0, 0)));
}

TEST(GltfImport, DecodesEmbeddedExternalAndBufferViewTextures) {
  const auto png = checker_png();
  expect_checker(import_ok(textured_triangle({{"uri", "data:image/png;base64," + testing::base64(png)}}).gltf()));
  // A data URI tinygltf does not recognise (media-type parameter) is decoded by the importer.
  expect_checker(
      import_ok(textured_triangle({{"uri", "data:image/png;name=c.png;base64," + testing::base64(png)}}).gltf()));
  expect_checker(
      import_ok(textured_triangle({{"uri", "tex/checker.png"}}).gltf(), {}, map_reader({{"tex/checker.png", png}})));
  GltfBuilder in_view = textured_triangle({{"mimeType", "image/png"}});
  in_view.json["images"][0]["bufferView"] = in_view.add_view(png.data(), png.size());
  auto glb = import_gltf_from_memory(in_view.glb(), "t.glb", no_resource_reader());
  ASSERT_TRUE(glb.ok()) << glb.error().to_string();
  expect_checker(*glb);
}

TEST(GltfImport, MissingOrBrokenImagesFailStrictlyAndDropTheTextureLeniently) {
  const GltfBuilder missing = textured_triangle({{"uri", "nowhere.png"}});
  auto strict = import_bytes(missing.gltf());
  ASSERT_FALSE(strict.ok());
  EXPECT_EQ(strict.error().element, "images[0].uri");
  EXPECT_NE(strict.error().message.find("cannot read 'nowhere.png'"), std::string::npos);
  ImportOptions lenient;
  lenient.strict = false;
  const Scene scene = import_ok(missing.gltf(), lenient);
  EXPECT_FALSE(scene.materials[0].base_color_texture.present());
  EXPECT_TRUE(has_warning(scene, "material keeps its factors"));

  const GltfBuilder garbage = textured_triangle({{"uri", "data:image/png;base64,iVBORw0KGgoAAAAA"}});
  auto broken = import_bytes(garbage.gltf());
  ASSERT_FALSE(broken.ok());
  EXPECT_EQ(broken.error().element, "images[0]");

  const GltfBuilder bmp = textured_triangle({{"uri", "data:image/bmp;base64,Qk0AAAAA"}});
  auto unsupported = import_bytes(bmp.gltf());
  ASSERT_FALSE(unsupported.ok());
  EXPECT_TRUE(is_unsupported(unsupported.error())) << unsupported.error().to_string();

  ImportOptions no_textures;
  no_textures.decode_textures = false;
  const Scene plain = import_ok(missing.gltf(), no_textures);
  EXPECT_TRUE(plain.textures.empty());
}

// A PNG of only a header declaring width x height (RGBA, 8 bits): enough for its size to be
// read, not to be decoded.
std::vector<std::uint8_t> png_header_only(std::uint32_t width, std::uint32_t height) {
  std::vector<std::uint8_t> b = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
  for (const std::uint32_t v : {width, height}) {
    for (int shift = 24; shift >= 0; shift -= 8) b.push_back(static_cast<std::uint8_t>(v >> shift));
  }
  b.insert(b.end(), {8, 6, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 'I', 'E', 'N', 'D', 0, 0, 0, 0});
  return b;
}

TEST(GltfImport, DecodedTexturesCountAgainstTheMemoryLimitBeforeDecoding) {
  // Two 64 x 64 images, 16 KiB each decoded; the one being decoded counts twice.
  const auto png = testing::encode_png_rgba(64, 64, std::vector<std::uint8_t>(64 * 64 * 4, 200));
  const std::string uri = "data:image/png;base64," + testing::base64(png);
  GltfBuilder two = textured_triangle({{"uri", uri}});
  two.json["images"].push_back({{"uri", uri}});
  two.json["textures"].push_back({{"source", 1}, {"sampler", 0}});
  two.json["materials"][0]["emissiveTexture"]["index"] = 1;
  ImportOptions enough;
  enough.max_texture_bytes = 48 << 10;
  EXPECT_EQ(import_ok(two.gltf(), enough).textures.size(), 2u);

  ImportOptions tight;
  tight.max_texture_bytes = 40 << 10;  // the first fits (32 KiB), the second would need 48 KiB
  tight.strict = false;                // a memory limit fails the lenient import too
  auto refused = import_bytes(two.gltf(), tight);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().kind, ErrorKind::limit);
  EXPECT_EQ(refused.error().element, "images[1]");
  EXPECT_NE(refused.error().message.find("more than the memory limit of 40 KiB"), std::string::npos)
      << refused.error().message;

  // A header declaring 16384 x 8192 (512 MiB decoded) is refused from the header: its pixel data,
  // which is not there, is never decoded.
  const GltfBuilder huge = textured_triangle({{"uri", "data:image/png;base64," + testing::base64(png_header_only(16384, 8192))}});
  ImportOptions limit;
  limit.max_texture_bytes = std::uint64_t{100} << 20;
  auto big = import_bytes(huge.gltf(), limit);
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.error().kind, ErrorKind::limit);
  EXPECT_NE(big.error().message.find("(16384 x 8192) would bring the decoded textures to 1.0 GiB"), std::string::npos)
      << big.error().message;
  // Without the limit the same file reaches the decoder, which finds no image data.
  auto undecodable = import_bytes(huge.gltf());
  ASSERT_FALSE(undecodable.ok());
  EXPECT_NE(undecodable.error().message.find("decoding failed"), std::string::npos) << undecodable.error().message;
}

TEST(GltfImport, MaterialsNeedTheUvSetTheySample) {
  const auto png = checker_png();
  const GltfBuilder b = textured_triangle({{"uri", "data:image/png;base64," + testing::base64(png)}}, 1);
  auto strict = import_bytes(b.gltf());
  ASSERT_FALSE(strict.ok());
  EXPECT_EQ(strict.error().element, "meshes[0].primitives[0].attributes");
  EXPECT_NE(strict.error().message.find("TEXCOORD_1"), std::string::npos);
  ImportOptions lenient;
  lenient.strict = false;
  const Scene scene = import_ok(b.gltf(), lenient);
  EXPECT_EQ(scene.meshes[0].uvs[1].size(), 3u);
}

TEST(GltfImport, WarnsAboutTextureTransforms) {
  const auto png = checker_png();
  GltfBuilder b = textured_triangle({{"uri", "data:image/png;base64," + testing::base64(png)}});
  b.json["extensionsUsed"] = {"KHR_texture_transform"};
  b.json["extensionsRequired"] = {"KHR_texture_transform"};
  b.json["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"]["KHR_texture_transform"] = {
      {"scale", {2, 2}}};
  const Scene scene = import_ok(b.gltf());
  EXPECT_TRUE(
      has_warning(scene, "materials[0].pbrMetallicRoughness.baseColorTexture: KHR_texture_transform is ignored"));
}

TEST(GltfImport, ReadsVertexColoursAndQuantizedAttributes) {
  GltfBuilder b;
  const std::vector<std::int16_t> positions = {0, 0, 0, 32767, 0, 0, 0, 32767, 0};
  const int pv = b.add_view(positions.data(), positions.size() * 2);
  const int pa = b.add_accessor(pv, 5122, 3, "VEC3", true);
  const std::vector<std::uint8_t> colors = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 128};
  const int cv = b.add_view(colors.data(), colors.size());
  const int ca = b.add_accessor(cv, 5121, 3, "VEC4", true);
  b.add_mesh({{"attributes", {{"POSITION", pa}, {"COLOR_0", ca}}}});
  b.add_node({{"mesh", 0}});
  const Scene scene = import_ok(b.gltf());
  expect_vec(scene.meshes[0].positions[1], {1, 0, 0});
  ASSERT_EQ(scene.meshes[0].colors.size(), 3u);
  EXPECT_NEAR(scene.meshes[0].colors[2].a, 128.0f / 255.0f, 1e-6f);
  const Rgba c = base_color(scene, scene.materials[0], surface_point(scene.meshes[0], 0, 1, 0));
  EXPECT_EQ(c, (Rgba{0, 1, 0, 1}));
}

TEST(GltfImport, ReadsSparseAccessors) {
  GltfBuilder b;
  const int positions = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, 3);
  const std::vector<std::uint16_t> idx = {2};
  const std::vector<float> val = {0, 5, 0};
  const int iv = b.add_view(idx.data(), 2);
  const int vv = b.add_view(val.data(), 12);
  b.json["accessors"][positions]["sparse"] = {
      {"count", 1}, {"indices", {{"bufferView", iv}, {"componentType", 5123}}}, {"values", {{"bufferView", vv}}}};
  b.add_mesh({{"attributes", {{"POSITION", positions}}}});
  b.add_node({{"mesh", 0}});
  const Scene scene = import_ok(b.gltf());
  expect_vec(scene.meshes[0].positions[2], {0, 5, 0});
}

TEST(GltfImport, ChoosesTheSceneToImport) {
  GltfBuilder b;
  const int mesh = b.add_triangles(unit_triangle());
  b.json["nodes"] =
      Json::array({{{"mesh", mesh}, {"translation", {1, 0, 0}}}, {{"mesh", mesh}, {"translation", {2, 0, 0}}}});
  b.json["scenes"] = Json::array({{{"nodes", {0}}}, {{"nodes", {1}}}});
  b.json["scene"] = 1;
  Scene scene = import_ok(b.gltf());
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_FLOAT_EQ(scene.bounds.min.x, 2.0f);
  b.json.erase("scene");
  scene = import_ok(b.gltf());
  EXPECT_FLOAT_EQ(scene.bounds.min.x, 1.0f);
  EXPECT_TRUE(has_warning(scene, "scenes[0] is imported"));
  b.json.erase("scenes");
  scene = import_ok(b.gltf());
  EXPECT_EQ(scene.meshes.size(), 2u);
  EXPECT_TRUE(has_warning(scene, "every root node is imported"));
}

TEST(GltfImport, ImportsVolumesFromNodeExtrasWithoutTheirMeshes) {
  GltfBuilder b;
  const int cube = b.add_triangles(unit_triangle());
  const float s45 = std::sqrt(0.5f);
  b.add_node({{"name", "hall"},
              {"mesh", cube},
              {"translation", {1, 2, 3}},
              {"rotation", {0, s45, 0, s45}},
              {"scale", {2, 3, 4}},
              {"extras",
               {{"probekit_volume", true},
                {"probekit_density", {3, 4, 5}},
                {"probekit_priority", 2},
                {"probekit_environment_map", 1},
                {"blender_prop", "kept out of our way"}}}});
  b.add_node({{"name", "yard"},
              {"scale", {5, 1, 1}},
              {"extras", {{"probekit_volume", {{"spacing", 2.5}, {"fade", {1, 0.5, 0.25}}}}}}});
  b.add_node({{"name", "off"}, {"mesh", cube}, {"extras", {{"probekit_volume", false}}}});
  const Scene scene = import_ok(b.gltf());
  ASSERT_EQ(scene.volumes.size(), 2u);
  EXPECT_EQ(scene.meshes.size(), 1u);  // only the disabled volume's cube is geometry
  const VolumeDescription& hall = scene.volumes[0];
  EXPECT_EQ(hall.name, "hall");
  EXPECT_EQ(hall.source, "nodes[0]");
  expect_vec(hall.box.centre, {1, 2, 3});
  expect_vec(hall.box.half_extents, {2, 3, 4});
  expect_vec(to_mat3(hall.box.rotation) * Vec3{1, 0, 0}, {0, 0, -1});
  EXPECT_EQ(hall.density, (ProbeGridDims{3, 4, 5}));
  EXPECT_EQ(hall.priority, 2);
  EXPECT_TRUE(hall.environment_map);
  expect_vec(hall.environment_capture_point, {1, 2, 3});
  expect_vec(hall.fade_distance, {0.5f, 0.5f, 0.5f});
  const VolumeDescription& yard = scene.volumes[1];
  EXPECT_EQ(yard.density, (ProbeGridDims{5, 2, 2}));  // round(10 / 2.5) + 1, round(2 / 2.5) + 1
  expect_vec(yard.fade_distance, {1, 0.5f, 0.25f});
  ASSERT_TRUE(yard.spacing.has_value());
}

TEST(GltfImport, WarnsWhenAVolumeCubeIsNotTheUnitCube) {
  GltfBuilder b;
  const int cube = b.add_triangles({-1, -1, -1, 1, -1, -1, 1, 1, 1});
  b.add_node({{"mesh", cube}, {"scale", {3, 3, 3}}, {"extras", {{"probekit_volume", true}}}});
  b.json["accessors"][0]["min"] = {-1, -1, -1};
  b.json["accessors"][0]["max"] = {1, 1, 1};
  Scene scene = import_ok(b.gltf());
  EXPECT_EQ(scene.report.warning_count(), 0u);
  b.json["accessors"][0]["max"] = {3, 1, 1};  // scaled in Edit Mode
  scene = import_ok(b.gltf());
  EXPECT_TRUE(has_warning(scene, "nodes[0]: the volume's mesh is not the unit cube"));
  ASSERT_EQ(scene.volumes.size(), 1u);
  expect_vec(scene.volumes[0].box.half_extents, {3, 3, 3});  // the node decides, not the mesh
}

TEST(GltfImport, RefusesAVolumeCapturePointBeyondTheWorldLimit) {
  // Embree aborts on rays from 1e19 m; the point is refused where it enters, naming the node.
  for (const double x : {1e19, 1e30, 2e6}) {
    GltfBuilder b;
    b.add_node({{"extras",
                 {{"probekit_volume", true},
                  {"probekit_environment_map", true},
                  {"probekit_environment_capture_point", {x, 0, 0}}}}});
    auto scene = import_bytes(b.gltf(), {}, no_resource_reader());
    ASSERT_FALSE(scene.ok()) << x;
    EXPECT_EQ(scene.error().kind, ErrorKind::malformed);
    EXPECT_EQ(scene.error().element, "nodes[0].extras.probekit_environment_capture_point") << scene.error().to_string();
  }
}

TEST(GltfImport, MirroredAndShearedVolumeNodesGiveProperBoxes) {
  GltfBuilder b;
  b.add_node({{"scale", {-2, 1, 1}}, {"extras", {{"probekit_volume", 1}, {"probekit_density", 2}}}});
  b.add_node({{"matrix", {1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}, {"extras", {{"probekit_volume", true}}}});
  const Scene scene = import_ok(b.gltf());
  ASSERT_EQ(scene.volumes.size(), 2u);
  expect_vec(scene.volumes[0].box.half_extents, {2, 1, 1});
  const Mat3 r = to_mat3(scene.volumes[0].box.rotation);
  EXPECT_NEAR(determinant(r), 1.0f, 1e-5f);
  EXPECT_TRUE(has_warning(scene, "nodes[1]: the volume's transform has shear"));
}

TEST(GltfImport, ReadsFilesWithTheirExternalResources) {
  probekit::testing::ScratchDir dir("probekit-gltf");
  GltfBuilder b;
  b.add_node({{"mesh", b.add_triangles(unit_triangle())}});
  std::filesystem::create_directories(dir / "data");
  auto write = [](const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  };
  write(dir / "data" / "tri.bin", b.bin);
  write(dir / "scene.gltf", b.gltf_external("data/tri.bin"));
  auto scene = import_gltf(dir / "scene.gltf");
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  EXPECT_EQ(scene->source, (dir / "scene.gltf").string());
  EXPECT_EQ(scene->triangle_count(), 1u);
  // A reference out of the folder is refused unless allowed.
  std::filesystem::create_directories(dir / "sub");
  write(dir / "sub" / "scene.gltf", b.gltf_external("../data/tri.bin"));
  auto escaped = import_gltf(dir / "sub" / "scene.gltf");
  ASSERT_FALSE(escaped.ok());
  EXPECT_EQ(escaped.error().element, "buffers[0].uri");
  ImportOptions allow;
  allow.allow_paths_outside_folder = true;
  EXPECT_TRUE(import_gltf(dir / "sub" / "scene.gltf", allow).ok());
  // Folders, missing files, and external names that are folders.
  auto top = import_gltf(dir.path());
  ASSERT_FALSE(top.ok());
  EXPECT_EQ(top.error().kind, ErrorKind::io);
  auto none = import_gltf(dir / "none.gltf");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().kind, ErrorKind::io);
  EXPECT_EQ(none.error().file, (dir / "none.gltf").string());
  write(dir / "folder.gltf", b.gltf_external("data"));
  auto folder = import_gltf(dir / "folder.gltf");
  ASSERT_FALSE(folder.ok());
  EXPECT_EQ(folder.error().kind, ErrorKind::io);
  EXPECT_EQ(folder.error().element, "buffers[0].uri");
  ImportOptions tiny;
  tiny.max_file_bytes = 10;
  auto big = import_gltf(dir / "scene.gltf", tiny);
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.error().kind, ErrorKind::limit);
}

}  // namespace
}  // namespace probekit::scene
