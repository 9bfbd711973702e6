// Points far from the origin, through the real program: every point option and every point in a
// scene or a sidecar is checked against the world limit (1e6 m) where it enters. Embree aborted
// (exit 134) on rays from 1e19 m and left a hidden staging folder behind; now options exit 2
// (usage, NaN and inf too) and data exits 1 naming the file and element, with nothing written.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace probekit::cli::test {
namespace {

namespace fs = std::filesystem;

constexpr int kData = 1, kUsage = 2;

// One black 1 x 1 m quad 50 m below the origin, and a one-probe volume node at the origin whose
// extras are `volume_extras` added to the volume marker.
std::string scene_gltf(const nlohmann::json& volume_extras = nlohmann::json::object()) {
  nlohmann::json g = nlohmann::json::parse(
      R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],"nodes":[{"name":"floor","mesh":0}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"material":0}]}],)"
      R"("materials":[{"pbrMetallicRoughness":{"baseColorFactor":[0,0,0,1]}}],)"
      R"("buffers":[{"byteLength":60,"uri":"data:application/octet-stream;base64,AAAAvwAASMIAAAC/AAAAvwAASMIAAAA/AAAAPwAASMIAAAA/AAAAPwAASMIAAAC/AAABAAIAAAACAAMA"}],)"
      R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48,"target":34962},{"buffer":0,"byteOffset":48,"byteLength":12,"target":34963}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-0.5,-50,-0.5],"max":[0.5,-50,0.5]},)"
      R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}]})");
  nlohmann::json extras = {{"probekit_volume", true}, {"probekit_density", 1}};
  extras.update(volume_extras);
  g["nodes"].push_back({{"name", "probes"}, {"extras", extras}});
  return g.dump();
}

// A world of one volume, every probe (and the global probe) dark.
std::string world_json() {
  std::string probe = "[[0, 0, 0]";
  for (int i = 1; i < 9; ++i) probe += ", [0, 0, 0]";
  probe += "]";
  return R"({"format": "probekit.world", "version": 1, "global_probe": )" + probe +
         R"(, "volumes": [{"name": "air", "centre": [0, 1, 0], "half_extents": [2, 1, 2], "density": [2, 2, 2],)"
         R"( "fade_distance": [0.5, 0.5, 0.5], "probes": {"fill": )" +
         probe + "}}]}";
}

class CliPointRange : public ::testing::Test {
 protected:
  void SetUp() override {
    std::ofstream(scene_) << scene_gltf();
    std::ofstream(world_) << world_json();
  }

  std::vector<std::string> bake(std::vector<std::string> extra, const std::string& scene = "") const {
    std::vector<std::string> a = {"bake",
                                  scene.empty() ? scene_ : scene,
                                  "-o",
                                  out_,
                                  "--face-size",
                                  "4",
                                  "--samples",
                                  "1",
                                  "--bounces",
                                  "0",
                                  "--envmap-size",
                                  "4",
                                  "--envmap-samples",
                                  "1",
                                  "--progress",
                                  "none"};
    a.insert(a.end(), extra.begin(), extra.end());
    // The scene has no light of its own: a bake needs a sky.
    if (std::find(extra.begin(), extra.end(), "--sky") == extra.end()) a.insert(a.end(), {"--sky", "analytic"});
    return a;
  }

  // Nothing written into the scratch folder but the inputs: no world, no log, no maps, no
  // hidden staging folder.
  void expect_only_inputs(const std::vector<std::string>& inputs) const {
    for (const auto& entry : fs::directory_iterator(dir_.path())) {
      const std::string name = entry.path().filename().string();
      bool input = false;
      for (const std::string& i : inputs) input = input || name == i;
      EXPECT_TRUE(input) << "left behind: " << entry.path();
    }
  }

  probekit::testing::ScratchDir dir_{"probekit-cli-points"};
  std::string scene_ = (dir_ / "scene.gltf").string();
  std::string world_ = (dir_ / "world.json").string();
  std::string out_ = (dir_ / "out.probes").string();
};

