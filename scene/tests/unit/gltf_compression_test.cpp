// Compressed glTF in the importer: EXT_meshopt_compression buffer views, KHR_draco_mesh_compression
// primitives, EXT_texture_webp images and the KHR_materials_pbrSpecularGlossiness fallback.
//
// The compressed files are made here with the encoders of the same libraries (meshoptimizer's
// meshopt_encode*, Draco's Encoder, libwebp's lossless encoder) from known meshes and images, so
// every decoded value is compared with what went in. Corrupt variants (truncated streams, bad
// counts and strides, ranges outside their buffers) must give an Error naming the file and the
// element, never a crash.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <dlfcn.h>
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <gtest/gtest.h>
#include <meshoptimizer.h>
#include <stb_image.h>
#include <webp/encode.h>

#include "gltf_test_builder.h"
#include "probekit/scene/image_decode.h"

namespace probekit::scene {
namespace {

using testing::GltfBuilder;
using testing::import_bytes;
using testing::Json;

// ---- shared helpers ----------------------------------------------------------------------

// A 3 x 3 grid of vertices in the z = 0 plane (8 triangles, counter-clockwise from +z).
std::vector<float> grid_positions() {
  std::vector<float> p;
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 3; ++x) p.insert(p.end(), {0.5f * static_cast<float>(x), 0.25f * static_cast<float>(y), 0.0f});
  }
  return p;
}
std::vector<std::uint32_t> grid_indices() {
  std::vector<std::uint32_t> t;
  for (std::uint32_t y = 0; y < 2; ++y) {
    for (std::uint32_t x = 0; x < 2; ++x) {
      const std::uint32_t a = 3 * y + x;
      t.insert(t.end(), {a, a + 1, a + 4, a, a + 4, a + 3});
    }
  }
  return t;
}

// The triangles of a mesh as position triples, each rotated to start at its smallest corner
// (a decoder may rotate a triangle's corners, keeping its winding), sorted.
using Corner = std::array<float, 3>;
using Triangle = std::array<Corner, 3>;
std::vector<Triangle> triangles_of(const std::vector<Corner>& positions, const std::vector<std::uint32_t>& indices) {
  std::vector<Triangle> out;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    Triangle tri{positions[indices[t]], positions[indices[t + 1]], positions[indices[t + 2]]};
    const auto first = std::min_element(tri.begin(), tri.end()) - tri.begin();
    std::rotate(tri.begin(), tri.begin() + first, tri.end());
    out.push_back(tri);
  }
  std::sort(out.begin(), out.end());
  return out;
}
std::vector<Corner> corners(const std::vector<float>& flat) {
  std::vector<Corner> out;
  for (std::size_t i = 0; i + 2 < flat.size(); i += 3) out.push_back({flat[i], flat[i + 1], flat[i + 2]});
  return out;
}
std::vector<Corner> corners(const std::vector<Vec3>& positions) {
  std::vector<Corner> out;
  for (const Vec3& p : positions) out.push_back({p.x, p.y, p.z});
  return out;
}

void expect_error(const Result<Scene>& scene, const std::string& element, ErrorKind kind = ErrorKind::malformed) {
  ASSERT_FALSE(scene.ok()) << "imported";
  EXPECT_EQ(scene.error().file, "test.glb") << scene.error().to_string();
  EXPECT_EQ(scene.error().element, element) << scene.error().to_string();
  EXPECT_EQ(scene.error().kind, kind) << scene.error().to_string();
  EXPECT_FALSE(scene.error().message.empty());
}

Result<Scene> import_glb(const GltfBuilder& b, const ImportOptions& options = {}) {
  return import_bytes(b.glb(), options, no_resource_reader(), "test.glb");
}

// ---- linking ------------------------------------------------------------------------------

// Debian's libdraco.so exports a stb_image of its own; the scene's PNG/JPEG decoding is written
// against the one probekit::io compiles (its zeroed allocations, the 2.27 checks in
// image_decode.cpp). This program links Draco directly, so a wrong link order would show here.
TEST(GltfCompressionLinking, StbImageComesFromProbekitIoNotFromDraco) {
  Dl_info info{};
  ASSERT_NE(dladdr(reinterpret_cast<void*>(&stbi_load_from_memory), &info), 0);
  ASSERT_NE(info.dli_fname, nullptr);
  EXPECT_EQ(std::string(info.dli_fname).find("draco"), std::string::npos) << info.dli_fname;
}

