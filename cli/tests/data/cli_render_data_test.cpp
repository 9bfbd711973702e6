// probekit render on a scene that is not a track (a Khronos sample from ../shared): the players
// get orbit cameras and no cars are drawn. Skips without ../shared and without OpenGL 4.5.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gl/cli_render_util.h"

namespace probekit::cli::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kBoxTextured = "data/scenes/khronos-gltf-sample-assets/BoxTextured/glTF/BoxTextured.gltf";

TEST(CliRenderData, ASceneWithoutATrackGetsOrbitCamerasAndNoCars) {
  PROBEKIT_REQUIRE_SHARED(kBoxTextured);
  probekit::testing::ScratchDir dir("probekit-cli-render-data");
  const std::string scene = probekit::testing::shared_path(kBoxTextured).string();
  const fs::path out = dir / "out";
  const RunResult r = run_render(
      {"render", scene, "-o", out.string(), "--players", "2", "--size", "160x90", "--frames", "2", "--no-video"});
  PROBEKIT_SKIP_WITHOUT_GL(r);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "render.json"), nullptr, false);
  ASSERT_FALSE(j.is_discarded());
  EXPECT_EQ(j["scene"]["track"], false);
  const int static_draws = j["scene"]["static_draws"].get<int>();
  EXPECT_GE(static_draws, 1);
  ASSERT_EQ(j["frames"].size(), 2u);
  for (const auto& frame : j["frames"]) {
    ASSERT_EQ(frame["views"].size(), 2u);
    for (const auto& v : frame["views"]) {
      // Only the scene's own draws: a car would add draws of its own.
      EXPECT_GT(v["draws"].get<int>(), 0) << "the orbit camera should see the box: " << v;
      EXPECT_LE(v["draws"].get<int>(), static_draws) << "more draws than the scene has: cars were drawn? " << v;
    }
  }
  for (const char* name : {"frame_0000.png", "frame_0001.png"}) {
    const Png png = read_png(out / name);
    EXPECT_EQ(png.width, 160) << name;
    EXPECT_EQ(png.height, 90) << name;
    EXPECT_GT(png.distinct_colours(), 16u) << name << " looks blank";
  }
}

}  // namespace
}  // namespace probekit::cli::test
