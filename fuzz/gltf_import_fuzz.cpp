// libFuzzer target for the glTF importer (probekit/scene/gltf_import.h): .gltf text and .glb
// held in memory, with external files served from memory.
//
// The whole input is the file; one external file exists, "buffer.bin" (96 bytes of floats and
// small integers), so that external references get past the reader. Whatever the bytes, the
// import must not crash, throw or read out of bounds (tinygltf is compiled inside scene, so it
// is instrumented too). Several paths must agree: a strict import that succeeds means the
// lenient one succeeds with the same scene (repairs apply only to what strict refuses), and
// the same import without texture decoding gives the same geometry; an accepted scene passes
// validate_scene, and the exporter writes it as a GLB that imports again, strictly, to the
// same triangles. Seeds for the compressed forms (EXT_meshopt_compression views with all three
// codecs and two filters, a KHR_draco_mesh_compression primitive, an EXT_texture_webp image, a
// KHR_materials_pbrSpecularGlossiness material) are made with the libraries' own encoders, so
// that mutations reach the decoders (meshoptimizer, Draco and libwebp are system libraries:
// their code is exercised, not instrumented).
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <meshoptimizer.h>
#include <webp/encode.h>

#include "fuzz_util.h"
#include "glb_builder.h"
#include "probekit/io/png.h"
#include "probekit/scene/gltf_export.h"
#include "probekit/scene/gltf_import.h"

namespace {

using probekit::scene::ImportOptions;
using probekit::scene::Scene;

std::vector<std::uint8_t> external_buffer() {
  std::vector<std::uint8_t> bytes(96);
  const float floats[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  std::memcpy(bytes.data(), floats, sizeof floats);
  for (std::size_t i = sizeof floats; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>((i - 48) % 4);
  return bytes;
}

probekit::scene::ResourceReader fuzz_resources() {
  return [](const std::string& path) -> probekit::Result<std::vector<std::uint8_t>> {
    if (path == "buffer.bin") return external_buffer();
    return probekit::Error{path, "", "no such file in the fuzz target's resources", probekit::ErrorKind::io};
  };
}

ImportOptions fuzz_options(bool strict, bool textures) {
  ImportOptions options;
  options.strict = strict;
  options.decode_textures = textures;
  // Small caps: the checks are under test, and big scenes only slow the run.
  options.max_file_bytes = 1 << 20;
  options.max_data_uri_bytes = 1 << 20;
  options.texture_limits.max_dimension = 1024;
  options.texture_limits.max_pixels = 1 << 16;
  options.max_triangles = 1 << 16;
  options.max_decompressed_bytes = 1 << 20;
  return options;
}

// What the flattened scene holds, compared between paths (positions bit for bit).
bool same_geometry(const Scene& a, const Scene& b) {
  if (a.meshes.size() != b.meshes.size() || a.lights.size() != b.lights.size() ||
      a.cameras.size() != b.cameras.size() || a.volumes.size() != b.volumes.size() ||
      a.materials.size() != b.materials.size()) {
    return false;
  }
  for (std::size_t m = 0; m < a.meshes.size(); ++m) {
    const auto& x = a.meshes[m];
    const auto& y = b.meshes[m];
    if (x.indices != y.indices || x.positions.size() != y.positions.size() || x.material != y.material ||
        std::memcmp(x.positions.data(), y.positions.data(), x.positions.size() * sizeof x.positions[0]) != 0) {
      return false;
    }
  }
  return true;
}

std::string base64(std::span<const std::uint8_t> bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = (std::uint32_t{bytes[i]} << 16) | (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0) |
                            (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

// A quad (indexed, u16) in a data URI, under a node with TRS, with a light, a camera, a probe
// volume with overrides, and the scene's sky; `uri` replaces the data URI when given.
std::string quad_gltf(const std::string& uri) {
  const auto buffer = external_buffer();
  const std::uint16_t indices[6] = {0, 1, 2, 2, 1, 3};
  std::vector<std::uint8_t> bytes(buffer.begin(), buffer.begin() + 48);
  bytes.resize(60);
  std::memcpy(bytes.data() + 48, indices, sizeof indices);
  const std::string data_uri = "data:application/octet-stream;base64," + base64(bytes);
  return std::string(R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_lights_punctual"],)") +
         R"("extensions":{"KHR_lights_punctual":{"lights":[{"type":"spot","intensity":5,"spot":{"outerConeAngle":0.5}},)" +
         R"({"type":"directional","color":[1,0.9,0.8]}]}},)" +
         R"("scene":0,"scenes":[{"nodes":[0,2,3],"extras":{"probekit_sky":{"sky_radiance":[0.5,0.6,0.7],"ground_radiance":[0.2,0.2,0.1]}}}],)" +
         R"("nodes":[{"mesh":0,"translation":[1,2,3],"rotation":[0,0.7071068,0,0.7071068],"scale":[2,2,2],"children":[1]},)" +
         R"({"extensions":{"KHR_lights_punctual":{"light":0}},"extras":{"probekit_light":"realtime"}},)" +
         R"({"camera":0,"matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,1,5,1],"extensions":{"KHR_lights_punctual":{"light":1}}},)" +
         R"({"name":"room","translation":[0,1,0],"scale":[4,2,3],"extras":{"probekit_volume":true,"probekit_spacing":1,)" +
         R"("probekit_priority":2,"probekit_overrides":{"ambient":[{"radiance":[0.1,0.1,0.1]}]}}}],)" +
         R"("cameras":[{"type":"perspective","perspective":{"yfov":0.8,"znear":0.1}}],)" +
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"material":0}]}],)" +
         R"("materials":[{"pbrMetallicRoughness":{"baseColorFactor":[0.8,0.7,0.6,1],"metallicFactor":0},)" +
         R"("emissiveFactor":[0.1,0,0],"doubleSided":true}],)" + R"("buffers":[{"byteLength":)" +
         std::to_string(uri.empty() ? 60 : 96) + R"(,"uri":")" + (uri.empty() ? data_uri : uri) + R"("}],)" +
         R"("bufferViews":[{"buffer":0,"byteLength":48,"target":34962},)" +
         R"({"buffer":0,"byteOffset":48,"byteLength":12,"target":34963}],)" +
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)" +
         R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}]})";
}

