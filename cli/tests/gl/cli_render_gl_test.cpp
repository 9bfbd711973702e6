// probekit render and probekit play through the real program on the machine's OpenGL 4.5 (Mesa's
// llvmpipe without a GPU): the frames, render.json and the WebM of a small track race, the same
// bytes when rendered again, and a scripted play run under Xvfb. Each test skips with the
// program's message when the machine cannot give an OpenGL 4.5 core context. Sizes are small
// (160x90, two frames) so that each render takes a few seconds on two cores.
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "gl/cli_render_util.h"
#include "probekit/runtime/format/probes_file.h"

namespace probekit::cli::test {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::set<std::string> files_in(const fs::path& folder) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(folder)) names.insert(e.path().filename().string());
  return names;
}

// A world for any 400 m track: one volume of 2x2x2 probes over a square kilometre round the
// origin, every probe (and the global probe) a constant sky-blue radiance, so that render can
// light the race from probes without a bake.
void write_covering_world(const fs::path& path) {
  ProbeWorld world;
  const float radiance[3] = {0.6f, 0.7f, 0.9f};
  for (int c = 0; c < 3; ++c) world.global_probe.at(c, 0) = radiance[c] * 3.5449077f;  // L00 = L sqrt(4 pi)
  ProbeVolume v;
  v.name = "everything";
  v.box.centre = {0.0f, 0.0f, 0.0f};
  v.box.half_extents = {500.0f, 100.0f, 500.0f};
  v.fade_distance = {10.0f, 10.0f, 10.0f};
  v.density = {2, 2, 2};
  v.probes.assign(8, world.global_probe);
  v.validity.assign(8, 1);
  world.volumes.push_back(v);
  const Status s = write_probes_file(path.string(), world);
  ASSERT_TRUE(s) << s.error().message;
}

