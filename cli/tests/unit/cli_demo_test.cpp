// probekit demo end to end through the real program, on a short track at draft quality: every
// phase runs, every file the report links exists, and the report's figures agree with the world
// file and with each other.
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <regex>
#include <set>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/format/probes_file.h"

namespace probekit::cli::test {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> small_demo(const fs::path& out) {
  return {
      "demo", "--out",           out.string(), "--length",         "300", "--seed",           "2",  "--face-size",
      "4",    "--samples",       "1",          "--bounces",        "1",   "--envmap-size",    "8",  "--envmap-samples",
      "1",    "--verify-points", "6",          "--verify-normals", "2",   "--verify-samples", "16", "--preview-width",
      "128",  "--previews",      "2",          "--race-frames",    "2",   "--race-size",      "160x90", "--threads", "2"};
}

// A run that must succeed: when it does not, its exit code and error output are the message.
::testing::AssertionResult runs(const std::vector<std::string>& args) {
  const RunResult r = run_probekit(args);
  if (r.exit_code == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "exit " << r.exit_code << ": " << r.err;
}

TEST(CliDemo, RunsEndToEndAndTheReportAgreesWithTheWorld) {
  probekit::testing::ScratchDir dir("probekit-cli-demo");
  const fs::path out = dir / "demo";  // created by the demo
  const RunResult r = run_probekit(small_demo(out));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* phase : {"generate", "bake", "envmaps", "verify", "previews", "report"}) {
    EXPECT_NE(r.out.find(phase), std::string::npos) << phase;
  }

  // Every file the page links to (href and src) exists and is not empty.
  const std::string html = slurp(out / "index.html");
  ASSERT_FALSE(html.empty());
  const std::regex link(R"re((?:src|href)="([^"#:]+)")re");
  std::set<std::string> linked;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), link); it != std::sregex_iterator(); ++it) {
    linked.insert((*it)[1].str());
  }
  for (const char* must : {"world.probes", "track.glb", "verify.png", "map.png", "preview-start-finish.png",
                           "preview-tunnel.png", "demo.json", "world.bake.json"}) {
    EXPECT_TRUE(linked.count(must)) << must << " is not linked from index.html";
  }
  for (const std::string& f : linked) {
    ASSERT_TRUE(fs::exists(out / f)) << f;
    EXPECT_GT(fs::file_size(out / f), 0u) << f;
  }
  EXPECT_EQ(slurp(out / "preview-tunnel.png").substr(1, 3), "PNG");