// ---- EXT_meshopt_compression -------------------------------------------------------------

// A GLB whose buffer 0 (the BIN chunk) holds meshopt streams and buffer 1 is a fallback buffer
// without data that the compressed views decode into.
class MeshoptFile {
 public:
  GltfBuilder b;

  MeshoptFile() {
    b.json["extensionsUsed"] = {"EXT_meshopt_compression"};
    b.json["extensionsRequired"] = {"EXT_meshopt_compression"};
  }

  // A compressed view of `count` elements of `stride` bytes; returns its index.
  int add_view(const std::vector<std::uint8_t>& compressed, std::size_t count, std::size_t stride,
               const std::string& mode, const std::string& filter = "NONE") {
    while (b.bin.size() % 4 != 0) b.bin.push_back(0);
    const std::size_t offset = b.bin.size();
    b.bin.insert(b.bin.end(), compressed.begin(), compressed.end());
    Json ext = {{"buffer", 0},          {"byteOffset", offset}, {"byteLength", compressed.size()},
                {"byteStride", stride}, {"count", count},       {"mode", mode}};
    if (filter != "NONE") ext["filter"] = filter;
    Json view = {{"buffer", 1},
                 {"byteOffset", fallback_size_},
                 {"byteLength", count * stride},
                 {"extensions", {{"EXT_meshopt_compression", ext}}}};
    if (mode == "ATTRIBUTES") view["byteStride"] = stride;
    b.json["bufferViews"].push_back(view);
    fallback_size_ += (count * stride + 3) / 4 * 4;
    return static_cast<int>(b.json["bufferViews"].size() - 1);
  }

  int add_vertices(const void* data, std::size_t count, std::size_t stride, const std::string& filter = "NONE") {
    std::vector<std::uint8_t> out(meshopt_encodeVertexBufferBound(count, stride));
    out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), data, count, stride));
    return add_view(out, count, stride, "ATTRIBUTES", filter);
  }

  int add_triangles(const std::vector<std::uint32_t>& indices, std::size_t vertex_count, std::size_t stride) {
    std::vector<std::uint8_t> out(meshopt_encodeIndexBufferBound(indices.size(), vertex_count));
    out.resize(meshopt_encodeIndexBuffer(out.data(), out.size(), indices.data(), indices.size()));
    return add_view(out, indices.size(), stride, "TRIANGLES");
  }

  int add_index_sequence(const std::vector<std::uint32_t>& indices, std::size_t vertex_count, std::size_t stride) {
    std::vector<std::uint8_t> out(meshopt_encodeIndexSequenceBound(indices.size(), vertex_count));
    out.resize(meshopt_encodeIndexSequence(out.data(), out.size(), indices.data(), indices.size()));
    return add_view(out, indices.size(), stride, "INDICES");
  }

  // Closes the buffers: buffer 0 is the BIN chunk, buffer 1 the fallback.
  std::vector<std::uint8_t> glb(bool mark_fallback = true) {
    Json fallback = {{"byteLength", fallback_size_}};
    if (mark_fallback) fallback["extensions"] = {{"EXT_meshopt_compression", {{"fallback", true}}}};
    b.json["buffers"] = Json::array({{{"byteLength", b.bin.size()}}, fallback});
    return b.glb();
  }

 private:
  std::size_t fallback_size_ = 0;
};

