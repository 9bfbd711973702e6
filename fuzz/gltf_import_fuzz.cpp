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
// same triangles.
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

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