TEST(CliRenderGl, FourPlayersOnATrackWriteTheFramesAndTheReport) {
  probekit::testing::ScratchDir dir("probekit-cli-render");
  const std::string track = small_track(dir.path());
  const fs::path out = dir / "out";  // created by render
  const RunResult r = run_render({"render",
                                  track,
                                  "-o",
                                  out.string(),
                                  "--players",
                                  "4",
                                  "--size",
                                  "160x90",
                                  "--frames",
                                  "2",
                                  "--fps",
                                  "24",
                                  "--start",
                                  "2",
                                  "--lighting",
                                  "vertex",
                                  "--static-lighting",
                                  "vertex",
                                  "--tonemap",
                                  "hable",
                                  "--exposure",
                                  "1.5",
                                  "--no-video"});
  PROBEKIT_SKIP_WITHOUT_GL(r);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("wrote 2 frames, render.json to " + out.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no video: --no-video was given"), std::string::npos) << r.out;
  EXPECT_EQ(files_in(out), (std::set<std::string>{"frame_0000.png", "frame_0001.png", "render.json"}));
  for (const char* name : {"frame_0000.png", "frame_0001.png"}) {
    const Png png = read_png(out / name);
    EXPECT_EQ(png.width, 160) << name;
    EXPECT_EQ(png.height, 90) << name;
    EXPECT_GT(png.distinct_colours(), 16u) << name << " looks blank";
  }
  // The race moves: the two frames differ.
  EXPECT_NE(slurp(out / "frame_0000.png"), slurp(out / "frame_0001.png"));

  const Json j = Json::parse(slurp(out / "render.json"), nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << "render.json does not parse";
  EXPECT_FALSE(j["renderer"]["gl_renderer"].get<std::string>().empty());
  EXPECT_NE(j["renderer"]["gl_version"].get<std::string>().find("4."), std::string::npos) << j["renderer"];
  EXPECT_EQ(j["scene"]["file"], track);
  EXPECT_EQ(j["scene"]["track"], true);
  EXPECT_GT(j["scene"]["static_draws"].get<int>(), 1);
  EXPECT_GT(j["scene"]["triangles"].get<int>(), 1000);
  EXPECT_TRUE(j["world"].is_null());
  const Json& s = j["settings"];
  EXPECT_EQ(s["size"], Json::array({160, 90}));
  EXPECT_EQ(s["players"], 4);
  EXPECT_EQ(s["lighting"], "vertex");
  EXPECT_EQ(s["tonemap"], "hable");
  EXPECT_NEAR(s["exposure"].get<double>(), 1.5, 1e-6);
  EXPECT_NEAR(s["frame_seconds"].get<double>(), 1.0 / 24.0, 1e-6);
  EXPECT_NEAR(s["start_time"].get<double>(), 2.0, 1e-6);
  EXPECT_EQ(s["probe_lighting"], false);
  EXPECT_TRUE(j["video"].is_null());
  EXPECT_EQ(j["no_video_because"], "--no-video was given");
  ASSERT_EQ(j["frames"].size(), 2u);
  for (std::size_t f = 0; f < 2; ++f) {
    const Json& frame = j["frames"][f];
    EXPECT_NEAR(frame["time"].get<double>(), 2.0 + static_cast<double>(f) / 24.0, 1e-5);
    std::set<std::string> passes;
    for (const Json& p : frame["passes"]) passes.insert(p["name"].get<std::string>());
    EXPECT_EQ(passes, (std::set<std::string>{"scene", "exposure", "tonemap"}));
    ASSERT_EQ(frame["views"].size(), 4u) << frame;
    for (const Json& v : frame["views"]) {
      EXPECT_GT(v["draws"].get<int>(), 0) << v;
      EXPECT_GT(v["culled"].get<int>(), 0) << "frustum culling dropped nothing: " << v;
      EXPECT_GT(v["triangles"].get<int>(), 0) << v;
      EXPECT_GT(v["average_luminance"].get<double>(), 0.0) << v;
    }
  }
  std::set<std::string> summary;
  for (const Json& p : j["summary"]) summary.insert(p["name"].get<std::string>());
  EXPECT_TRUE(summary.count("frame") && summary.count("cpu lighting") && summary.count("scene")) << j["summary"];
}

TEST(CliRenderGl, EncodesAWebmWhenFfmpegIsOnPath) {
  if (!on_path("ffmpeg")) GTEST_SKIP() << "ffmpeg is not on PATH: race.webm is not written (see the next test)";
  probekit::testing::ScratchDir dir("probekit-cli-render");
  const std::string track = small_track(dir.path());
  const fs::path out = dir / "out";
  const RunResult r =
      run_render({"render", track, "-o", out.string(), "--players", "1", "--size", "160x90", "--frames", "2"});
  PROBEKIT_SKIP_WITHOUT_GL(r);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("wrote 2 frames, render.json and race.webm"), std::string::npos) << r.out;
  // No partial file is left beside the video.
  EXPECT_EQ(files_in(out), (std::set<std::string>{"frame_0000.png", "frame_0001.png", "race.webm", "render.json"}));
  const std::string webm = slurp(out / "race.webm");
  ASSERT_GT(webm.size(), 4u);
  EXPECT_EQ(webm.substr(0, 4), std::string("\x1A\x45\xDF\xA3")) << "not an EBML (WebM) file";
  EXPECT_NE(webm.find("webm"), std::string::npos) << "the EBML DocType should be webm";
  const Json j = Json::parse(slurp(out / "render.json"), nullptr, false);
  ASSERT_FALSE(j.is_discarded());
  EXPECT_EQ(j["video"], "race.webm");
  EXPECT_FALSE(j.contains("no_video_because")) << j["no_video_because"];
}

TEST(CliRenderGl, WithoutFfmpegTheReportSaysWhyThereIsNoVideo) {
  probekit::testing::ScratchDir dir("probekit-cli-render");
  const std::string track = small_track(dir.path());
  const fs::path out = dir / "out";
  fs::create_directories(dir / "empty-bin");
  const RunResult r =
      run_render({"render", track, "-o", out.string(), "--players", "2", "--size", "160x90", "--frames", "1"}, 120,
                 {"LP_NUM_THREADS=2", "PATH=" + (dir / "empty-bin").string()});
  PROBEKIT_SKIP_WITHOUT_GL(r);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("no video: ffmpeg is not on PATH"), std::string::npos) << r.out;
  EXPECT_EQ(files_in(out), (std::set<std::string>{"frame_0000.png", "render.json"}));
  const Json j = Json::parse(slurp(out / "render.json"), nullptr, false);
  ASSERT_FALSE(j.is_discarded());
  EXPECT_TRUE(j["video"].is_null());
  EXPECT_EQ(j["no_video_because"], "ffmpeg is not on PATH");
  EXPECT_EQ(j["frames"][0]["views"].size(), 2u);
}