// The grid with EXPONENTIAL-filtered positions, OCTAHEDRAL-filtered normals (4 x int8) and
// TRIANGLES indices, plus a second primitive whose indices are an INDICES sequence (uint32).
MeshoptFile meshopt_grid() {
  MeshoptFile f;
  const std::vector<float> positions = grid_positions();
  std::vector<std::uint8_t> exp(positions.size() * 4);
  meshopt_encodeFilterExp(exp.data(), 9, 12, 23, positions.data());
  const int pos_view = f.add_vertices(exp.data(), 9, 12, "EXPONENTIAL");
  std::vector<float> normals;
  for (int i = 0; i < 9; ++i) normals.insert(normals.end(), {0.0f, 0.0f, 1.0f, 0.0f});
  std::vector<std::int8_t> oct(9 * 4);
  meshopt_encodeFilterOct(oct.data(), 9, 4, 8, normals.data());
  const int normal_view = f.add_vertices(oct.data(), 9, 4, "OCTAHEDRAL");
  const int tri_view = f.add_triangles(grid_indices(), 9, 2);
  const int seq_view = f.add_index_sequence(grid_indices(), 9, 4);
  const int pos = f.b.add_accessor(pos_view, 5126, 9, "VEC3");
  const int normal = f.b.add_accessor(normal_view, 5120, 9, "VEC3", true);
  const int tris = f.b.add_accessor(tri_view, 5123, 24, "SCALAR");
  const int seq = f.b.add_accessor(seq_view, 5125, 24, "SCALAR");
  const Json attributes = {{"POSITION", pos}, {"NORMAL", normal}};
  f.b.json["meshes"] = Json::array({{{"primitives", Json::array({{{"attributes", attributes}, {"indices", tris}},
                                                                 {{"attributes", attributes}, {"indices", seq}}})}}});
  f.b.add_node({{"mesh", 0}});
  return f;
}

TEST(GltfMeshopt, FilteredAttributesAndBothIndexCodecsDecodeToTheEncodedMesh) {
  MeshoptFile f = meshopt_grid();
  auto scene = import_bytes(f.glb(), {}, no_resource_reader(), "test.glb");
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  ASSERT_EQ(scene->meshes.size(), 2u);
  const auto expected = triangles_of(corners(grid_positions()), grid_indices());
  for (const Mesh& m : scene->meshes) {
    EXPECT_EQ(triangles_of(corners(m.positions), m.indices), expected) << m.name;
    ASSERT_EQ(m.normals.size(), 9u);
    for (const Vec3& n : m.normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f);
  }
  EXPECT_TRUE(scene->report.warnings.empty()) << scene->report.warnings[0].message;
}

TEST(GltfMeshopt, AFallbackBufferWithoutFlagOrUriIsDecodedInto) {
  MeshoptFile f = meshopt_grid();
  auto scene = import_bytes(f.glb(/*mark_fallback=*/false), {}, no_resource_reader(), "test.glb");
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  EXPECT_EQ(scene->triangle_count(), 16u);
}

TEST(GltfMeshopt, AFallbackWithDataIsReplacedByTheDecodedBytes) {
  // The .gltf form: compressed bytes in a data URI, the fallback an external file of zeros.
  MeshoptFile f = meshopt_grid();
  f.glb();
  Json& buffers = f.b.json["buffers"];
  buffers[0]["uri"] = "data:application/octet-stream;base64," + testing::base64(f.b.bin);
  buffers[1]["uri"] = "fallback.bin";
  buffers[1].erase("extensions");
  const std::vector<std::uint8_t> zeros(buffers[1]["byteLength"].get<std::size_t>(), 0);
  auto scene = import_bytes(testing::to_bytes(f.b.json.dump()), {}, testing::map_reader({{"fallback.bin", zeros}}));
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  EXPECT_EQ(triangles_of(corners(scene->meshes[0].positions), scene->meshes[0].indices),
            triangles_of(corners(grid_positions()), grid_indices()));
}

Json& meshopt_ext(MeshoptFile& f, int view) {
  return f.b.json["bufferViews"][view]["extensions"]["EXT_meshopt_compression"];
}
const std::string kExt0 = "bufferViews[0].extensions.EXT_meshopt_compression";