  const nlohmann::json j = nlohmann::json::parse(slurp(out / "demo.json"));
  EXPECT_EQ(j["format"], "probekit.demo");
  // The race: rendered where the machine has OpenGL 4.5, else skipped saying why.
  const nlohmann::json& race = j["race"];
  if (race["rendered"].get<bool>()) {
    EXPECT_EQ(race["frames"], 2);
    EXPECT_EQ(race["size"][0], 160);
    EXPECT_EQ(slurp(out / "race" / "frame_0000.png").substr(1, 3), "PNG");
    EXPECT_EQ(race["lighting_modes"].size(), 4u);
    for (const auto& m : race["lighting_modes"]) {
      EXPECT_EQ(slurp(out / m["still"].get<std::string>()).substr(1, 3), "PNG") << m["mode"];
    }
    EXPECT_EQ(race["views"].size(), 4u);
    EXPECT_EQ(race["passes"].back()["name"], "frame");
    EXPECT_NE(slurp(out / "index.html").find("The race on the real-time renderer"), std::string::npos);
  } else {
    EXPECT_FALSE(race["skipped_because"].get<std::string>().empty());
  }
  // The figures agree with each other ...
  std::uint64_t probes = 0, found = 0, relocated = 0, filled = 0, left_invalid = 0;
  for (const auto& v : j["validity"]) {
    probes += v["probes"].get<std::uint64_t>();
    found += v["invalid_found"].get<std::uint64_t>();
    relocated += v["relocated"].get<std::uint64_t>();
    filled += v["filled"].get<std::uint64_t>();
    left_invalid += v["invalid_in_world"].get<std::uint64_t>();
  }
  EXPECT_EQ(probes, j["bake"]["probes"].get<std::uint64_t>());
  EXPECT_EQ(found, relocated + filled);
  EXPECT_EQ(left_invalid, filled);  // relocated probes are valid again, filled ones keep their flag
  EXPECT_GT(found, 0u);             // the layer under the asphalt is inside the ground
  EXPECT_LT(found, probes / 2);
  const double total = j["phases"]["total"].get<double>();
  double parts = 0.0;
  for (const auto& [name, seconds] : j["phases"].items()) {
    if (name != "total") parts += seconds.get<double>();
  }
  EXPECT_LE(parts, total * 1.001 + 1e-3);
  EXPECT_GT(j["cpu_seconds"]["bake"].get<double>(), 0.0);
  EXPECT_GE(j["cpu_seconds"]["total"].get<double>(), j["cpu_seconds"]["bake"].get<double>());
  EXPECT_GT(j["verify"]["points"].get<int>(), 0);
  EXPECT_EQ(j["previews"].size(), 2u);
  // ... and with the world file.
  const RunResult inspect = run_probekit({"inspect", (out / "world.probes").string(), "--json"});
  ASSERT_EQ(inspect.exit_code, 0) << inspect.err;
  const nlohmann::json info = nlohmann::json::parse(inspect.out);
  EXPECT_EQ(info["probes"].get<std::uint64_t>(), probes) << inspect.out;
  EXPECT_EQ(j["encodings"][0]["file_bytes"].get<std::uint64_t>(), fs::file_size(out / "world.probes"));
  EXPECT_GE(j["envmaps"].size(), 2u);  // the tunnel's map and the sky's
  for (const auto& m : j["envmaps"]) EXPECT_TRUE(fs::exists(out / m["file"].get<std::string>()));
  // The bake log names the same maps (it once said none were made).
  const nlohmann::json log = nlohmann::json::parse(slurp(out / "world.bake.json"));
  ASSERT_TRUE(log["environment_maps"].is_object()) << log["environment_maps"].dump();
  EXPECT_EQ(log["environment_maps"]["count"].get<std::size_t>(), j["envmaps"].size());
  EXPECT_TRUE(log["timings"].contains("environment_map_seconds"));
}

// A demo killed part way (SIGKILL: no handler runs) leaves the output folder as the last
// complete run left it, not a mix of the two runs; the next run removes the dead run's staging.
TEST(CliDemo, AKilledDemoLeavesTheLastCompleteRunInPlace) {
  probekit::testing::ScratchDir dir("probekit-cli-demo");
  const fs::path out = dir / "demo";
  ASSERT_TRUE(runs(small_demo(out)));
  const std::string track = slurp(out / "track.glb"), world = slurp(out / "world.probes");
  std::vector<std::string> other = small_demo(out);
  other[6] = "7";  // another seed: another track and world
  const std::string log_out = (dir / "stdout").string(), log_err = (dir / "stderr").string();
  const pid_t pid = spawn_probekit(other, log_out, log_err);
  ASSERT_GT(pid, 0);
  const auto start = std::chrono::steady_clock::now();
  while (slurp(log_out).find("  bake ") == std::string::npos &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);  // after generate wrote the new track.glb (into the staging folder)
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(slurp(out / "track.glb") == track) << "the killed run replaced track.glb";
  EXPECT_TRUE(slurp(out / "world.probes") == world);
  ASSERT_TRUE(runs(small_demo(out)));
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_NE(entry.path().filename().string().rfind(".partial-", 0), 0u) << entry.path() << " was left behind";
  }
}

// Ctrl-C, SIGTERM or SIGHUP at two moments (once the bake is done; once the maps are):
// the demo stops, exit 130, the folder holds the last complete run and nothing of this one.
struct DemoSignal {
  int signal;
  const char* after;  // the progress line the signal follows
};

class CliDemoCancel : public ::testing::TestWithParam<DemoSignal> {};