TEST(CliRenderGl, ARenderIntoTheFolderOfALongerOneLeavesNothingOfIt) {
  probekit::testing::ScratchDir dir("probekit-cli-render");
  const std::string track = small_track(dir.path());
  const fs::path out = dir / "out";
  const bool video = on_path("ffmpeg");
  std::vector<std::string> first_args = {"render", track,    "-o",     out.string(), "--players",
                                         "1",      "--size", "160x90", "--frames",   "3"};
  if (!video) first_args.push_back("--no-video");
  const RunResult first = run_render(first_args);
  PROBEKIT_SKIP_WITHOUT_GL(first);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  ASSERT_TRUE(fs::exists(out / "frame_0002.png"));
  ASSERT_EQ(fs::exists(out / "race.webm"), video);
  // frame_0001 and frame_0002 would otherwise stay (and ffmpeg would put them into a video), and
  // so would a race.webm of the three frames.
  const RunResult second = run_render(
      {"render", track, "-o", out.string(), "--players", "1", "--size", "160x90", "--frames", "1", "--no-video"});
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_NE(second.out.find("removed 2 later frames of an earlier render"), std::string::npos) << second.out;
  if (video) {
    EXPECT_NE(second.out.find("removed race.webm of an earlier render"), std::string::npos) << second.out;
  }
  EXPECT_EQ(files_in(out), (std::set<std::string>{"frame_0000.png", "render.json"}));
}

TEST(CliRenderGl, RendersTheSameBytesTwiceWithAProbeWorld) {
  probekit::testing::ScratchDir dir("probekit-cli-render");
  const std::string track = small_track(dir.path());
  const fs::path world = dir / "covering.probes";
  write_covering_world(world);
  std::string frames[2][2];
  for (int run = 0; run < 2; ++run) {
    const fs::path out = dir / ("run" + std::to_string(run));
    const RunResult r = run_render({"render", track, world.string(), "-o", out.string(), "--players", "2", "--size",
                                    "160x90", "--frames", "2", "--lighting", "object", "--no-video"});
    PROBEKIT_SKIP_WITHOUT_GL(r);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const Json j = Json::parse(slurp(out / "render.json"), nullptr, false);
    ASSERT_FALSE(j.is_discarded());
    EXPECT_EQ(j["world"], world.string());
    EXPECT_EQ(j["settings"]["probe_lighting"], true);
    EXPECT_EQ(j["settings"]["lighting"], "object");
    for (int f = 0; f < 2; ++f) {
      frames[run][f] = slurp(out / ("frame_000" + std::to_string(f) + ".png"));
      ASSERT_FALSE(frames[run][f].empty());
    }
    EXPECT_GT(read_png(out / "frame_0000.png").distinct_colours(), 16u);
  }
  EXPECT_EQ(frames[0][0], frames[1][0]) << "frame 0 differs between two identical runs";
  EXPECT_EQ(frames[0][1], frames[1][1]) << "frame 1 differs between two identical runs";
}