TEST(GltfMeshopt, CorruptStreamsAreErrorsNamingTheView) {
  {
    MeshoptFile f = meshopt_grid();
    meshopt_ext(f, 0)["byteLength"] = 8;  // truncated: the tail block is missing
    expect_error(import_bytes(f.glb(), {}, no_resource_reader(), "test.glb"), kExt0);
  }
  {
    MeshoptFile f = meshopt_grid();
    f.b.bin[0] = 0x00;  // not the 0xa0 vertex-codec header
    expect_error(import_bytes(f.glb(), {}, no_resource_reader(), "test.glb"), kExt0);
  }
  {
    MeshoptFile f = meshopt_grid();
    const auto off = meshopt_ext(f, 2)["byteOffset"].get<std::size_t>();
    f.b.bin[off] = 0x00;  // not the 0xe1 index-codec header
    expect_error(import_bytes(f.glb(), {}, no_resource_reader(), "test.glb"),
                 "bufferViews[2].extensions.EXT_meshopt_compression");
  }
}

TEST(GltfMeshopt, BadCountsStridesAndRangesAreRefusedBeforeDecoding) {
  struct Case {
    const char* name;
    void (*change)(MeshoptFile&);
    std::string element;
    ErrorKind kind = ErrorKind::malformed;
  };
  const Case cases[] = {
      {"stride_not_multiple_of_4",
       [](MeshoptFile& f) {
         meshopt_ext(f, 0)["byteStride"] = 6;
         f.b.json["bufferViews"][0].erase("byteStride");
       },
       kExt0 + ".byteStride"},
      {"stride_over_256", [](MeshoptFile& f) { meshopt_ext(f, 0)["byteStride"] = 260; }, kExt0 + ".byteStride"},
      {"stride_differs_from_view", [](MeshoptFile& f) { f.b.json["bufferViews"][0]["byteStride"] = 16; },
       kExt0 + ".byteStride"},
      {"count_times_stride_not_length", [](MeshoptFile& f) { meshopt_ext(f, 0)["count"] = 10; }, kExt0},
      {"count_huge", [](MeshoptFile& f) { meshopt_ext(f, 0)["count"] = std::uint64_t{1} << 62; }, kExt0},
      {"triangles_not_multiple_of_3", [](MeshoptFile& f) { meshopt_ext(f, 2)["count"] = 23; },
       "bufferViews[2].extensions.EXT_meshopt_compression.count"},
      {"index_stride_3", [](MeshoptFile& f) { meshopt_ext(f, 2)["byteStride"] = 3; },
       "bufferViews[2].extensions.EXT_meshopt_compression.byteStride"},
      {"filter_on_indices", [](MeshoptFile& f) { meshopt_ext(f, 2)["filter"] = "OCTAHEDRAL"; },
       "bufferViews[2].extensions.EXT_meshopt_compression.filter"},
      {"octahedral_stride_12", [](MeshoptFile& f) { meshopt_ext(f, 0)["filter"] = "OCTAHEDRAL"; },
       kExt0 + ".byteStride"},
      {"unknown_mode", [](MeshoptFile& f) { meshopt_ext(f, 0)["mode"] = "DELTAS"; }, kExt0 + ".mode"},
      {"source_past_buffer_end", [](MeshoptFile& f) { meshopt_ext(f, 0)["byteOffset"] = 1 << 20; }, kExt0},
      {"source_is_the_fallback", [](MeshoptFile& f) { meshopt_ext(f, 0)["buffer"] = 1; }, kExt0 + ".buffer"},
      {"source_missing", [](MeshoptFile& f) { meshopt_ext(f, 0)["buffer"] = 7; }, kExt0 + ".buffer"},
      {"required_property_missing", [](MeshoptFile& f) { meshopt_ext(f, 0).erase("count"); }, kExt0},
      {"plain_view_in_fallback",
       [](MeshoptFile& f) { f.b.json["bufferViews"][1]["extensions"].erase("EXT_meshopt_compression"); },
       "bufferViews[1]"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    MeshoptFile f = meshopt_grid();
    c.change(f);
    expect_error(import_bytes(f.glb(), {}, no_resource_reader(), "test.glb"), c.element, c.kind);
  }
}

TEST(GltfMeshopt, FallbackBuffersCountAgainstTheDecompressionLimit) {
  MeshoptFile f = meshopt_grid();
  ImportOptions options;
  options.max_decompressed_bytes = 64;  // the grid's views take 9 x 12 + 9 x 4 + 48 + 96 bytes
  expect_error(import_bytes(f.glb(), options, no_resource_reader(), "test.glb"), "buffers[1]", ErrorKind::limit);
  // A forged byteLength is refused before anything is allocated.
  MeshoptFile g = meshopt_grid();
  std::vector<std::uint8_t> bytes = g.glb();
  g.b.json["buffers"][1]["byteLength"] = std::uint64_t{1} << 40;
  expect_error(import_bytes(g.b.glb(), {}, no_resource_reader(), "test.glb"), "buffers[1]", ErrorKind::limit);
}

// ---- KHR_draco_mesh_compression ----------------------------------------------------------

struct DracoFile {
  GltfBuilder b;
  std::size_t points = 0;
};

// The grid as a Draco mesh (positions quantised to 16 bits, normals, texture coordinates u = x,
// v = y) in a GLB primitive whose accessors declare it.
DracoFile draco_grid() {
  const std::vector<float> p = grid_positions();
  const std::vector<std::uint32_t> t = grid_indices();
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(static_cast<int>(t.size() / 3));
  const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int normal = builder.AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32);
  const int uv = builder.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32);
  const float n[3] = {0.0f, 0.0f, 1.0f};
  for (std::size_t f = 0; f < t.size() / 3; ++f) {
    const draco::FaceIndex face(static_cast<std::uint32_t>(f));
    const float* c[3] = {&p[3 * t[3 * f]], &p[3 * t[3 * f + 1]], &p[3 * t[3 * f + 2]]};
    builder.SetAttributeValuesForFace(pos, face, c[0], c[1], c[2]);
    builder.SetAttributeValuesForFace(normal, face, n, n, n);
    builder.SetAttributeValuesForFace(uv, face, c[0], c[1], c[2]);  // x, y of the position
  }
  std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 16);
  draco::EncoderBuffer encoded;
  EXPECT_TRUE(encoder.EncodeMeshToBuffer(*mesh, &encoded).ok());
  DracoFile out;
  out.points = mesh->num_points();
  GltfBuilder& b = out.b;
  b.json["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  b.json["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  const int view = b.add_view(encoded.data(), encoded.size());
  const Json accessors = Json::array({{{"componentType", 5126}, {"count", out.points}, {"type", "VEC3"}},
                                      {{"componentType", 5126}, {"count", out.points}, {"type", "VEC3"}},
                                      {{"componentType", 5126}, {"count", out.points}, {"type", "VEC2"}},
                                      {{"componentType", 5125}, {"count", t.size()}, {"type", "SCALAR"}}});
  b.json["accessors"] = accessors;
  const Json ids = {{"POSITION", mesh->attribute(pos)->unique_id()},
                    {"NORMAL", mesh->attribute(normal)->unique_id()},
                    {"TEXCOORD_0", mesh->attribute(uv)->unique_id()}};
  b.add_mesh({{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}},
              {"indices", 3},
              {"extensions", {{"KHR_draco_mesh_compression", {{"bufferView", view}, {"attributes", ids}}}}}});
  b.add_node({{"mesh", 0}});
  return out;
}