TEST_P(CliDemoCancel, StopsAndLeavesTheLastCompleteRun) {
  probekit::testing::ScratchDir dir("probekit-cli-demo");
  const fs::path out = dir / "demo";
  ASSERT_TRUE(runs(small_demo(out)));
  std::set<std::string> before;
  for (const auto& entry : fs::directory_iterator(out)) before.insert(entry.path().filename().string());
  const std::string track = slurp(out / "track.glb"), world = slurp(out / "world.probes");
  std::vector<std::string> other = small_demo(out);
  other[6] = "7";  // --seed
  const std::string log_out = (dir / "stdout").string(), log_err = (dir / "stderr").string();
  const pid_t pid = spawn_probekit(other, log_out, log_err);
  ASSERT_GT(pid, 0);
  const auto start = std::chrono::steady_clock::now();
  while (slurp(log_out).find(GetParam().after) == std::string::npos &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, GetParam().signal);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed instead of stopping: " << slurp(log_err);
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(log_err) << slurp(log_out);
  EXPECT_NE(slurp(log_err).find("cancelled"), std::string::npos) << slurp(log_err);
  EXPECT_TRUE(slurp(out / "track.glb") == track);
  EXPECT_TRUE(slurp(out / "world.probes") == world);
  std::set<std::string> after;
  for (const auto& entry : fs::directory_iterator(out)) after.insert(entry.path().filename().string());
  EXPECT_EQ(after, before) << "a staging folder or a lock file was left, or a file added";
}

INSTANTIATE_TEST_SUITE_P(Signals, CliDemoCancel,
                         ::testing::Values(DemoSignal{SIGINT, "  bake "}, DemoSignal{SIGTERM, "  bake "},
                                           DemoSignal{SIGHUP, "envmaps "}),
                         [](const ::testing::TestParamInfo<DemoSignal>& p) {
                           const int s = p.param.signal;
                           return std::string(s == SIGINT ? "SIGINT" : s == SIGTERM ? "SIGTERM" : "SIGHUP") +
                                  (p.param.after[0] == ' ' ? "AfterTheBake" : "AfterTheMaps");
                         });

TEST(CliDemo, TheSameSeedGivesTheSameTrackAndWorldBytes) {
  probekit::testing::ScratchDir dir("probekit-cli-demo");
  std::vector<std::string> one = small_demo(dir / "one"), two = small_demo(dir / "two");
  two.back() = "1";  // --threads 1 against 2: the bake is deterministic across thread counts
  ASSERT_TRUE(runs(one));
  ASSERT_TRUE(runs(two));
  const auto world = read_probes_file(dir / "one" / "world.probes");
  ASSERT_TRUE(world.ok() && !world->environment_maps.empty());
  const std::string map = world->environment_maps[0].path;
  for (const std::string& file : {std::string("track.glb"), std::string("world.probes"), map,
                                  std::string("preview-tunnel.png")}) {
    const std::string a = slurp(dir / "one" / file), b = slurp(dir / "two" / file);
    EXPECT_FALSE(a.empty()) << file;
    EXPECT_TRUE(a == b) << file << " differs between two runs with the same seed";
  }
}

TEST(CliDemo, RejectsBadSettingsWithUsageErrors) {
  probekit::testing::ScratchDir dir("probekit-cli-demo");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"demo", "--out", (dir / "a").string(), "--length", "50"},
        std::vector<std::string>{"demo", "--out", (dir / "b").string(), "--envmap-size", "48"},
        std::vector<std::string>{"demo", "--out", (dir / "c").string(), "--previews", "9"}}) {
    const RunResult r = run_probekit(args);
    EXPECT_EQ(r.exit_code, 2) << args.back() << ": " << r.err;
    EXPECT_FALSE(fs::exists(fs::path(args[2]) / "index.html")) << args[2];
  }
}

TEST(CliDemo, AnOutputPathThatIsAFileIsAnError) {
  probekit::testing::ScratchDir dir("probekit-cli-demo");
  const fs::path file = dir / "taken";
  { std::ofstream(file) << "x"; }
  const RunResult r = run_probekit({"demo", "--out", file.string(), "--length", "300"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("taken"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace probekit::cli::test