const float kQuad[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
const std::uint32_t kQuadTriangles[6] = {0, 1, 2, 2, 1, 3};

void append(std::vector<std::uint8_t>& bin, const std::vector<std::uint8_t>& bytes) {
  while (bin.size() % 4 != 0) bin.push_back(0);
  bin.insert(bin.end(), bytes.begin(), bytes.end());
}

// The quad with EXPONENTIAL positions, OCTAHEDRAL normals, TRIANGLES indices and an INDICES
// copy of them (a second primitive), all decoded into a fallback buffer without data.
std::vector<std::uint8_t> meshopt_quad_glb() {
  std::vector<std::uint8_t> exp(sizeof kQuad);
  meshopt_encodeFilterExp(exp.data(), 4, 12, 16, kQuad);
  const float normals[16] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::vector<std::uint8_t> oct(16);
  meshopt_encodeFilterOct(oct.data(), 4, 4, 8, normals);
  std::vector<std::uint8_t> streams[4];
  streams[0].resize(meshopt_encodeVertexBufferBound(4, 12));
  streams[0].resize(meshopt_encodeVertexBuffer(streams[0].data(), streams[0].size(), exp.data(), 4, 12));
  streams[1].resize(meshopt_encodeVertexBufferBound(4, 4));
  streams[1].resize(meshopt_encodeVertexBuffer(streams[1].data(), streams[1].size(), oct.data(), 4, 4));
  streams[2].resize(meshopt_encodeIndexBufferBound(6, 4));
  streams[2].resize(meshopt_encodeIndexBuffer(streams[2].data(), streams[2].size(), kQuadTriangles, 6));
  streams[3].resize(meshopt_encodeIndexSequenceBound(6, 4));
  streams[3].resize(meshopt_encodeIndexSequence(streams[3].data(), streams[3].size(), kQuadTriangles, 6));
  const char* modes[4] = {"ATTRIBUTES", "ATTRIBUTES", "TRIANGLES", "INDICES"};
  const char* filters[4] = {"EXPONENTIAL", "OCTAHEDRAL", "NONE", "NONE"};
  const std::size_t strides[4] = {12, 4, 2, 4};
  const std::size_t counts[4] = {4, 4, 6, 6};
  std::vector<std::uint8_t> bin;
  std::string views;
  std::size_t fallback = 0;
  for (int i = 0; i < 4; ++i) {
    append(bin, streams[i]);
    views += std::string(i > 0 ? "," : "") + R"({"buffer":1,"byteOffset":)" + std::to_string(fallback) +
             R"(,"byteLength":)" + std::to_string(counts[i] * strides[i]) +
             R"(,"extensions":{"EXT_meshopt_compression":{"buffer":0,"byteOffset":)" +
             std::to_string(bin.size() - streams[i].size()) + R"(,"byteLength":)" + std::to_string(streams[i].size()) +
             R"(,"byteStride":)" + std::to_string(strides[i]) + R"(,"count":)" + std::to_string(counts[i]) +
             R"(,"mode":")" + modes[i] + R"(","filter":")" + filters[i] + R"("}}})";
    fallback += (counts[i] * strides[i] + 3) / 4 * 4;
  }
  const std::string json =
      std::string(R"({"asset":{"version":"2.0"},"extensionsUsed":["EXT_meshopt_compression"],)") +
      R"("extensionsRequired":["EXT_meshopt_compression"],"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)" +
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1},"indices":2},)" +
      R"({"attributes":{"POSITION":0},"indices":3}]}],)" + R"("buffers":[{"byteLength":)" + std::to_string(bin.size()) +
      R"(},{"byteLength":)" + std::to_string(fallback) +
      R"(,"extensions":{"EXT_meshopt_compression":{"fallback":true}}}],"bufferViews":[)" + views + "]," +
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"},)" +
      R"({"bufferView":1,"componentType":5120,"normalized":true,"count":4,"type":"VEC3"},)" +
      R"({"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"},)" +
      R"({"bufferView":3,"componentType":5125,"count":6,"type":"SCALAR"}]})";
  return probekit::fuzz::glb(json, bin);
}