const std::string kDraco = "meshes[0].primitives[0].extensions.KHR_draco_mesh_compression";

TEST(GltfDraco, DecodesTheEncodedMesh) {
  DracoFile f = draco_grid();
  auto scene = import_glb(f.b);
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  ASSERT_EQ(scene->meshes.size(), 1u);
  const Mesh& m = scene->meshes[0];
  EXPECT_EQ(m.triangle_count(), 8u);
  ASSERT_EQ(m.vertex_count(), f.points);
  // Draco reorders the points; the triangles (positions within the 16-bit quantisation of a
  // 1 m extent, same winding) are the same.
  const auto got = triangles_of(corners(m.positions), m.indices);
  const auto want = triangles_of(corners(grid_positions()), grid_indices());
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t t = 0; t < got.size(); ++t) {
    for (std::size_t c = 0; c < 3; ++c) {
      for (std::size_t a = 0; a < 3; ++a) EXPECT_NEAR(got[t][c][a], want[t][c][a], 1e-4f) << "triangle " << t;
    }
  }
  ASSERT_EQ(m.normals.size(), m.vertex_count());
  ASSERT_EQ(m.uvs[0].size(), m.vertex_count());
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    EXPECT_NEAR(m.normals[v].z, 1.0f, 1e-3f);
    EXPECT_NEAR(m.uvs[0][v].u, m.positions[v].x, 1e-3f);
    EXPECT_NEAR(m.uvs[0][v].v, m.positions[v].y, 1e-3f);
  }
}

