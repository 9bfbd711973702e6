// probekit volumes auto and probekit bake --volumes auto through the real program, on a small
// glTF written by the test (a 20 m ground quad and a 2 m roof over part of it): the sidecar,
// the picture and the report, the usage errors and the bad files.
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace probekit::cli::test {
namespace {

namespace fs = std::filesystem;

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = bytes[i];
    const std::uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const std::uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

// Two quads: the ground (facing up, 20 m x 20 m at y = 0, named "ground") and a roof (facing
// down, 6 m x 6 m at y = 3, named "roof"), grey and emissive so that a bake has light.
std::string ground_gltf() {
  const std::vector<float> positions = {-10, 0, -10, -10, 0, 10, 10, 0, 10, 10, 0, -10,
                                        -3,  3, -3,  3,   3, -3, 3,  3, 3,  -3, 3, 3};
  const std::vector<std::uint16_t> indices = {0, 1, 2, 0, 2, 3, 0, 1, 2, 0, 2, 3};
  std::vector<std::uint8_t> buffer(positions.size() * 4 + indices.size() * 2);
  std::memcpy(buffer.data(), positions.data(), positions.size() * 4);
  std::memcpy(buffer.data() + positions.size() * 4, indices.data(), indices.size() * 2);
  nlohmann::json g;
  g["asset"] = {{"version", "2.0"}};
  g["scene"] = 0;
  g["scenes"] = {{{"nodes", {0, 1}}}};
  g["nodes"] = {{{"name", "ground"}, {"mesh", 0}}, {{"name", "roof"}, {"mesh", 1}}};
  const auto mesh = [](const char* name, int accessor, int index_accessor) {
    nlohmann::json primitive = {{"attributes", {{"POSITION", accessor}}}, {"indices", index_accessor}, {"material", 0}};
    return nlohmann::json{{"name", name}, {"primitives", nlohmann::json::array({primitive})}};
  };
  g["meshes"] = nlohmann::json::array({mesh("ground", 0, 2), mesh("roof", 1, 3)});
  g["materials"] = {{{"name", "grass"}, {"emissiveFactor", {0.5, 0.5, 0.5}}}};
  g["buffers"] = {{{"byteLength", buffer.size()}, {"uri", "data:application/octet-stream;base64," + base64(buffer)}}};
  g["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", positions.size() * 4}},
                      {{"buffer", 0}, {"byteOffset", positions.size() * 4}, {"byteLength", indices.size() * 2}}};
  g["accessors"] = {{{"bufferView", 0},
                     {"componentType", 5126},
                     {"count", 4},
                     {"type", "VEC3"},
                     {"min", {-10, 0, -10}},
                     {"max", {10, 0, 10}}},
                    {{"bufferView", 0},
                     {"byteOffset", 48},
                     {"componentType", 5126},
                     {"count", 4},
                     {"type", "VEC3"},
                     {"min", {-3, 3, -3}},
                     {"max", {3, 3, 3}}},
                    {{"bufferView", 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}},
                    {{"bufferView", 1}, {"byteOffset", 12}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}};
  return g.dump();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

struct Files {
  probekit::testing::ScratchDir dir{"probekit-cli-volumes-auto"};
  std::string scene = (dir / "ground.gltf").string();
  std::string json = (dir / "volumes.json").string();
  Files() { write_text(scene, ground_gltf()); }
};

TEST(CliVolumesAuto, WritesTheSidecarThePictureAndTheReport) {
  Files f;
  const RunResult r = run_probekit({"volumes", "auto", f.scene, "-o", f.json, "--picture-size", "64"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("coverage: 100.00 % of 400.0 m^2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("interior 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("MiB at 108 B a probe"), std::string::npos) << r.out;
  const nlohmann::json side = nlohmann::json::parse(slurp(f.json));
  ASSERT_GE(side["volumes"].size(), 2u);
  std::size_t interiors = 0;
  for (const auto& v : side["volumes"]) {
    const std::string name = v["name"];
    EXPECT_EQ(name.rfind("auto-", 0), 0u) << name;
    if (name.rfind("auto-interior-", 0) == 0) {
      ++interiors;
      EXPECT_EQ(v["priority"], 1);
      EXPECT_LE(v["centre"][1].get<double>() + v["half_extents"][1].get<double>(), 3.0 + 0.5);  // under the roof + fade
    }
  }
  EXPECT_EQ(interiors, 1u);
  EXPECT_EQ(slurp(f.dir / "volumes.png").substr(1, 3), "PNG");
  // What it wrote bakes as a sidecar.
  const RunResult bake =
      run_probekit({"bake", f.scene, "-o", (f.dir / "w.probes").string(), "--volumes", f.json, "--face-size", "4",
                    "--samples", "1", "--bounces", "1", "--progress", "none", "--no-envmaps"});
  EXPECT_EQ(bake.exit_code, 0) << bake.err;
}

TEST(CliVolumesAuto, BakeWithAutomaticVolumes) {
  Files f;
  const std::string world = (f.dir / "w.probes").string();
  const RunResult r = run_probekit({"bake", f.scene, "-o", world, "--volumes", "auto", "--face-size", "4", "--samples",
                                    "1", "--bounces", "1", "--progress", "none", "--no-envmaps"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("auto volumes:"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(world));
}

TEST(CliVolumesAuto, HintsChangeWhatIsCovered) {
  Files f;
  RunResult r = run_probekit({"volumes", "auto", f.scene, "-o", f.json, "--no-picture", "--region", "0,-1,0,10,5,10"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // A quarter of the ground, sampled (about 2 % of noise at the region's edges).
  EXPECT_NE(r.out.find("coverage: 100.00 % of 10"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("outside the region"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(f.dir / "volumes.png"));
  write_text(f.dir / "path.json", R"({"points": [[-8, 1, 0], [8, 1, 0]]})");
  r = run_probekit(
      {"volumes", "auto", f.scene, "-o", f.json, "--no-picture", "--path", (f.dir / "path.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("path 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("of 16.0 m of the path"), std::string::npos) << r.out;
  r = run_probekit({"volumes", "auto", f.scene, "-o", f.json, "--no-picture", "--follow", "GROUND", "--budget", "40"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 meshes followed"), std::string::npos) << r.out;
  const nlohmann::json side = nlohmann::json::parse(slurp(f.json));
  std::uint64_t probes = 0;
  for (const auto& v : side["volumes"]) {
    const std::string name = v["name"];
    EXPECT_TRUE(name.rfind("auto-road-", 0) == 0 || name.rfind("auto-tunnel-", 0) == 0) << name;
    const double s = v["spacing"][0], h[3] = {v["half_extents"][0], v["half_extents"][1], v["half_extents"][2]};
    std::uint64_t n = 1;
    for (int a = 0; a < 3; ++a)
      n *= static_cast<std::uint64_t>(std::lround(2 * h[a] / v["spacing"][a].get<double>())) + 1;
    probes += n;
    EXPECT_GT(s, 2.0);  // grown from 2 m by the budget
  }
  EXPECT_LE(probes, 40u);
}

TEST(CliVolumesAuto, BadArgumentsAreUsageErrors) {
  Files f;
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--region", "1,2,3"}, "--region: expected X0,Y0,Z0,X1,Y1,Z1"},
      {{"--region", "0,0,0,1,x,1"}, "--region: 'x' is not a finite number"},
      {{"--region", "5,0,0,1,1,1"}, "region: must have min < max"},
      {{"--height-band", "4,1"}, "band_high_m"},
      {{"--follow", "asphalt"}, "no mesh or material name contains 'asphalt'"},
      {{"--follow", "a,,b"}, "--follow: an empty name"},
      {{"--spacing", "0"}, "--spacing"},
      {{"--path", "cameras"}, "a camera path needs at least 2 cameras"},
  };
  for (const auto& [extra, message] : cases) {
    std::vector<std::string> a = {"volumes", "auto", f.scene, "-o", f.json, "--no-picture"};
    a.insert(a.end(), extra.begin(), extra.end());
    const RunResult r = run_probekit(a);
    EXPECT_EQ(r.exit_code, 2) << extra[0] << " " << extra[1] << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
  const RunResult txt = run_probekit({"volumes", "auto", f.scene, "-o", (f.dir / "v.txt").string()});
  EXPECT_EQ(txt.exit_code, 2);
  EXPECT_NE(txt.err.find("use a .json name"), std::string::npos) << txt.err;
  EXPECT_FALSE(fs::exists(f.json));
}

TEST(CliVolumesAuto, BadFilesNameTheFile) {
  Files f;
  const std::string missing = (f.dir / "missing.glb").string();
  RunResult r = run_probekit({"volumes", "auto", missing, "-o", f.json});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("missing.glb"), std::string::npos) << r.err;
  const std::string broken = (f.dir / "broken.gltf").string();
  write_text(broken, "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
  r = run_probekit({"volumes", "auto", broken, "-o", f.json});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("broken.gltf"), std::string::npos) << r.err;
  const std::string path = (f.dir / "path.json").string();
  write_text(path, R"({"points": [[0, 1, 2], [3, 4]]})");
  r = run_probekit({"volumes", "auto", f.scene, "-o", f.json, "--path", path});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("path.json: points[1]"), std::string::npos) << r.err;
  r = run_probekit({"volumes", "auto", f.scene, "-o", f.json, "--path", (f.dir / "nope.json").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("nope.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(f.json));
}

}  // namespace
}  // namespace probekit::cli::test
