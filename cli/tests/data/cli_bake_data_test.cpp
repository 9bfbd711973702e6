// probekit bake on the shared scenes: the Cornell box with a sidecar of volumes (the same bytes
// on one and two threads, a world the lookup reads), and the Khronos light-punctual lamp.
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../unit/cli_runner.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/world/lookup.h"

namespace probekit::cli::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kCornell = "data/scenes/cornell-box/CornellBox-Original.gltf";
constexpr const char* kLivingRoom = "data/scenes/living-room/living_room.glb";
constexpr const char* kLamp = "data/scenes/khronos-gltf-sample-assets/LightsPunctualLamp/glTF/LightsPunctualLamp.gltf";

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// The living room's importer repairs (zero-area triangles in five primitives of one mesh): counted
// by kind in the summary, each with --verbose naming its mesh, each in the log. It has no volumes
// and no lights: under a sky it bakes the global probe alone.
TEST(CliBakeData, TheLivingRoomsImportWarningsAreAllListed) {
  PROBEKIT_REQUIRE_SHARED(kLivingRoom);
  probekit::testing::ScratchDir dir("probekit-cli-bake-data");
  const std::string scene = probekit::testing::shared_path(kLivingRoom).string();
  const fs::path world = dir / "room.probes";
  const RunResult r = run_probekit({"bake", scene, "-o", world.string(), "--sky", "analytic", "--verbose", "--progress",
                                    "none", "--no-envmaps", "--face-size", "4", "--samples", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("5 import warnings"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(mesh 'Cube/Cube#4'): 92 degenerate triangles dropped"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("5 x # degenerate triangles dropped (zero area or a repeated vertex) (# = 3,537 in all)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("the world holds the global probe only"), std::string::npos) << r.out;
  const auto log = nlohmann::json::parse(slurp(dir / "room.bake.json"));
  EXPECT_EQ(log["import"]["list"].size(), 5u);
  EXPECT_EQ(log["import"]["kinds"][0]["total"], 3537);
  EXPECT_EQ(log["import"]["repairs"]["degenerate_triangles_dropped"], 3537);
  auto baked = read_probes_file(world);
  ASSERT_TRUE(baked.ok()) << baked.error().to_string();
  EXPECT_TRUE(baked->volumes.empty());
  EXPECT_GT(baked->global_probe.ch[1][0], 0.0f);
  // Without a sky nothing lights it: refused, naming the choices.
  const RunResult dark = run_probekit({"bake", scene, "-o", (dir / "dark.probes").string(), "--progress", "none"});
  EXPECT_EQ(dark.exit_code, 1);
  EXPECT_NE(dark.err.find("nothing lights the scene"), std::string::npos) << dark.err;
  EXPECT_NE(dark.err.find("--sky analytic"), std::string::npos) << dark.err;
  EXPECT_FALSE(fs::exists(dir / "dark.probes"));
}

TEST(CliBakeData, CornellBoxIsTheSameOnOneAndTwoThreads) {
  PROBEKIT_REQUIRE_SHARED(kCornell);
  probekit::testing::ScratchDir dir("probekit-cli-bake-data");
  write_text(
      dir / "volumes.json",
      R"({"volumes": [{"name": "room", "centre": [0, 1, 0], "half_extents": [0.9, 0.9, 0.9], "density": [3, 3, 3]}]})");
  const std::string scene = probekit::testing::shared_path(kCornell).string();
  std::string bytes[2], map_bytes[2];
  for (int t = 1; t <= 2; ++t) {
    // Each in its own folder under the same name: the world names its environment maps by it.
    const fs::path folder = dir / ("threads" + std::to_string(t));
    fs::create_directories(folder);
    const fs::path world = folder / "cornell.probes";
    const RunResult r = run_probekit({"bake",
                                      scene,
                                      "--volumes",
                                      (dir / "volumes.json").string(),
                                      "-o",
                                      world.string(),
                                      "--face-size",
                                      "8",
                                      "--samples",
                                      "2",
                                      "--threads",
                                      std::to_string(t),
                                      "--seed",
                                      "7",
                                      "--progress",
                                      "none",
                                      "--global-envmap",
                                      "point:0,1,0",
                                      "--envmap-size",
                                      "16",
                                      "--envmap-samples",
                                      "4"});
    ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
    bytes[t - 1] = slurp(world);
    const auto baked = read_probes_file(world);
    ASSERT_TRUE(baked.ok() && !baked->environment_maps.empty());
    map_bytes[t - 1] = slurp(folder / baked->environment_maps[0].path);
    const auto log = nlohmann::json::parse(slurp(folder / "cornell.bake.json"));
    EXPECT_EQ(log["threads_used"], t);
    EXPECT_EQ(log["lights"]["emissive_triangles"], 2);
  }
  ASSERT_FALSE(bytes[0].empty());
  EXPECT_EQ(bytes[0], bytes[1]);
  ASSERT_FALSE(map_bytes[0].empty());
  EXPECT_TRUE(map_bytes[0] == map_bytes[1]) << "the global environment map differs between 1 and 2 threads";

  // The lookup reads the world, and the room is brighter under the lamp than by the floor.
  auto world = read_probes_file(dir / "threads1" / "cornell.probes");
  ASSERT_TRUE(world.ok()) << world.error().to_string();
  const WorldLookup lookup(*world);
  const Vec3 up = eval_irradiance(lookup.sample({0.0f, 1.7f, 0.0f}).sh, {0, 1, 0});
  const Vec3 low = eval_irradiance(lookup.sample({0.0f, 0.3f, 0.0f}).sh, {0, 1, 0});
  EXPECT_GT(up.y, low.y);
  EXPECT_GT(low.y, 0.0f);
}

TEST(CliBakeData, LightsPunctualLampBakesItsPointLights) {
  PROBEKIT_REQUIRE_SHARED(kLamp);
  probekit::testing::ScratchDir dir("probekit-cli-bake-data");
  write_text(
      dir / "volumes.json",
      R"({"volumes": [{"name": "around", "centre": [0, 0.5, 0], "half_extents": [1, 0.5, 1], "density": [3, 2, 3]}]})");
  const fs::path world = dir / "lamp.probes";
  const RunResult r = run_probekit({"bake", probekit::testing::shared_path(kLamp).string(), "--volumes",
                                    (dir / "volumes.json").string(), "-o", world.string(), "--face-size", "8",
                                    "--samples", "1", "--bounces", "1", "--progress", "none"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const auto log = nlohmann::json::parse(slurp(dir / "lamp.bake.json"));
  EXPECT_EQ(log["lights"]["punctual_baked"], 5);
  auto w = read_probes_file(world);
  ASSERT_TRUE(w.ok()) << w.error().to_string();
  EXPECT_EQ(w->volumes[0].probe_count(), 18u);
  float total = 0.0f;
  for (const auto& p : w->volumes[0].probes) total += p.ch[0][0];
  EXPECT_GT(total, 0.0f);
}

}  // namespace
}  // namespace probekit::cli::test