TEST(GltfDraco, CorruptMeshesAreErrorsNamingThePrimitive) {
  {
    DracoFile f = draco_grid();  // truncated to half
    f.b.json["bufferViews"][0]["byteLength"] = f.b.json["bufferViews"][0]["byteLength"].get<std::size_t>() / 2;
    expect_error(import_glb(f.b), kDraco);
  }
  {
    DracoFile f = draco_grid();  // not a Draco stream
    std::fill(f.b.bin.begin(), f.b.bin.end(), std::uint8_t{0x5A});
    expect_error(import_glb(f.b), kDraco);
  }
  {
    DracoFile f = draco_grid();
    f.b.json["accessors"][0]["count"] = f.points + 1;
    expect_error(import_glb(f.b), kDraco);
  }
  {
    DracoFile f = draco_grid();
    f.b.json["accessors"][3]["count"] = 21;
    expect_error(import_glb(f.b), kDraco);
  }
  {
    DracoFile f = draco_grid();
    f.b.json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]["NORMAL"] = 9;
    expect_error(import_glb(f.b), kDraco + ".attributes.NORMAL");
  }
  {
    DracoFile f = draco_grid();
    f.b.json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]["COLOR_0"] = 0;
    expect_error(import_glb(f.b), kDraco + ".attributes.COLOR_0");
  }
  {
    DracoFile f = draco_grid();
    f.b.json["meshes"][0]["primitives"][0]["mode"] = 0;
    expect_error(import_glb(f.b), "meshes[0].primitives[0].mode", ErrorKind::unsupported);
  }
  {
    DracoFile f = draco_grid();
    ImportOptions options;
    options.max_decompressed_bytes = 100;
    expect_error(import_glb(f.b, options), kDraco, ErrorKind::limit);
  }
}

// ---- EXT_texture_webp ----------------------------------------------------------------------

std::vector<std::uint8_t> pattern_rgba(int w, int h) {
  std::vector<std::uint8_t> p(static_cast<std::size_t>(w * h * 4));
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<std::uint8_t>((i * 37 + i / 7) % 256);
  for (std::size_t i = 3; i < p.size(); i += 4) p[i] = static_cast<std::uint8_t>(128 + i % 100);
  return p;
}

std::vector<std::uint8_t> lossless_webp(const std::vector<std::uint8_t>& rgba, int w, int h) {
  std::uint8_t* out = nullptr;
  const std::size_t size = WebPEncodeLosslessRGBA(rgba.data(), w, h, w * 4, &out);
  std::vector<std::uint8_t> bytes(out, out + size);
  WebPFree(out);
  return bytes;
}

TEST(ImageDecodeWebp, LosslessWebpDecodesToItsPixels) {
  const auto rgba = pattern_rgba(13, 7);
  const auto webp = lossless_webp(rgba, 13, 7);
  EXPECT_EQ(detect_image_format(webp), EncodedImageFormat::webp);
  auto size = read_image_size(webp, "a.webp");
  ASSERT_TRUE(size.ok()) << size.error().to_string();
  EXPECT_EQ(size->width, 13);
  EXPECT_EQ(size->height, 7);
  auto image = decode_image_rgba8(webp, "a.webp");
  ASSERT_TRUE(image.ok()) << image.error().to_string();
  EXPECT_EQ(image->width, 13);
  EXPECT_EQ(image->pixels, rgba);
}

