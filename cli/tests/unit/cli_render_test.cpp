// probekit render and probekit play through the real program, where no OpenGL is needed: the
// usage errors of their shared race options, a missing scene, a world baked for another scene,
// and play without a display. (Rendering itself is tested in cli/tests/gl/cli_render_gl_test.cpp.)
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli_runner.h"
#include "probekit/runtime/format/probes_file.h"

namespace probekit::cli::test {
namespace {

namespace fs = std::filesystem;

constexpr int kData = 1, kUsage = 2, kIo = 3;

std::string small_track(const fs::path& folder) {
  const std::string glb = (folder / "track.glb").string();
  const RunResult r = run_probekit({"track", "--length", "400", "--seed", "5", "--export", glb});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return glb;
}

// A valid world whose only volume lies 100 km from the origin, far from any 400 m track.
void write_far_away_world(const fs::path& path) {
  ProbeWorld world;
  world.global_probe.at(0, 0) = world.global_probe.at(1, 0) = world.global_probe.at(2, 0) = 1.0f;
  ProbeVolume v;
  v.name = "elsewhere";
  v.box.centre = {1.0e5f, 0.0f, 0.0f};
  v.box.half_extents = {2.0f, 2.0f, 2.0f};
  v.density = {1, 1, 1};
  v.probes.resize(1, world.global_probe);
  v.validity.assign(1, 1);
  world.volumes.push_back(v);
  const Status s = write_probes_file(path.string(), world);
  ASSERT_TRUE(s) << s.error().message;
}

// Runs `probekit <command> TRACK <extra...>` (render also gets -o) and checks a usage error whose
// message names `option`.
void expect_usage_error(const std::string& command, const std::string& track, const fs::path& out,
                        const std::vector<std::string>& extra, const std::string& option) {
  std::vector<std::string> args = {command, track};
  if (command == "render") args.insert(args.end(), {"-o", out.string(), "--no-video"});
  args.insert(args.end(), extra.begin(), extra.end());
  const RunResult r = run_probekit(args);
  EXPECT_EQ(r.exit_code, kUsage) << command << " " << extra.front() << ": " << r.err;
  EXPECT_EQ(r.err.rfind("probekit: usage: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(option), std::string::npos) << "the message should name " << option << ": " << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
}

TEST(CliRender, BadRaceOptionsAreUsageErrorsThatNameTheOption) {
  probekit::testing::ScratchDir dir("probekit-cli-render");
  const std::string track = small_track(dir.path());
  const fs::path out = dir / "out";
  for (const std::string command : {"render", "play"}) {
    expect_usage_error(command, track, out, {"--lighting", "sideways"}, "--lighting sideways");
    expect_usage_error(command, track, out, {"--static-lighting", "object"}, "--static-lighting object");
    expect_usage_error(command, track, out, {"--size", "12x"}, "--size 12x");
    expect_usage_error(command, track, out, {"--size", "0x100"}, "--size 0x100");
    expect_usage_error(command, track, out, {"--size", "8192x8193"}, "--size 8192x8193");
    expect_usage_error(command, track, out, {"--tonemap", "filmic"}, "--tonemap filmic");
    expect_usage_error(command, track, out, {"--players", "3"}, "--players");
    expect_usage_error(command, track, out, {"--fps", "0"}, "--fps");
    expect_usage_error(command, track, out, {"--exposure", "nan"}, "--exposure");
  }
  expect_usage_error("render", track, out, {"--frames", "0"}, "--frames");
  expect_usage_error("play", track, out, {"--screenshot", (dir / "shot.jpg").string()}, "shot.jpg");
  // Nothing was written for any of them.
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir / "shot.jpg"));
  // render needs its output folder.
  const RunResult no_out = run_probekit({"render", track, "--no-video"});
  EXPECT_EQ(no_out.exit_code, kUsage) << no_out.err;
  EXPECT_NE(no_out.err.find("--out"), std::string::npos) << no_out.err;
}

TEST(CliRender, AMissingSceneOrCarIsAnIoErrorNamingTheFile) {
  probekit::testing::ScratchDir dir("probekit-cli-render");
  const std::string missing = (dir / "no-such-track.glb").string();
  for (const std::string command : {"render", "play"}) {
    std::vector<std::string> args = {command, missing};
    if (command == "render") args.insert(args.end(), {"-o", (dir / "out").string(), "--no-video"});
    const RunResult r = run_probekit(args);
    EXPECT_EQ(r.exit_code, kIo) << command << ": " << r.err;
    EXPECT_EQ(r.err.rfind("probekit: error: " + missing, 0), 0u) << command << ": " << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
  }
  // So is a missing --car model.
  const std::string track = small_track(dir.path());
  const std::string car = (dir / "no-such-car.glb").string();
  const RunResult r = run_probekit({"render", track, "--car", car, "-o", (dir / "out").string(), "--no-video"});
  EXPECT_EQ(r.exit_code, kIo) << r.err;
  EXPECT_EQ(r.err.rfind("probekit: error: " + car, 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliRender, AWorldOfAnotherSceneIsRefusedNamingTheWorld) {
  probekit::testing::ScratchDir dir("probekit-cli-render");
  const std::string track = small_track(dir.path());
  const fs::path world = dir / "far-away.probes";
  write_far_away_world(world);
  for (const std::string command : {"render", "play"}) {
    std::vector<std::string> args = {command, track, world.string()};
    if (command == "render") args.insert(args.end(), {"-o", (dir / "out").string(), "--no-video"});
    const RunResult r = run_probekit(args);
    EXPECT_EQ(r.exit_code, kData) << command << ": " << r.err;
    EXPECT_EQ(r.err.rfind("probekit: error: " + world.string(), 0), 0u) << command << ": " << r.err;
    EXPECT_NE(r.err.find("none of the world's 1 volumes"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("track.glb"), std::string::npos) << "the message should name the scene: " << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  // A world file that is not a world at all is bad data too, named.
  const fs::path junk = dir / "junk.probes";
  std::ofstream(junk, std::ios::binary) << "not a probe world";
  const RunResult r = run_probekit({"render", track, junk.string(), "-o", (dir / "out").string(), "--no-video"});
  EXPECT_EQ(r.exit_code, kData) << r.err;
  EXPECT_EQ(r.err.rfind("probekit: error: " + junk.string(), 0), 0u) << r.err;
}

TEST(CliPlay, WithoutADisplayItSaysOneIsNeeded) {
  probekit::testing::ScratchDir dir("probekit-cli-play");
  const std::string track = small_track(dir.path());
  const fs::path shot = dir / "shot.png";
  const RunResult r = run_program(
      {PROBEKIT_CLI_PATH, "play", track, "--size", "160x90", "--frames", "1", "--screenshot", shot.string()},
      {"DISPLAY", "WAYLAND_DISPLAY"}, std::chrono::seconds(60));
  EXPECT_FALSE(r.timed_out);
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_GT(r.exit_code, 0) << "a clean exit with an error, not a crash: " << r.err;
  EXPECT_EQ(r.err.rfind("probekit: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("cannot open a window"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("DISPLAY"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(shot));
}

}  // namespace
}  // namespace probekit::cli::test
