// probekit verify and preview through the real program: a tiny open-sky scene (one small black
// quad far below) under a constant sky, a world that holds that sky exactly (verify finds no
// error), the same world at half strength (caught by --max-p95), the picture's size, and the
// failure contract: missing or bad files exit 1 with "probekit: error: <file>: ...", usage
// errors exit 2.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <stb_image.h>

#include "cli_runner.h"
#include "probekit/io/environment_io.h"

namespace probekit::cli::test {
namespace {

// One black 1 x 1 m quad 50 m below the origin: a valid scene that blocks almost nothing.
constexpr const char* kSceneGltf =
    R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"name":"floor","mesh":0}],)"
    R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"material":0}]}],)"
    R"("materials":[{"pbrMetallicRoughness":{"baseColorFactor":[0,0,0,1]}}],)"
    R"("buffers":[{"byteLength":60,"uri":"data:application/octet-stream;base64,AAAAvwAASMIAAAC/AAAAvwAASMIAAAA/AAAAPwAASMIAAAA/AAAAPwAASMIAAAC/AAABAAIAAAACAAMA"}],)"
    R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48,"target":34962},{"buffer":0,"byteOffset":48,"byteLength":12,"target":34963}],)"
    R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-0.5,-50,-0.5],"max":[0.5,-50,0.5]},)"
    R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}]})";

// A world whose every probe (and the global probe) is a constant radiance L: c_0 = 2 sqrt(pi) L.
std::string constant_world_json(float radiance) {
  const double c0 = 2.0 * std::sqrt(3.14159265358979323846) * radiance;
  std::string probe = "[[" + std::to_string(c0) + ", " + std::to_string(c0) + ", " + std::to_string(c0) + "]";
  for (int i = 1; i < 9; ++i) probe += ", [0, 0, 0]";
  probe += "]";
  return R"({"format": "probekit.world", "version": 1, "global_probe": )" + probe +
         R"(, "volumes": [{"name": "air", "centre": [0, 1, 0], "half_extents": [2, 1, 2], "density": [2, 2, 2],)"
         R"( "fade_distance": [0.5, 0.5, 0.5], "probes": {"fill": )" +
         probe + "}}]}";
}

class CliVerify : public ::testing::Test {
 protected:
  void SetUp() override {
    std::ofstream(scene_) << kSceneGltf;
    std::ofstream(world_) << constant_world_json(1.0f);
    std::ofstream(half_world_) << constant_world_json(0.5f);
    io::EnvironmentImage sky;
    sky.layout = io::EnvironmentLayout::latlong;
    sky.image = io::ImageRgb(16, 8);
    std::fill(sky.image.pixels.begin(), sky.image.pixels.end(), 1.0f);
    io::EnvironmentWriteOptions options;
    options.pixel_type = io::ExrPixelType::float32;
    ASSERT_TRUE(io::write_environment_exr(sky_, sky, options).ok());
  }

  std::vector<std::string> quick_verify(const std::string& world) const {
    return {"verify", scene_,
            world,    "--sky",
            sky_,     "--points",
            "4",      "--normals",
            "3",      "--samples",
            "64",     "--floor-face-size",
            "4",      "--floor-samples",
            "1"};
  }
  std::vector<std::string> quick_preview(const std::string& out) const {
    return {"preview", scene_,
            world_,    "-o",
            out,       "--sky",
            sky_,      "--width",
            "200",     "--height",
            "150",     "--spheres",
            "2",       "--reference-face-size",
            "4",       "--reference-samples",
            "1",       "--antialias",
            "1",       "--camera",
            "0",       "1",
            "5",       "0",
            "1",       "0"};
  }

  probekit::testing::ScratchDir dir_{"probekit-cli-verify"};
  std::string scene_ = (dir_ / "scene.gltf").string();
  std::string world_ = (dir_ / "world.json").string();
  std::string half_world_ = (dir_ / "half.json").string();
  std::string sky_ = (dir_ / "sky.exr").string();
};