TEST(ImageDecodeWebp, SizeLimitsTruncationAndCorruptionAreErrors) {
  const auto webp = lossless_webp(pattern_rgba(64, 32), 64, 32);
  io::ImageLimits small;
  small.max_dimension = 32;
  auto over = decode_image_rgba8(webp, "a.webp", small);
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.error().kind, ErrorKind::limit);
  for (std::size_t keep : {std::size_t{14}, std::size_t{30}, webp.size() / 2, webp.size() - 1}) {
    const std::vector<std::uint8_t> cut(webp.begin(), webp.begin() + static_cast<std::ptrdiff_t>(keep));
    auto image = decode_image_rgba8(cut, "a.webp");
    ASSERT_FALSE(image.ok()) << keep << " bytes decoded";
    EXPECT_EQ(image.error().file, "a.webp");
    EXPECT_EQ(image.error().kind, ErrorKind::malformed) << image.error().to_string();
  }
  std::vector<std::uint8_t> garbage = webp;
  for (std::size_t i = 20; i < garbage.size(); ++i) garbage[i] = static_cast<std::uint8_t>(i * 11);
  EXPECT_FALSE(decode_image_rgba8(garbage, "a.webp").ok());
}

// A one-triangle GLB whose material samples a WebP image through EXT_texture_webp (and, when
// `png_fallback`, a PNG as the core source).
GltfBuilder webp_textured(const std::vector<std::uint8_t>& webp, bool png_fallback) {
  GltfBuilder b;
  b.json["extensionsUsed"] = {"EXT_texture_webp"};
  const int view = b.add_view(webp.data(), webp.size());
  b.json["images"] = Json::array({{{"bufferView", view}, {"mimeType", "image/webp"}}});
  Json texture = {{"extensions", {{"EXT_texture_webp", {{"source", 0}}}}}};
  if (png_fallback) {
    const std::vector<std::uint8_t> not_decodable = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0, 0};
    const int png = b.add_view(not_decodable.data(), not_decodable.size());
    b.json["images"].push_back({{"bufferView", png}, {"mimeType", "image/png"}});
    texture["source"] = 1;
  }
  b.json["textures"] = Json::array({texture});
  b.json["materials"] = Json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  Json prim = {
      {"attributes",
       {{"POSITION", b.add_floats(testing::unit_triangle(), 3)}, {"TEXCOORD_0", b.add_floats({0, 0, 1, 0, 0, 1}, 2)}}},
      {"material", 0}};
  b.add_mesh(prim);
  b.add_node({{"mesh", 0}});
  return b;
}

TEST(GltfWebp, TheWebpSourceIsDecodedInPreferenceToTheFallback) {
  const auto rgba = pattern_rgba(8, 4);
  for (const bool fallback : {false, true}) {
    auto scene = import_glb(webp_textured(lossless_webp(rgba, 8, 4), fallback));
    ASSERT_TRUE(scene.ok()) << scene.error().to_string();
    ASSERT_EQ(scene->textures.size(), 1u);
    EXPECT_EQ(scene->textures[0].image.pixels, rgba);
    EXPECT_TRUE(scene->materials[0].base_color_texture.present());
  }
}

TEST(GltfWebp, WebpTexturesCountAgainstTheMemoryLimitBeforeDecoding) {
  ImportOptions options;
  options.max_texture_bytes = 1000;  // 2 x 32 x 16 x 4 = 4096 would be needed
  auto scene = import_glb(webp_textured(lossless_webp(pattern_rgba(32, 16), 32, 16), false), options);
  expect_error(scene, "images[0]", ErrorKind::limit);
}

TEST(GltfWebp, PercentEncodedImageUrisAreDecoded) {
  const auto rgba = pattern_rgba(4, 4);
  GltfBuilder b = webp_textured(lossless_webp(rgba, 4, 4), false);
  b.json["images"][0] = {{"uri", "textures%2Fgrass%20lossy.webp"}};
  auto scene =
      import_bytes(b.gltf(), {}, testing::map_reader({{"textures/grass lossy.webp", lossless_webp(rgba, 4, 4)}}));
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  ASSERT_EQ(scene->textures.size(), 1u);
  EXPECT_EQ(scene->textures[0].image.pixels, rgba);
}

TEST(GltfWebp, TheWebpSourceMustExist) {
  GltfBuilder b = webp_textured(lossless_webp(pattern_rgba(4, 4), 4, 4), false);
  b.json["textures"][0]["extensions"]["EXT_texture_webp"]["source"] = 3;
  expect_error(import_glb(b), "textures[0].extensions.EXT_texture_webp.source");
}

// ---- KHR_materials_pbrSpecularGlossiness -----------------------------------------------------