// A draft bake of the 400 m track takes under a second; every lighting mode of the cars and of
// the track then gives its own picture, and all of them differ from the scene's own light.
TEST(CliRenderGl, EveryLightingModeDrawsItsOwnPictureOfABakedWorld) {
  probekit::testing::ScratchDir dir("probekit-cli-render");
  const std::string track = small_track(dir.path());
  const std::string world = (dir / "track.probes").string();
  const RunResult bake = run_probekit({"bake", track, "-o", world, "--face-size", "4", "--samples", "1", "--bounces",
                                       "1", "--no-envmaps", "--progress", "none", "--no-log"});
  ASSERT_EQ(bake.exit_code, 0) << bake.err;
  const std::vector<std::vector<std::string>> variants = {{},
                                                          {world, "--lighting", "object"},
                                                          {world, "--lighting", "vertex"},
                                                          {world, "--lighting", "pixel"},
                                                          {world, "--static-lighting", "vertex"}};
  std::vector<std::string> pictures;
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const fs::path out = dir / ("v" + std::to_string(i));
    std::vector<std::string> args = {"render", track,      "-o", out.string(), "--players", "1",         "--size",
                                     "160x90", "--frames", "1",  "--exposure", "1",         "--no-video"};
    args.insert(args.begin() + 2, variants[i].begin(), variants[i].end());
    const RunResult r = run_render(args);
    PROBEKIT_SKIP_WITHOUT_GL(r);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const Json j = Json::parse(slurp(out / "render.json"), nullptr, false);
    ASSERT_FALSE(j.is_discarded());
    EXPECT_EQ(j["settings"]["probe_lighting"], !variants[i].empty()) << i;
    pictures.push_back(slurp(out / "frame_0000.png"));
    ASSERT_FALSE(pictures.back().empty());
  }
  for (std::size_t a = 0; a < pictures.size(); ++a) {
    for (std::size_t b = a + 1; b < pictures.size(); ++b) {
      EXPECT_NE(pictures[a], pictures[b]) << "variants " << a << " and " << b << " draw the same picture";
    }
  }
}

TEST(CliPlayGl, ARunUnderXvfbWritesTheScreenshotThatRenderWrites) {
  if (!on_path("xvfb-run")) GTEST_SKIP() << "xvfb-run is not on PATH (Debian: apt-get install xvfb xauth)";
  probekit::testing::ScratchDir dir("probekit-cli-play");
  const std::string track = small_track(dir.path());
  // The same race headless first: without OpenGL 4.5 at all the test skips; with it, play must
  // work, and its last frame is the frame render writes for the same settings and time (a frame
  // is a function of the settings and the time, whichever context draws it).
  const std::vector<std::string> race = {track, "--size", "320x180", "--frames", "3"};
  std::vector<std::string> render_args = {"render", "-o", (dir / "render").string(), "--no-video"};
  render_args.insert(render_args.end(), race.begin(), race.end());
  const RunResult headless = run_render(render_args);
  PROBEKIT_SKIP_WITHOUT_GL(headless);
  ASSERT_EQ(headless.exit_code, 0) << headless.err;
  const fs::path shot = dir / "shot.png";
  std::vector<std::string> play = {"xvfb-run", "-a", "-s", "-screen 0 1280x720x24", PROBEKIT_CLI_PATH, "play"};
  play.insert(play.end(), race.begin(), race.end());
  play.insert(play.end(), {"--screenshot", shot.string()});
  const RunResult r = run_program(play, kRenderEnv, std::chrono::seconds(120));
  ASSERT_FALSE(r.timed_out) << r.out << r.err;
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("renderer: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("OpenGL 4.5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wrote " + shot.string()), std::string::npos) << r.out;
  const Png png = read_png(shot);
  EXPECT_EQ(png.width, 320);
  EXPECT_EQ(png.height, 180);
  EXPECT_GT(png.distinct_colours(), 16u) << "the screenshot is (nearly) a single colour";
  EXPECT_EQ(slurp(shot), slurp(dir / "render" / "frame_0002.png")) << "play's third frame is not render's";
}

}  // namespace
}  // namespace probekit::cli::test