TEST_F(CliVerify, ExactWorldHasNoErrorAndWritesJsonAndFigure) {
  auto args = quick_verify(world_);
  const std::string figure = (dir_ / "errors.png").string();
  args.insert(args.end(), {"--json", "--figure", figure});
  const RunResult r = run_probekit(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["points_used"], 4);
  EXPECT_EQ(j["samples"].size(), 12u);
  // A constant sky is exact in L2 and the world holds it: no error anywhere.
  EXPECT_LT(j["error"]["world"]["max"].get<double>(), 1e-3);
  EXPECT_LT(j["error"]["floor"]["max"].get<double>(), 1e-3);
  int w = 0, h = 0, n = 0;
  stbi_uc* pixels = stbi_load(figure.c_str(), &w, &h, &n, 3);
  ASSERT_NE(pixels, nullptr);
  EXPECT_EQ(w, 800);
  EXPECT_EQ(h, 440);
  stbi_image_free(pixels);
}

TEST_F(CliVerify, TablePrintsTheThreeErrorRows) {
  const RunResult r = run_probekit(quick_verify(world_));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("world lookup vs reference"), std::string::npos);
  EXPECT_NE(r.out.find("(floor)"), std::string::npos);
  EXPECT_NE(r.out.find("world lookup vs exact L2"), std::string::npos);
  EXPECT_NE(r.out.find("4 of 4 points placed"), std::string::npos);
}