// The quad as a Draco mesh with positions and texture coordinates.
std::vector<std::uint8_t> draco_quad_glb() {
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(2);
  const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int uv = builder.AddAttribute(draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32);
  for (std::uint32_t f = 0; f < 2; ++f) {
    const float* c[3] = {&kQuad[3 * kQuadTriangles[3 * f]], &kQuad[3 * kQuadTriangles[3 * f + 1]],
                         &kQuad[3 * kQuadTriangles[3 * f + 2]]};
    builder.SetAttributeValuesForFace(pos, draco::FaceIndex(f), c[0], c[1], c[2]);
    builder.SetAttributeValuesForFace(uv, draco::FaceIndex(f), c[0], c[1], c[2]);
  }
  const std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
  PROBEKIT_FUZZ_CHECK(mesh != nullptr);
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 12);
  draco::EncoderBuffer encoded;
  PROBEKIT_FUZZ_CHECK(encoder.EncodeMeshToBuffer(*mesh, &encoded).ok());
  const std::vector<std::uint8_t> bin(encoded.data(), encoded.data() + encoded.size());
  const std::string points = std::to_string(mesh->num_points());
  const std::string json =
      std::string(R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_draco_mesh_compression"],)") +
      R"("extensionsRequired":["KHR_draco_mesh_compression"],"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)" +
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"indices":2,)" +
      R"("extensions":{"KHR_draco_mesh_compression":{"bufferView":0,"attributes":{"POSITION":)" +
      std::to_string(mesh->attribute(pos)->unique_id()) + R"(,"TEXCOORD_0":)" +
      std::to_string(mesh->attribute(uv)->unique_id()) + R"(}}}}]}],)" + R"("buffers":[{"byteLength":)" +
      std::to_string(bin.size()) + R"(}],"bufferViews":[{"buffer":0,"byteLength":)" + std::to_string(bin.size()) +
      "}]," + R"("accessors":[{"componentType":5126,"count":)" + points + R"(,"type":"VEC3"},)" +
      R"({"componentType":5126,"count":)" + points + R"(,"type":"VEC2"},)" +
      R"({"componentType":5123,"count":6,"type":"SCALAR"}]})";
  return probekit::fuzz::glb(json, bin);
}

