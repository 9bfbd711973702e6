// Every way a glTF file can be refused: each case breaks one thing in a valid file and checks
// that the import fails with an Error naming the file, the element and the reason (and that
// "unsupported" and "malformed" are told apart). Then containers cut at every length and
// randomly damaged files, which must fail cleanly or import, never crash.
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "gltf_test_builder.h"
#include "probekit/scene/gltf_import.h"

namespace probekit::scene {
namespace {

using testing::GltfBuilder;
using testing::import_bytes;
using testing::Json;
using testing::map_reader;

// A valid file that uses most features: an indexed triangle with normals and UVs, a material,
// a light, a camera, a texture and a volume.
GltfBuilder base_file() {
  GltfBuilder b;
  const int positions = b.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, 3);
  const int normals = b.add_floats({0, 0, 1, 0, 0, 1, 0, 0, 1}, 3);
  const int uvs = b.add_floats({0, 0, 1, 0, 0, 1}, 2);
  const int indices = b.add_indices16({0, 1, 2});
  b.add_mesh({{"attributes", {{"POSITION", positions}, {"NORMAL", normals}, {"TEXCOORD_0", uvs}}},
              {"indices", indices},
              {"material", 0}});
  b.json["materials"] = Json::array({{{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}}}}}});
  b.json["samplers"] = Json::array({Json::object()});
  b.json["textures"] = Json::array({{{"sampler", 0}}});
  b.json["cameras"] =
      Json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 1.0}, {"znear", 0.1}, {"zfar", 100}}}}});
  b.json["extensionsUsed"] = {"KHR_lights_punctual"};
  b.json["extensions"]["KHR_lights_punctual"]["lights"] =
      Json::array({{{"type", "spot"}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}}}}});
  b.add_node({{"mesh", 0}, {"children", {1}}});
  b.add_node({{"camera", 0}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}}, false);
  b.add_node({{"extras", {{"probekit_volume", true}, {"probekit_density", 2}}}});
  return b;
}