TEST_F(CliVerify, MaxP95CatchesAWrongWorld) {
  auto args = quick_verify(half_world_);
  args.insert(args.end(), {"--max-p95", "0.1"});
  const RunResult r = run_probekit(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("probekit: error: " + half_world_ + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("above --max-p95"), std::string::npos);
  // The exact world passes the same gate.
  args = quick_verify(world_);
  args.insert(args.end(), {"--max-p95", "0.1"});
  EXPECT_EQ(run_probekit(args).exit_code, 0);
}

// A world baked under the constant sky, its log beside it; verify finds the sky there.
class CliVerifyBakedSky : public CliVerify {
 protected:
  void SetUp() override {
    CliVerify::SetUp();
    std::ofstream(volumes_) << R"({"volumes": [{"name": "air", "centre": [0, 1, 0], "half_extents": [1, 0.5, 1],)"
                               R"( "density": [2, 2, 2]}]})";
    const RunResult r = run_probekit({"bake", scene_, "-o", baked_, "--volumes", volumes_, "--sky", sky_, "--face-size",
                                      "4", "--samples", "1", "--bounces", "1", "--progress", "none", "--no-envmaps"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  nlohmann::json verify_json(std::vector<std::string> extra, RunResult* run = nullptr) const {
    auto args = quick_verify(baked_);
    args.erase(args.begin() + 3, args.begin() + 5);  // the --sky of quick_verify
    args.push_back("--json");
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = run_probekit(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    if (run != nullptr) *run = r;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
  }
  std::string volumes_ = (dir_ / "volumes.json").string();
  std::string baked_ = (dir_ / "baked.probes").string();
};

TEST_F(CliVerifyBakedSky, VerifyUsesTheSkyOfTheBakeLog) {
  RunResult plain_run;
  const nlohmann::json plain = verify_json({}, &plain_run);
  const nlohmann::json given = verify_json({"--sky", sky_});
  ASSERT_FALSE(plain.is_null());
  ASSERT_FALSE(given.is_null());
  // Without --sky the references see the bake's sky: the same report as with it.
  EXPECT_EQ(plain["error"]["world"], given["error"]["world"]);
  EXPECT_EQ(plain["mean_reference_luminance"], given["mean_reference_luminance"]);
  EXPECT_LT(plain["error"]["world"]["median"].get<double>(), 0.02);
  EXPECT_NE(plain_run.err.find("the bake's light"), std::string::npos) << plain_run.err;
  // Without the log, the old default (no sky: black references) is far off, and a note says so.
  RunResult no_log_run;
  const nlohmann::json no_log = verify_json({"--no-bake-log"}, &no_log_run);
  EXPECT_GT(no_log["error"]["world"]["median"].get<double>(), 1.0);
  std::filesystem::remove(dir_ / "baked.bake.json");
  RunResult missing_run;
  const nlohmann::json missing = verify_json({}, &missing_run);
  EXPECT_GT(missing["error"]["world"]["median"].get<double>(), 1.0);
  EXPECT_NE(missing_run.err.find("no bake log beside the world"), std::string::npos) << missing_run.err;
  EXPECT_NE(missing_run.err.find("was not found"), std::string::npos) << missing_run.err;
}

TEST_F(CliVerifyBakedSky, ASkyOtherThanTheBakesIsWarnedAbout) {
  RunResult r;
  verify_json({"--sky", "none"}, &r);
  EXPECT_NE(r.err.find("probekit: warning: the sky given, none, differs from the sky the world was baked with"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("sky.exr"), std::string::npos) << r.err;
  verify_json({"--sky-intensity", "2"}, &r);
  EXPECT_NE(r.err.find("differs from the sky the world was baked with"), std::string::npos) << r.err;
  verify_json({"--bounces", "2"}, &r);
  EXPECT_NE(r.err.find("--bounces differs from the bake's setting"), std::string::npos) << r.err;
  verify_json({"--sky", sky_}, &r);
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
}

TEST_F(CliVerifyBakedSky, PreviewUsesTheSkyOfTheBakeLog) {
  auto args = quick_preview((dir_ / "p.png").string());
  args[2] = baked_;
  args.erase(args.begin() + 5, args.begin() + 7);  // its --sky
  const RunResult r = run_probekit(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("the bake's light"), std::string::npos) << r.err;
  // The constant sky is exact in L2 and the world holds it: the spheres' probe error is small
  // (it is 100 % against a black reference).
  EXPECT_NE(r.out.find("probe error 0."), std::string::npos) << r.out;
}

TEST_F(CliVerifyBakedSky, RegionHeightBandKindsAndLeaks) {
  RunResult r;
  const nlohmann::json j = verify_json({"--region", "0,0.5,-1,1,1.5,1", "--height-band", "50.7,51.2"}, &r);
  ASSERT_FALSE(j.is_null());
  for (const auto& sample : j["samples"]) {
    EXPECT_GE(sample["position"][0].get<double>(), 0.0);
    EXPECT_GE(sample["position"][1].get<double>(), 0.7 - 1e-4);
    EXPECT_LE(sample["position"][1].get<double>(), 1.2 + 1e-4);
  }
  EXPECT_EQ(j["kinds"][0]["kind"], "air");
  EXPECT_TRUE(j.contains("leak_share"));
  EXPECT_TRUE(j["worst_points"][0].contains("lit_by"));
  const RunResult table =
      run_probekit({"verify", scene_, baked_, "--points", "2", "--normals", "2", "--samples", "16", "--floor-face-size",
                    "2", "--floor-samples", "1", "--region", "0,0.5,-1,1,1.5,1"});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("per volume kind"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("lit by"), std::string::npos) << table.out;
  EXPECT_EQ(run_probekit({"verify", scene_, baked_, "--region", "1,1,1"}).exit_code, 2);
  EXPECT_EQ(run_probekit({"verify", scene_, baked_, "--region", "1,1,1,0,0,0"}).exit_code, 2);
  EXPECT_EQ(run_probekit({"verify", scene_, baked_, "--height-band", "2,1"}).exit_code, 2);
  EXPECT_EQ(run_probekit({"verify", scene_, baked_, "--height-band", "x,1"}).exit_code, 2);
}

TEST_F(CliVerify, MissingAndBadFilesFailNamingTheFile) {
  // Exit 3 for a file that cannot be read or written, 1 for one that holds bad data.
  const std::string missing_scene = (dir_ / "nope.gltf").string();
  RunResult r = run_probekit({"verify", missing_scene, world_});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err.rfind("probekit: error: " + missing_scene + ": ", 0), 0u) << r.err;

  const std::string missing_world = (dir_ / "nope.probes").string();
  r = run_probekit({"verify", scene_, missing_world});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err.rfind("probekit: error: " + missing_world + ": ", 0), 0u) << r.err;

  const std::string garbage = (dir_ / "garbage.probes").string();
  std::ofstream(garbage) << "this is not a probe world";
  r = run_probekit({"verify", scene_, garbage});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("probekit: error: " + garbage + ": ", 0), 0u) << r.err;

  const std::string bad_json = (dir_ / "bad.json").string();
  std::ofstream(bad_json) << R"({"format": "probekit.world", "version": 1, "volumes": 3})";
  r = run_probekit({"preview", scene_, bad_json, "-o", (dir_ / "x.png").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("probekit: error: " + bad_json + ": ", 0), 0u) << r.err;

  const std::string missing_sky = (dir_ / "nosky.exr").string();
  r = run_probekit({"verify", scene_, world_, "--sky", missing_sky});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err.rfind("probekit: error: " + missing_sky + ": ", 0), 0u) << r.err;

  const std::string no_folder = (dir_ / "no" / "such" / "out.png").string();
  r = run_probekit(quick_preview(no_folder));
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find(no_folder), std::string::npos) << r.err;
}

TEST_F(CliVerify, UsageErrorsExitTwo) {
  EXPECT_EQ(run_probekit({"verify", scene_}).exit_code, 2);
  EXPECT_EQ(run_probekit({"verify", scene_, world_, "--points", "0"}).exit_code, 2);
  RunResult r = run_probekit({"preview", scene_, world_, "-o", (dir_ / "out.jpg").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("probekit: usage: ", 0), 0u) << r.err;
  EXPECT_EQ(run_probekit({"preview", scene_, world_, "-o", (dir_ / "o.png").string(), "--sphere", "1,2"}).exit_code, 2);
  EXPECT_EQ(
      run_probekit({"preview", scene_, world_, "-o", (dir_ / "o.png").string(), "--camera", "1", "2", "3"}).exit_code,
      2);
}

TEST_F(CliVerify, PreviewWritesAPictureOfTheAskedWidth) {
  const std::string out = (dir_ / "preview.png").string();
  const RunResult r = run_probekit(quick_preview(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + out), std::string::npos);
  EXPECT_NE(r.out.find("sphere 2"), std::string::npos);
  int w = 0, h = 0, n = 0;
  stbi_uc* pixels = stbi_load(out.c_str(), &w, &h, &n, 3);
  ASSERT_NE(pixels, nullptr);
  EXPECT_EQ(w, 200);
  EXPECT_GT(h, 150);  // the view plus the close-up panel
  stbi_image_free(pixels);
}

// A signal during the capture: exit 130, neither the map nor its picture written.
TEST_F(CliVerify, EnvmapStopsOnASignalWithNothingWritten) {
  const std::string exr = (dir_ / "env.exr").string();
  std::ofstream(exr) << "an earlier map";
  std::string err;
  const int code = signal_probekit_once({"envmap", scene_, "--at", "0,1,0", "-o", exr, "--sky", sky_, "--face-size",
                                         "256", "--samples", "16", "--picture", (dir_ / "levels.png").string()},
                                        dir_ / ".env.exr.lock", SIGINT, dir_.path(), &err);
  EXPECT_EQ(code, 130) << err;
  EXPECT_EQ(slurp(exr), "an earlier map");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "levels.png"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / ".env.exr.lock"));
}

TEST_F(CliVerify, EnvmapWritesAMipMappedCubeOfTheSky) {
  const std::string exr = (dir_ / "env.exr").string();
  const std::string picture = (dir_ / "levels.png").string();
  const RunResult r = run_probekit({"envmap", scene_, "--at", "0,1,0", "-o", exr, "--sky", sky_, "--face-size", "8",
                                    "--samples", "1", "--prefilter-samples", "8", "--picture", picture});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("4 prefiltered levels"), std::string::npos) << r.out;
  // io's reader sees an OpenEXR cube map; level 0 is the constant sky (the quad far below covers
  // a sliver of the -Y face at most).
  auto env = io::read_environment(exr);
  ASSERT_TRUE(env.ok()) << env.error().to_string();
  EXPECT_EQ(env->source_layout, io::SourceLayout::openexr_cube);
  EXPECT_EQ(env->environment.face_size(), 8);
  EXPECT_FLOAT_EQ(env->environment.image.at(3, 2 * 8 + 3).y, 1.0f);  // a +Y texel
  int w = 0, h = 0, n = 0;
  stbi_uc* pixels = stbi_load(picture.c_str(), &w, &h, &n, 3);
  ASSERT_NE(pixels, nullptr);
  stbi_image_free(pixels);

  EXPECT_EQ(run_probekit({"envmap", scene_, "--at", "0,1", "-o", exr}).exit_code, 2);
  EXPECT_EQ(run_probekit({"envmap", scene_, "--at", "0,1,0", "-o", exr, "--face-size", "24"}).exit_code, 2);
  const std::string missing = (dir_ / "none.gltf").string();
  const RunResult m = run_probekit({"envmap", missing, "--at", "0,1,0", "-o", exr});
  EXPECT_EQ(m.exit_code, 3);
  EXPECT_EQ(m.err.rfind("probekit: error: " + missing + ": ", 0), 0u) << m.err;
}

}  // namespace
}  // namespace probekit::cli::test