// A triangle whose material has only KHR_materials_pbrSpecularGlossiness, its diffuse texture
// a lossy WebP through EXT_texture_webp.
std::vector<std::uint8_t> webp_spec_gloss_glb() {
  std::vector<std::uint8_t> rgba(8 * 8 * 4);
  for (std::size_t i = 0; i < rgba.size(); ++i) rgba[i] = static_cast<std::uint8_t>(i * 29);
  std::uint8_t* encoded = nullptr;
  const std::size_t size = WebPEncodeRGBA(rgba.data(), 8, 8, 32, 80.0f, &encoded);
  PROBEKIT_FUZZ_CHECK(size > 0);
  const std::vector<std::uint8_t> webp(encoded, encoded + size);
  WebPFree(encoded);
  auto out = probekit::fuzz::textured_triangle_glb(webp, "image/webp");
  // Rewritten in place: the JSON chunk keeps its length (the replacements are padded with spaces).
  std::string json(out.begin() + 20, out.begin() + 20 + static_cast<std::ptrdiff_t>(out[12] | (out[13] << 8)));
  const auto replace = [&](const std::string& from, const std::string& to) {
    json.replace(json.find(from), from.size(), to);
  };
  replace(R"("materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}])",
          R"("materials":[{"extensions":{"KHR_materials_pbrSpecularGlossiness":{"diffuseFactor":[1,0.5,0.5,1],)"
          R"("glossinessFactor":0.4,"diffuseTexture":{"index":0}}}}])");
  replace(R"("textures":[{"source":0}])", R"("textures":[{"extensions":{"EXT_texture_webp":{"source":0}}}])");
  const std::vector<std::uint8_t> bin(out.begin() + 28 + static_cast<std::ptrdiff_t>(out[12] | (out[13] << 8)),
                                      out.end());
  return probekit::fuzz::glb(json, bin);
}

}  // namespace

void probekit::fuzz::write_seeds(SeedWriter& seeds) {
  using namespace probekit::scene;
  const std::string embedded = quad_gltf("");
  seeds.write("quad_data_uri.gltf", embedded);
  seeds.write("quad_external.gltf", quad_gltf("buffer.bin"));
  probekit::io::ImageRgb8 rgb(2, 2);
  rgb.pixels = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
  const auto png = probekit::io::encode_png(rgb);
  PROBEKIT_FUZZ_CHECK(png.ok());
  seeds.write("textured_triangle.glb", textured_triangle_glb(*png, "image/png"));
  for (const auto& [name, bytes] :
       {std::pair<std::string, std::vector<std::uint8_t>>{"meshopt_quad.glb", meshopt_quad_glb()},
        {"draco_quad.glb", draco_quad_glb()},
        {"webp_spec_gloss.glb", webp_spec_gloss_glb()}}) {
    // Each seed must import, or the fuzzer would start from a file refused at its first check.
    PROBEKIT_FUZZ_CHECK(import_gltf_from_memory(bytes, name, fuzz_resources(), fuzz_options(true, true)).ok());
    seeds.write(name, bytes);
  }
  // The exporter's GLB of the quad scene (volume cube, lights, camera, sky) and of the textured one.
  for (const auto& [name, bytes] :
       {std::pair<std::string, std::vector<std::uint8_t>>{"exported_quad.glb", {embedded.begin(), embedded.end()}},
        {"exported_textured.glb", textured_triangle_glb(*png, "image/png")}}) {
    const auto scene = import_gltf_from_memory(bytes, name, fuzz_resources(), fuzz_options(true, true));
    PROBEKIT_FUZZ_CHECK(scene.ok());
    const auto glb = export_glb(*scene);
    PROBEKIT_FUZZ_CHECK(glb.ok());
    seeds.write(name, *glb);
  }
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace probekit::scene;
  const std::span<const std::uint8_t> file(data, size);
  const auto resources = fuzz_resources();
  const auto strict = import_gltf_from_memory(file, "fuzz.gltf", resources, fuzz_options(true, true));
  const auto lenient = import_gltf_from_memory(file, "fuzz.gltf", resources, fuzz_options(false, true));
  if (!lenient.ok()) {
    PROBEKIT_FUZZ_CHECK(!lenient.error().message.empty());
    PROBEKIT_FUZZ_CHECK(!strict.ok());  // lenient refuses only what strict refuses too
  }
  if (!strict.ok()) {
    PROBEKIT_FUZZ_CHECK(!strict.error().message.empty());
    return 0;
  }
  PROBEKIT_FUZZ_CHECK(validate_scene(*strict).ok());
  PROBEKIT_FUZZ_CHECK(same_geometry(*strict, *lenient));
  const auto untextured = import_gltf_from_memory(file, "fuzz.gltf", resources, fuzz_options(true, false));
  PROBEKIT_FUZZ_CHECK(untextured.ok());
  PROBEKIT_FUZZ_CHECK(same_geometry(*strict, *untextured));

  const auto glb = export_glb(*strict);
  PROBEKIT_FUZZ_CHECK(glb.ok());
  const auto again = import_gltf_from_memory(*glb, "exported.glb", no_resource_reader(), fuzz_options(true, true));
  PROBEKIT_FUZZ_CHECK(again.ok());
  PROBEKIT_FUZZ_CHECK(again->triangle_count() == strict->triangle_count());
  return 0;
}