GltfBuilder spec_gloss_triangle(const Json& material) {
  GltfBuilder b;
  b.json["extensionsUsed"] = {"KHR_materials_pbrSpecularGlossiness"};
  b.json["materials"] = Json::array({material});
  b.add_triangles(testing::unit_triangle(), {}, {}, 0);
  b.add_node({{"mesh", 0}});
  return b;
}

TEST(GltfSpecularGlossiness, DiffuseBecomesTheBaseColourWithAWarning) {
  const Json sg = {
      {"diffuseFactor", {0.2, 0.4, 0.6, 0.8}}, {"specularFactor", {0.1, 0.1, 0.1}}, {"glossinessFactor", 0.3}};
  auto scene =
      import_glb(spec_gloss_triangle({{"name", "sg"}, {"extensions", {{"KHR_materials_pbrSpecularGlossiness", sg}}}}));
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  const Material& m = scene->materials[0];
  EXPECT_FLOAT_EQ(m.base_color_factor.r, 0.2f);
  EXPECT_FLOAT_EQ(m.base_color_factor.g, 0.4f);
  EXPECT_FLOAT_EQ(m.base_color_factor.b, 0.6f);
  EXPECT_FLOAT_EQ(m.base_color_factor.a, 0.8f);
  EXPECT_EQ(m.metallic_factor, 0.0f);
  EXPECT_NEAR(m.roughness_factor, 0.7f, 1e-6f);
  ASSERT_EQ(scene->report.warnings.size(), 1u);
  EXPECT_EQ(scene->report.warnings[0].element, "materials[0]");
  EXPECT_NE(scene->report.warnings[0].message.find("KHR_materials_pbrSpecularGlossiness"), std::string::npos);
}

TEST(GltfSpecularGlossiness, TheDiffuseTextureBecomesTheBaseColourTexture) {
  const auto rgba = pattern_rgba(4, 2);
  GltfBuilder b = webp_textured(lossless_webp(rgba, 4, 2), false);
  b.json["extensionsUsed"].push_back("KHR_materials_pbrSpecularGlossiness");
  b.json["materials"][0] = {
      {"extensions", {{"KHR_materials_pbrSpecularGlossiness", {{"diffuseTexture", {{"index", 0}}}}}}}};
  auto scene = import_glb(b);
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  const Material& m = scene->materials[0];
  ASSERT_TRUE(m.base_color_texture.present());
  EXPECT_EQ(scene->textures[0].image.pixels, rgba);
  EXPECT_EQ(m.base_color_factor, (Rgba{1.0f, 1.0f, 1.0f, 1.0f}));
  EXPECT_EQ(m.roughness_factor, 0.0f);  // glossiness 1 by default
}

TEST(GltfSpecularGlossiness, MetallicRoughnessWinsWhenPresent) {
  const Json sg = {{"diffuseFactor", {0.2, 0.4, 0.6, 1.0}}};
  auto scene = import_glb(spec_gloss_triangle({{"pbrMetallicRoughness", {{"baseColorFactor", {0.9, 0.9, 0.9, 1.0}}}},
                                               {"extensions", {{"KHR_materials_pbrSpecularGlossiness", sg}}}}));
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  EXPECT_FLOAT_EQ(scene->materials[0].base_color_factor.r, 0.9f);
  EXPECT_TRUE(scene->report.warnings.empty());
}

TEST(GltfSpecularGlossiness, BadPropertiesAreErrorsNamingThem) {
  const Json sg = {{"diffuseFactor", {0.2, 0.4}}};
  expect_error(import_glb(spec_gloss_triangle({{"extensions", {{"KHR_materials_pbrSpecularGlossiness", sg}}}})),
               "materials[0].extensions.KHR_materials_pbrSpecularGlossiness.diffuseFactor");
  const Json gloss = {{"glossinessFactor", "high"}};
  expect_error(import_glb(spec_gloss_triangle({{"extensions", {{"KHR_materials_pbrSpecularGlossiness", gloss}}}})),
               "materials[0].extensions.KHR_materials_pbrSpecularGlossiness.glossinessFactor");
}

}  // namespace
}  // namespace probekit::scene