struct Case {
  const char* name;
  std::function<void(GltfBuilder&)> change;
  const char* element;  // expected Error::element (exact)
  ErrorKind kind;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

// External files the cases can point buffer 0 at: the right bytes, too few, too many.
ResourceReader files_for(const GltfBuilder& b) {
  std::vector<std::uint8_t> longer = b.bin;
  longer.resize(b.bin.size() + 8, 0);
  return map_reader({{"exact.bin", b.bin}, {"short.bin", {b.bin.begin(), b.bin.begin() + 3}}, {"long.bin", longer}});
}

// Buffer 0 moved to an external file (byteLength unchanged, so the views still fit).
void external(GltfBuilder& b, const std::string& uri) {
  b.json["buffers"] = Json::array({{{"uri", uri}, {"byteLength", b.bin.size()}}});
}

class GltfErrors : public ::testing::TestWithParam<Case> {};

TEST(GltfErrorsBase, TheBaseFileImports) {
  auto scene = import_bytes(base_file().gltf());
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  EXPECT_EQ(scene->meshes.size(), 1u);
  EXPECT_EQ(scene->lights.size(), 1u);
  EXPECT_EQ(scene->cameras.size(), 1u);
  EXPECT_EQ(scene->volumes.size(), 1u);
}

TEST_P(GltfErrors, FailsNamingTheElement) {
  const Case& c = GetParam();
  GltfBuilder b = base_file();
  c.change(b);
  auto scene = import_bytes(b.gltf(), {}, files_for(b), "broken.gltf");
  ASSERT_FALSE(scene.ok()) << c.name << " imported";
  const Error& e = scene.error();
  EXPECT_EQ(e.file, "broken.gltf");
  EXPECT_EQ(e.element, c.element) << e.to_string();
  EXPECT_EQ(e.kind, c.kind) << e.to_string();
  EXPECT_EQ(is_unsupported(e), c.kind == ErrorKind::unsupported) << e.to_string();
}

Json& node(GltfBuilder& b, int i) { return b.json["nodes"][i]; }
Json& prim(GltfBuilder& b) { return b.json["meshes"][0]["primitives"][0]; }

const Case kCases[] = {
    // Document level.
    {"asset_missing", [](GltfBuilder& b) { b.json.erase("asset"); }, "", ErrorKind::malformed},
    {"version_1", [](GltfBuilder& b) { b.json["asset"]["version"] = "1.0"; }, "asset.version", ErrorKind::unsupported},
    {"version_garbage", [](GltfBuilder& b) { b.json["asset"]["version"] = "two"; }, "asset.version",
     ErrorKind::malformed},
    {"min_version", [](GltfBuilder& b) { b.json["asset"]["minVersion"] = "2.1"; }, "asset.minVersion",
     ErrorKind::unsupported},
    {"required_extension",
     [](GltfBuilder& b) {
       b.json["extensionsUsed"].push_back("KHR_texture_basisu");
       b.json["extensionsRequired"] = {"KHR_texture_basisu"};
     },
     "extensionsRequired[0]", ErrorKind::unsupported},
    {"required_not_used", [](GltfBuilder& b) { b.json["extensionsRequired"] = {"KHR_materials_emissive_strength"}; },
     "extensionsRequired[0]", ErrorKind::malformed},
    {"extensions_not_strings", [](GltfBuilder& b) { b.json["extensionsUsed"] = {1}; }, "extensionsUsed[0]",
     ErrorKind::malformed},
    {"meshes_object", [](GltfBuilder& b) { b.json["meshes"] = Json::object(); }, "meshes", ErrorKind::malformed},
    {"node_not_object", [](GltfBuilder& b) { node(b, 0) = 3; }, "nodes[0]", ErrorKind::malformed},
    {"scene_out_of_range", [](GltfBuilder& b) { b.json["scene"] = 4; }, "scene", ErrorKind::malformed},
    {"scene_name_number", [](GltfBuilder& b) { b.json["scenes"][0]["name"] = 42; }, "scenes[0].name",
     ErrorKind::malformed},
    // Buffers, views, accessors.
    {"buffer_no_length",
     [](GltfBuilder& b) {
       b.json["buffers"] = Json::array({{{"uri", "exact.bin"}}});
     },
     "buffers[0]", ErrorKind::malformed},
    {"external_buffer_missing", [](GltfBuilder& b) { external(b, "gone.bin"); }, "buffers[0].uri", ErrorKind::io},
    {"external_buffer_short", [](GltfBuilder& b) { external(b, "short.bin"); }, "buffers[0]", ErrorKind::malformed},
    {"external_buffer_long", [](GltfBuilder& b) { external(b, "long.bin"); }, "buffers[0]", ErrorKind::malformed},
    {"buffer_uri_http", [](GltfBuilder& b) { external(b, "http://x.org/a.bin"); }, "buffers[0].uri",
     ErrorKind::unsupported},
    {"buffer_uri_escapes", [](GltfBuilder& b) { external(b, "../../etc/a.bin"); }, "buffers[0].uri",
     ErrorKind::malformed},
    {"buffer_data_uri_size",
     [](GltfBuilder& b) {
       b.json["buffers"] =
           Json::array({{{"uri", "data:application/octet-stream;base64,AAAA"}, {"byteLength", b.bin.size()}}});
     },
     "buffers[0].uri", ErrorKind::malformed},
    {"buffer_data_uri_invalid",
     [](GltfBuilder& b) {
       b.json["buffers"] =
           Json::array({{{"uri", "data:application/octet-stream;base64,AA*A"}, {"byteLength", b.bin.size()}}});
     },
     "buffers[0].uri", ErrorKind::malformed},
    {"buffer_no_uri_in_gltf",
     [](GltfBuilder& b) {
       b.json["buffers"] = Json::array({{{"byteLength", b.bin.size()}}});
     },
     "buffers[0]", ErrorKind::malformed},
    {"view_out_of_buffer", [](GltfBuilder& b) { b.json["bufferViews"][0]["byteLength"] = 1000; }, "bufferViews[0]",
     ErrorKind::malformed},
    {"view_offset_overflow", [](GltfBuilder& b) { b.json["bufferViews"][0]["byteOffset"] = 18446744073709551615ull; },
     "bufferViews[0]", ErrorKind::malformed},
    {"view_bad_buffer", [](GltfBuilder& b) { b.json["bufferViews"][0]["buffer"] = 3; }, "bufferViews[0].buffer",
     ErrorKind::malformed},
    {"view_stride_odd", [](GltfBuilder& b) { b.json["bufferViews"][0]["byteStride"] = 6; }, "bufferViews[0].byteStride",
     ErrorKind::malformed},
    {"view_stride_small", [](GltfBuilder& b) { b.json["bufferViews"][0]["byteStride"] = 4; },
     "meshes[0].primitives[0].attributes.POSITION", ErrorKind::malformed},
    {"accessor_past_view", [](GltfBuilder& b) { b.json["accessors"][0]["count"] = 4; },
     "meshes[0].primitives[0].attributes.POSITION", ErrorKind::malformed},
    {"accessor_offset_past_view", [](GltfBuilder& b) { b.json["accessors"][3]["byteOffset"] = 4; },
     "meshes[0].primitives[0].indices", ErrorKind::malformed},
    {"accessor_bad_view", [](GltfBuilder& b) { b.json["accessors"][0]["bufferView"] = 17; }, "accessors[0].bufferView",
     ErrorKind::malformed},
    {"accessor_component", [](GltfBuilder& b) { b.json["accessors"][0]["componentType"] = 5130; },
     "accessors[0].componentType", ErrorKind::malformed},
    {"accessor_type", [](GltfBuilder& b) { b.json["accessors"][0]["type"] = "VEC5"; }, "accessors[0].type",
     ErrorKind::malformed},
    {"accessor_count_zero", [](GltfBuilder& b) { b.json["accessors"][0]["count"] = 0; }, "accessors[0].count",
     ErrorKind::malformed},
    {"accessor_count_negative", [](GltfBuilder& b) { b.json["accessors"][0]["count"] = -3; }, "accessors[0].count",
     ErrorKind::malformed},
    {"position_vec2", [](GltfBuilder& b) { b.json["accessors"][0]["type"] = "VEC2"; },
     "meshes[0].primitives[0].attributes.POSITION", ErrorKind::malformed},
    {"indices_float", [](GltfBuilder& b) { b.json["accessors"][3]["componentType"] = 5126; },
     "meshes[0].primitives[0].indices", ErrorKind::malformed},
    {"normal_count", [](GltfBuilder& b) { b.json["accessors"][1]["count"] = 2; },
     "meshes[0].primitives[0].attributes.NORMAL", ErrorKind::malformed},
    {"sparse_index_out_of_range",
     [](GltfBuilder& b) {
       b.json["accessors"][0]["sparse"] = {
           {"count", 1}, {"indices", {{"bufferView", 3}, {"componentType", 5123}}}, {"values", {{"bufferView", 0}}}};
       b.json["accessors"][0]["count"] = 3;
       b.json["bufferViews"][3]["byteLength"] = 2;
       b.bin[b.json["bufferViews"][3]["byteOffset"].get<std::size_t>()] = 9;  // sparse index 9 of 3
     },
     "meshes[0].primitives[0].attributes.POSITION", ErrorKind::malformed},
    {"sparse_count_too_big",
     [](GltfBuilder& b) {
       b.json["accessors"][0]["sparse"] = {
           {"count", 5}, {"indices", {{"bufferView", 3}, {"componentType", 5123}}}, {"values", {{"bufferView", 0}}}};
     },
     "accessors[0].sparse.count", ErrorKind::malformed},
    // Meshes.
    {"primitives_object",
     [](GltfBuilder& b) {
       b.json["meshes"][0]["primitives"] = {{"not an array", 1}};
     },
     "meshes[0].primitives", ErrorKind::malformed},
    {"primitives_empty", [](GltfBuilder& b) { b.json["meshes"][0]["primitives"] = Json::array(); },
     "meshes[0].primitives", ErrorKind::malformed},
    {"indices_string", [](GltfBuilder& b) { prim(b)["indices"] = "3"; }, "meshes[0].primitives[0].indices",
     ErrorKind::malformed},
    {"indices_out_of_range", [](GltfBuilder& b) { prim(b)["indices"] = 40; }, "meshes[0].primitives[0].indices",
     ErrorKind::malformed},
    {"attribute_bad", [](GltfBuilder& b) { prim(b)["attributes"]["NORMAL"] = 99; },
     "meshes[0].primitives[0].attributes.NORMAL", ErrorKind::malformed},
    {"mode_bad", [](GltfBuilder& b) { prim(b)["mode"] = 7; }, "meshes[0].primitives[0].mode", ErrorKind::malformed},
    {"material_bad", [](GltfBuilder& b) { prim(b)["material"] = 5; }, "meshes[0].primitives[0].material",
     ErrorKind::malformed},
    {"no_position", [](GltfBuilder& b) { prim(b)["attributes"].erase("POSITION"); },
     "meshes[0].primitives[0].attributes", ErrorKind::malformed},
    {"index_past_vertices",
     [](GltfBuilder& b) { b.bin[b.json["bufferViews"][3]["byteOffset"].get<std::size_t>()] = 3; },
     "meshes[0].primitives[0].indices", ErrorKind::malformed},
    {"triangles_not_multiple_of_3", [](GltfBuilder& b) { b.json["accessors"][3]["count"] = 2; },
     "meshes[0].primitives[0].indices", ErrorKind::malformed},
    // Nodes and scenes.
    {"node_cycle", [](GltfBuilder& b) { node(b, 1)["children"] = {0}; }, "nodes[0]", ErrorKind::malformed},
    {"node_self_child", [](GltfBuilder& b) { node(b, 2)["children"] = {2}; }, "nodes[2].children[0]",
     ErrorKind::malformed},
    {"node_two_parents", [](GltfBuilder& b) { node(b, 2)["children"] = {1}; }, "nodes[2].children[0]",
     ErrorKind::malformed},
    {"scene_lists_child", [](GltfBuilder& b) { b.json["scenes"][0]["nodes"].push_back(1); }, "scenes[0].nodes[2]",
     ErrorKind::malformed},
    {"scene_repeats_node", [](GltfBuilder& b) { b.json["scenes"][0]["nodes"].push_back(0); }, "scenes[0].nodes",
     ErrorKind::malformed},
    {"matrix_and_trs",
     [](GltfBuilder& b) {
       node(b, 0)["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
       node(b, 0)["scale"] = {1, 1, 1};
     },
     "nodes[0]", ErrorKind::malformed},
    {"matrix_short",
     [](GltfBuilder& b) {
       node(b, 0)["matrix"] = {1, 0, 0};
     },
     "nodes[0].matrix", ErrorKind::malformed},
    {"rotation_not_unit",
     [](GltfBuilder& b) {
       node(b, 0)["rotation"] = {0, 0, 0, 2};
     },
     "nodes[0].rotation", ErrorKind::malformed},
    {"rotation_zero",
     [](GltfBuilder& b) {
       node(b, 0)["rotation"] = {0, 0, 0, 0};
     },
     "nodes[0].rotation", ErrorKind::malformed},
    {"translation_huge",
     [](GltfBuilder& b) {
       node(b, 0)["translation"] = {1e300, 0, 0};
     },
     "nodes[0].translation[0]", ErrorKind::malformed},
    {"light_ref_bad", [](GltfBuilder& b) { node(b, 1)["extensions"]["KHR_lights_punctual"]["light"] = 2; },
     "nodes[1].extensions.KHR_lights_punctual.light", ErrorKind::malformed},
    {"instancing_bad_accessor",
     [](GltfBuilder& b) { node(b, 0)["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]["TRANSLATION"] = 30; },
     "nodes[0].extensions.EXT_mesh_gpu_instancing.attributes.TRANSLATION", ErrorKind::malformed},
    {"instancing_wrong_type",
     [](GltfBuilder& b) { node(b, 0)["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]["TRANSLATION"] = 2; },
     "nodes[0].extensions.EXT_mesh_gpu_instancing.attributes.TRANSLATION", ErrorKind::malformed},
    // Materials, textures, images, samplers.
    {"base_color_range",
     [](GltfBuilder& b) {
       b.json["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {2, 0, 0, 1};
     },
     "materials[0].pbrMetallicRoughness.baseColorFactor[0]", ErrorKind::malformed},
    {"alpha_mode", [](GltfBuilder& b) { b.json["materials"][0]["alphaMode"] = "SOMETIMES"; }, "materials[0].alphaMode",
     ErrorKind::malformed},
    {"double_sided_string", [](GltfBuilder& b) { b.json["materials"][0]["doubleSided"] = "yes"; },
     "materials[0].doubleSided", ErrorKind::malformed},
    {"emissive_strength_negative",
     [](GltfBuilder& b) {
       b.json["materials"][0]["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = -1;
     },
     "materials[0].extensions.KHR_materials_emissive_strength.emissiveStrength", ErrorKind::malformed},
    {"texture_info_no_index", [](GltfBuilder& b) { b.json["materials"][0]["emissiveTexture"] = Json::object(); },
     "materials[0].emissiveTexture", ErrorKind::malformed},
    {"texture_info_bad_index",
     [](GltfBuilder& b) {
       b.json["materials"][0]["emissiveTexture"] = {{"index", 4}};
     },
     "materials[0].emissiveTexture.index", ErrorKind::malformed},
    {"texture_source_bad", [](GltfBuilder& b) { b.json["textures"][0]["source"] = 0; }, "textures[0].source",
     ErrorKind::malformed},
    {"sampler_wrap", [](GltfBuilder& b) { b.json["samplers"][0]["wrapS"] = 1; }, "samplers[0].wrapS",
     ErrorKind::malformed},
    {"image_both",
     [](GltfBuilder& b) {
       b.json["images"] = Json::array({{{"uri", "a.png"}, {"bufferView", 0}}});
     },
     "images[0]", ErrorKind::malformed},
    {"image_bad_base64",
     [](GltfBuilder& b) {
       b.json["images"] = Json::array({{{"uri", "data:image/png;base64,iVBOR!w0KGgo"}}});
     },
     "images[0].uri", ErrorKind::malformed},
    {"image_empty_data_uri",
     [](GltfBuilder& b) {
       b.json["images"] = Json::array({{{"uri", "data:image/png;base64,"}}});
     },
     "images[0].uri", ErrorKind::malformed},
    {"image_missing_file",
     [](GltfBuilder& b) {
       b.json["images"] = Json::array({{{"uri", "a.png"}}});
       b.json["textures"][0]["source"] = 0;
       b.json["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
     },
     "images[0].uri", ErrorKind::io},
    {"image_view_not_an_image",
     [](GltfBuilder& b) {
       b.json["images"] = Json::array({{{"bufferView", 0}, {"mimeType", "image/png"}}});
       b.json["textures"][0]["source"] = 0;
       b.json["materials"][0]["emissiveTexture"] = {{"index", 0}};
     },
     "images[0]", ErrorKind::unsupported},
    // Cameras and lights.
    {"camera_zfar", [](GltfBuilder& b) { b.json["cameras"][0]["perspective"]["zfar"] = 0.05; },
     "cameras[0].perspective", ErrorKind::malformed},
    {"camera_no_yfov", [](GltfBuilder& b) { b.json["cameras"][0]["perspective"].erase("yfov"); },
     "cameras[0].perspective", ErrorKind::malformed},
    {"camera_type", [](GltfBuilder& b) { b.json["cameras"][0]["type"] = "fisheye"; }, "cameras[0].type",
     ErrorKind::malformed},
    {"light_type", [](GltfBuilder& b) { b.json["extensions"]["KHR_lights_punctual"]["lights"][0]["type"] = "area"; },
     "extensions.KHR_lights_punctual.lights[0].type", ErrorKind::malformed},
    {"light_cone",
     [](GltfBuilder& b) { b.json["extensions"]["KHR_lights_punctual"]["lights"][0]["spot"]["innerConeAngle"] = 0.7; },
     "extensions.KHR_lights_punctual.lights[0].spot", ErrorKind::malformed},
    {"light_negative",
     [](GltfBuilder& b) { b.json["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"] = -2; },
     "extensions.KHR_lights_punctual.lights[0].intensity", ErrorKind::malformed},
    {"light_mode",
     [](GltfBuilder& b) {
       node(b, 1)["extras"] = {{"probekit_light", true}};
     },
     "nodes[1].extras.probekit_light", ErrorKind::malformed},
    // Volumes.
    {"volume_unknown_field", [](GltfBuilder& b) { node(b, 2)["extras"]["probekit_densty"] = 3; },
     "nodes[2].extras.probekit_densty", ErrorKind::malformed},
    {"volume_without_marker", [](GltfBuilder& b) { node(b, 2)["extras"].erase("probekit_volume"); },
     "nodes[2].extras.probekit_density", ErrorKind::malformed},
    {"volume_both_density_and_spacing", [](GltfBuilder& b) { node(b, 2)["extras"]["probekit_spacing"] = 1; },
     "nodes[2].extras", ErrorKind::malformed},
    {"volume_fade_too_wide", [](GltfBuilder& b) { node(b, 2)["extras"]["probekit_fade"] = 2; }, "nodes[2]",
     ErrorKind::malformed},
    {"volume_density_zero",
     [](GltfBuilder& b) {
       node(b, 2)["extras"]["probekit_density"] = {2, 0, 2};
     },
     "nodes[2].extras.probekit_density", ErrorKind::malformed},
    {"volume_flat",
     [](GltfBuilder& b) {
       node(b, 2)["scale"] = {1, 0, 1};
     },
     "nodes[2]", ErrorKind::malformed},
    {"volume_marker_string", [](GltfBuilder& b) { node(b, 2)["extras"]["probekit_volume"] = "yes"; },
     "nodes[2].extras.probekit_volume", ErrorKind::malformed},
    {"volume_too_many_probes", [](GltfBuilder& b) { node(b, 2)["extras"]["probekit_density"] = 4096; }, "nodes[2]",
     ErrorKind::limit},
};

INSTANTIATE_TEST_SUITE_P(Cases, GltfErrors, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& param) { return std::string(param.param.name); });

// The same cases in lenient mode: the repairable ones import, all others still fail.
TEST(GltfErrorsLenient, RepairableViolationsImportWithWarnings) {
  ImportOptions lenient;
  lenient.strict = false;
  const std::vector<std::string> repairable = {
      "required_not_used",  "external_buffer_long",   "matrix_and_trs", "rotation_not_unit",
      "base_color_range",   "index_past_vertices",    "no_position",    "triangles_not_multiple_of_3",
      "image_missing_file", "image_view_not_an_image"};
  for (const Case& c : kCases) {
    GltfBuilder b = base_file();
    c.change(b);
    auto scene = import_bytes(b.gltf(), lenient, files_for(b));
    const bool expect_ok = std::find(repairable.begin(), repairable.end(), c.name) != repairable.end();
    EXPECT_EQ(scene.ok(), expect_ok) << c.name << ": " << (scene.ok() ? "imported" : scene.error().to_string());
    if (scene.ok()) {
      EXPECT_GT(scene->report.warning_count(), 0u) << c.name;
      EXPECT_TRUE(validate_scene(*scene).ok()) << c.name;
    }
  }
}

TEST(GltfContainer, RefusesWhatIsNotGltf) {
  for (const std::string text : {"", "hello", "[1, 2]", "{", "\"asset\""}) {
    auto r = import_bytes(testing::to_bytes(text), {}, no_resource_reader(), "x.gltf");
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_EQ(r.error().file, "x.gltf");
    EXPECT_FALSE(is_unsupported(r.error()));
  }
  auto deep = import_bytes(testing::to_bytes(std::string(100000, '[') + std::string(100000, ']')));
  ASSERT_FALSE(deep.ok());
  EXPECT_NE(deep.error().message.find("nests 100000 levels"), std::string::npos);
  auto deep_extras = base_file();
  Json nested = 1;
  for (int i = 0; i < 200; ++i) nested = Json::array({nested});
  deep_extras.json["nodes"][0]["extras"] = nested;
  EXPECT_FALSE(import_bytes(deep_extras.gltf()).ok());
}

TEST(GltfContainer, ChecksTheGlbContainer) {
  const std::vector<std::uint8_t> good = base_file().glb();
  ASSERT_TRUE(import_gltf_from_memory(good, "a.glb", no_resource_reader()).ok());
  auto with = [&](std::size_t offset, std::uint32_t value) {
    std::vector<std::uint8_t> v = good;
    for (int k = 0; k < 4; ++k) v[offset + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(value >> (8 * k));
    return import_gltf_from_memory(v, "a.glb", no_resource_reader());
  };
  auto version = with(4, 1);
  ASSERT_FALSE(version.ok());
  EXPECT_TRUE(is_unsupported(version.error()));
  EXPECT_EQ(version.error().element, "GLB header");
  EXPECT_NE(with(8, static_cast<std::uint32_t>(good.size() - 4)).error().message.find("trailing"), std::string::npos);
  EXPECT_NE(with(8, static_cast<std::uint32_t>(good.size() + 4)).error().message.find("truncated"), std::string::npos);
  EXPECT_NE(with(12, 7).error().message.find("multiple of 4"), std::string::npos);
  EXPECT_NE(with(16, 0x12345678).error().message.find("not a JSON chunk"), std::string::npos);
  EXPECT_NE(with(12, 0x7FFFFFF0).error().message.find("runs past the end"), std::string::npos);
}

TEST(GltfContainer, ChecksTheGlbBinChunkAgainstTheBuffer) {
  GltfBuilder b = base_file();
  std::vector<std::uint8_t> glb = b.glb();
  // Tell buffer 0 it is longer than the BIN chunk by editing the JSON in place (same length).
  const std::string json(glb.begin() + 20, glb.begin() + 20 + static_cast<std::ptrdiff_t>(glb[12] | (glb[13] << 8)));
  const std::string from = "\"byteLength\":" + std::to_string(b.bin.size()) + "}]";
  const std::string to = "\"byteLength\":" + std::to_string(b.bin.size() + 8) + "}]";
  ASSERT_NE(json.find(from), std::string::npos);
  ASSERT_EQ(from.size(), to.size());
  std::string edited = json;
  edited.replace(edited.find(from), from.size(), to);
  std::copy(edited.begin(), edited.end(), glb.begin() + 20);
  auto r = import_gltf_from_memory(glb, "a.glb", no_resource_reader());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().element, "buffers[0]");
  EXPECT_NE(r.error().message.find("exceeds the GLB BIN chunk"), std::string::npos);
}

TEST(GltfContainer, SkipsUnknownGlbChunks) {
  GltfBuilder b;  // no buffers: JSON chunk, then a chunk of an unknown type
  b.json["nodes"] = Json::array({Json::object()});
  std::vector<std::uint8_t> glb = b.glb();
  const std::vector<std::uint8_t> extra = {4, 0, 0, 0, 'X', 'Y', 'Z', 'W', 1, 2, 3, 4};
  glb.insert(glb.end(), extra.begin(), extra.end());
  const auto total = static_cast<std::uint32_t>(glb.size());
  for (int k = 0; k < 4; ++k) glb[8 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(total >> (8 * k));
  auto r = import_gltf_from_memory(glb, "x.glb", no_resource_reader());
  ASSERT_TRUE(r.ok()) << r.error().to_string();
}

// Every prefix of a valid .glb and .gltf, and single-byte damage at many offsets: the importer
// must return (an Error or a Scene) without crashing. Run under ASan by the asan preset.
TEST(GltfContainer, SurvivesTruncationAndDamage) {
  const GltfBuilder b = base_file();
  const std::vector<std::vector<std::uint8_t>> files = {b.glb(), b.gltf()};
  std::mt19937 rng(12345);
  for (const auto& file : files) {
    for (std::size_t n = 0; n < file.size(); n += (file.size() > 1500 ? 3 : 1)) {
      std::vector<std::uint8_t> cut(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(n));
      auto r = import_bytes(cut, {}, no_resource_reader(), "cut");
      EXPECT_FALSE(r.ok()) << n;
      if (!r.ok()) {
        EXPECT_FALSE(r.error().message.empty());
      }
    }
    for (int trial = 0; trial < 400; ++trial) {
      std::vector<std::uint8_t> bad = file;
      const int flips = 1 + trial % 3;
      for (int f = 0; f < flips; ++f) {
        bad[std::uniform_int_distribution<std::size_t>(0, bad.size() - 1)(rng)] =
            static_cast<std::uint8_t>(std::uniform_int_distribution<int>(0, 255)(rng));
      }
      ImportOptions options;
      options.strict = trial % 2 == 0;
      auto r = import_bytes(bad, options, no_resource_reader(), "bad");
      if (r.ok()) {
        EXPECT_TRUE(validate_scene(*r).ok()) << validate_scene(*r).error().to_string();
      }
    }
  }
}

}  // namespace
}  // namespace probekit::scene