void expect_usage(const RunResult& r, const std::string& option) {
  EXPECT_EQ(r.exit_code, kUsage) << r.err;
  EXPECT_EQ(r.err.rfind("probekit: usage: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
}

TEST_F(CliPointRange, TheSceneBakesWithPointsInRange) {
  const RunResult r = run_probekit(bake({"--global", "point:0,1,0", "--global-envmap", "point:999999,0,0"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out_));
}

TEST_F(CliPointRange, BakePointOptionsBeyondTheLimitAreUsageErrors) {
  for (const char* point :
       {"point:1e19,0,0", "point:0,-1e30,0", "point:0,0,1000001", "point:nan,0,0", "point:inf,0,0", "point:1e39,0,0"}) {
    expect_usage(run_probekit(bake({"--global", point})), "--global point");
    expect_usage(run_probekit(bake({"--global-envmap", point})), "--global-envmap point");
  }
  expect_only_inputs({"scene.gltf", "world.json"});
}

TEST_F(CliPointRange, EnvmapPreviewAndSampleRefuseFarPoints) {
  const std::string exr = (dir_ / "env.exr").string();
  const std::string png = (dir_ / "p.png").string();
  for (const char* at : {"1e19,0,0", "0,1e20,0", "nan,0,0", "0,0,-inf"}) {
    expect_usage(run_probekit({"envmap", scene_, "--at", at, "-o", exr, "--face-size", "4", "--samples", "1"}), "--at");
  }
  const std::vector<std::string> preview = {"preview", scene_,
                                            world_,    "-o",
                                            png,       "--width",
                                            "64",      "--height",
                                            "16",      "--reference-face-size",
                                            "2",       "--reference-samples",
                                            "1"};
  for (const char* centre : {"1e30,0,0", "0,0,2e6", "nan,0,0"}) {
    std::vector<std::string> a = preview;
    a.insert(a.end(), {"--sphere", centre});
    expect_usage(run_probekit(a), "--sphere");
  }
  std::vector<std::string> camera = preview;
  camera.insert(camera.end(), {"--camera", "1e30", "0", "0", "0", "0", "0"});
  expect_usage(run_probekit(camera), "--camera");
  expect_usage(run_probekit({"sample", world_, "1e30", "0", "0"}), "point");
  expect_only_inputs({"scene.gltf", "world.json"});
}

TEST_F(CliPointRange, AFarCapturePointInTheSceneIsBadDataNamingTheNode) {
  const std::string far = (dir_ / "far.gltf").string();
  std::ofstream(far) << scene_gltf(
      {{"probekit_environment_map", true}, {"probekit_environment_capture_point", {1e30, 0, 0}}});
  const RunResult r = run_probekit(bake({}, far));
  EXPECT_EQ(r.exit_code, kData) << r.err;
  EXPECT_EQ(r.err.rfind("probekit: error: " + far + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("probekit_environment_capture_point"), std::string::npos) << r.err;
  expect_only_inputs({"scene.gltf", "world.json", "far.gltf"});
}

TEST_F(CliPointRange, AFarCapturePointInASidecarIsBadDataNamingTheVolume) {
  const std::string sidecar = (dir_ / "volumes.json").string();
  std::ofstream(sidecar) << R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "density": 1,)"
                            R"( "environment_map": true, "environment_capture_point": [0, 1e19, 0]}]})";
  const RunResult r = run_probekit(bake({"--volumes", sidecar}));
  EXPECT_EQ(r.exit_code, kData) << r.err;
  EXPECT_EQ(r.err.rfind("probekit: error: " + sidecar + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("volumes[0].environment_capture_point"), std::string::npos) << r.err;
  expect_only_inputs({"scene.gltf", "world.json", "volumes.json"});
}

}  // namespace
}  // namespace probekit::cli::test
