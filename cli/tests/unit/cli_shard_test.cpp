// Distributed bakes through the real program: a reduced race track (probekit track, volumes in
// node extras, one tunnel with its environment map) baked by 3 concurrent shard processes and
// merged equals the single bake byte for byte (world and maps); --shard 0/1 equals the plain
// bake; an empty shard; --shard usage errors; every refusal of probekit merge.
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include "cli_runner.h"
#include "probekit/bake/env_map.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/format/probes_file.h"

namespace probekit::cli::test {
namespace {

namespace fs = std::filesystem;

// A 300 m lap with coarse probes: 13 volumes, about 470 probes.
fs::path make_track(const fs::path& dir) {
  const fs::path glb = dir / "track.glb";
  const RunResult r = run_probekit({"track", "--length", "300", "--export", glb.string(), "--spacing-along", "8",
                                    "--spacing-across", "8", "--spacing-up", "6"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return glb;
}

std::vector<std::string> bake_args(const fs::path& scene, const fs::path& world, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"bake",
                                scene.string(),
                                "-o",
                                world.string(),
                                "--face-size",
                                "4",
                                "--samples",
                                "1",
                                "--bounces",
                                "1",
                                "--envmap-size",
                                "8",
                                "--envmap-samples",
                                "1",
                                "--progress",
                                "none",
                                "--sky",
                                "analytic",
                                "--global-envmap",
                                "point:0,5,0"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Runs the shards of an N-way bake at once, as a job array would; true when all succeeded.
bool bake_shards(const fs::path& scene, const fs::path& world, int n, std::vector<std::string> extra = {}) {
  std::vector<pid_t> pids;
  for (int i = 0; i < n; ++i) {
    std::vector<std::string> a = extra;
    a.push_back("--shard");
    a.push_back(std::to_string(i) + "/" + std::to_string(n));
    const std::string out = (world.parent_path() / ("shard" + std::to_string(i) + ".out")).string();
    pids.push_back(spawn_probekit(bake_args(scene, world, a), out, out + ".err"));
  }
  bool ok = true;
  for (std::size_t i = 0; i < pids.size(); ++i) {
    int status = 0;
    if (pids[i] <= 0 || waitpid(pids[i], &status, 0) != pids[i] || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      ok = false;
      ADD_FAILURE() << "shard " << i << ": " << slurp(world.parent_path() / ("shard" + std::to_string(i) + ".out.err"));
    }
  }
  return ok;
}

fs::path part(const fs::path& world, int i, int n) {
  return world.parent_path() /
         (world.stem().string() + ".shard-" + std::to_string(i) + "-of-" + std::to_string(n) + ".part");
}

TEST(CliShard, ThreeShardProcessesMergeToTheSingleBake) {
  probekit::testing::ScratchDir dir("probekit-cli-shard");
  const fs::path scene = make_track(dir.path());
  fs::create_directories(dir / "single");
  fs::create_directories(dir / "sharded");
  const RunResult single = run_probekit(bake_args(scene, dir / "single" / "track.probes"));
  ASSERT_EQ(single.exit_code, 0) << single.err;
  auto world = read_probes_file(dir / "single" / "track.probes");
  ASSERT_TRUE(world.ok());
  ASSERT_GE(world->volumes.size(), 6u);
  ASSERT_GE(world->environment_maps.size(), 2u);  // the tunnel's and the global one

  ASSERT_TRUE(bake_shards(scene, dir / "sharded" / "track.probes", 3));
  std::vector<std::string> merge = {"merge"};
  for (const int i : {2, 0, 1}) merge.push_back(part(dir / "sharded" / "track.probes", i, 3).string());
  merge.insert(merge.end(), {"-o", (dir / "sharded" / "track.probes").string()});
  const RunResult merged = run_probekit(merge);
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_TRUE(slurp(dir / "single" / "track.probes") == slurp(dir / "sharded" / "track.probes"))
      << "the merged world differs from the single bake";
  for (const EnvironmentMap& m : world->environment_maps) {
    ASSERT_TRUE(fs::exists(dir / "sharded" / m.path)) << m.path;
    EXPECT_TRUE(slurp(dir / "single" / m.path) == slurp(dir / "sharded" / m.path)) << m.path;
    EXPECT_TRUE(bake::read_environment_map_exr(dir / "sharded" / m.path).ok()) << m.path;
  }
  // The merged log: every volume once in world order, totals of the single bake, one record per shard.
  const auto log = nlohmann::json::parse(slurp(dir / "sharded" / "track.bake.json"));
  const auto one = nlohmann::json::parse(slurp(dir / "single" / "track.bake.json"));
  EXPECT_EQ(log["probes"]["total"], one["probes"]["total"]);
  EXPECT_EQ(log["probes"]["invalid_found"], one["probes"]["invalid_found"]);
  EXPECT_EQ(log["rays"]["total"], one["rays"]["total"]);
  ASSERT_EQ(log["volumes"].size(), one["volumes"].size());
  for (std::size_t v = 0; v < log["volumes"].size(); ++v) {
    EXPECT_EQ(log["volumes"][v]["index"], v);
    EXPECT_EQ(log["volumes"][v]["name"], one["volumes"][v]["name"]);
    EXPECT_EQ(log["volumes"][v]["valid"], one["volumes"][v]["valid"]);
  }
  EXPECT_EQ(log["environment_maps"]["count"], world->environment_maps.size());
  EXPECT_EQ(log["shards"]["count"], 3);
  ASSERT_EQ(log["shards"]["parts"].size(), 3u);
  EXPECT_TRUE(fs::exists(dir / "sharded" / "track.shard-1-of-3.bake.json"));
}

TEST(CliShard, OneShardIsThePlainBakeAndEmptyShardsStillMerge) {
  probekit::testing::ScratchDir dir("probekit-cli-shard");
  const fs::path scene = make_track(dir.path());
  for (const char* d : {"plain", "one", "many"}) fs::create_directories(dir / d);
  ASSERT_EQ(run_probekit(bake_args(scene, dir / "plain" / "w.probes", {"--encoding", "compact32"})).exit_code, 0);
  ASSERT_EQ(
      run_probekit(bake_args(scene, dir / "one" / "w.probes", {"--encoding", "compact32", "--shard", "0/1"})).exit_code,
      0);
  const RunResult m1 =
      run_probekit({"merge", part(dir / "one" / "w.probes", 0, 1).string(), "-o", (dir / "one" / "w.probes").string()});
  ASSERT_EQ(m1.exit_code, 0) << m1.err;
  EXPECT_TRUE(slurp(dir / "plain" / "w.probes") == slurp(dir / "one" / "w.probes"));
  // 20 shards for 13 volumes: some bake nothing, yet write a part the merge needs.
  const int n = 20;
  std::vector<std::string> merge = {"merge"};
  bool saw_empty = false;
  for (int i = 0; i < n; ++i) {
    const RunResult r =
        run_probekit(bake_args(scene, dir / "many" / "w.probes",
                               {"--encoding", "compact32", "--shard", std::to_string(i) + "/" + std::to_string(n)}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    saw_empty = saw_empty || r.out.find(": 0 of ") != std::string::npos;
    merge.push_back(part(dir / "many" / "w.probes", i, n).string());
  }
  EXPECT_TRUE(saw_empty);
  merge.insert(merge.end(), {"-o", (dir / "many" / "w.probes").string()});
  const RunResult mn = run_probekit(merge);
  ASSERT_EQ(mn.exit_code, 0) << mn.err;
  EXPECT_TRUE(slurp(dir / "plain" / "w.probes") == slurp(dir / "many" / "w.probes"));
}

TEST(CliShard, ShardUsageErrorsExitTwo) {
  probekit::testing::ScratchDir dir("probekit-cli-shard");
  const fs::path scene = make_track(dir.path());
  for (const char* spec : {"3/3", "1/0", "0/0", "junk", "1/", "-1/3", "1/3/3", "2.5/3"}) {
    const RunResult r = run_probekit(bake_args(scene, dir / "w.probes", {"--shard", spec}));
    EXPECT_EQ(r.exit_code, 2) << spec << ": " << r.err;
    EXPECT_NE(r.err.find("probekit: usage:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--shard"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(spec), std::string::npos) << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
  }
  const RunResult part_alone = run_probekit(bake_args(scene, dir / "w.probes", {"--part", (dir / "p.part").string()}));
  EXPECT_EQ(part_alone.exit_code, 2) << part_alone.err;
  EXPECT_FALSE(fs::exists(dir / "w.probes"));
}

TEST(CliShard, MergeRefusesPartsThatAreNotOneWholeBake) {
  probekit::testing::ScratchDir dir("probekit-cli-shard");
  const fs::path scene = make_track(dir.path());
  const fs::path world = dir / "w.probes";
  ASSERT_TRUE(bake_shards(scene, world, 3));
  fs::create_directories(dir / "seed");
  fs::create_directories(dir / "two");
  ASSERT_EQ(run_probekit(bake_args(scene, dir / "seed" / "w.probes", {"--shard", "1/3", "--seed", "4"})).exit_code, 0);
  ASSERT_EQ(run_probekit(bake_args(scene, dir / "two" / "w.probes", {"--shard", "1/2"})).exit_code, 0);
  const std::string p0 = part(world, 0, 3).string(), p1 = part(world, 1, 3).string(), p2 = part(world, 2, 3).string();
  // A truncated and a corrupted copy of part 1.
  const std::string bytes = slurp(p1);
  const std::string cut = (dir / "cut.part").string(), flipped = (dir / "flipped.part").string();
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  std::string bad = bytes;
  bad[bad.size() / 2] = static_cast<char>(bad[bad.size() / 2] ^ 0x20);
  std::ofstream(flipped, std::ios::binary) << bad;
  struct Case {
    std::vector<std::string> parts;
    std::string names;
    std::string says;
  };
  const Case cases[] = {
      {{p0, p2}, p0, "shard 1 of 3 missing"},
      {{p0, p1, p2, p1}, p1, "given twice"},
      {{p0, part(dir / "seed" / "w.probes", 1, 3).string(), p2}, "seed", "different settings"},
      {{p0, part(dir / "two" / "w.probes", 1, 2).string(), p2}, "two", "of 2"},
      {{p0, cut, p2}, "cut.part", "truncated"},
      {{p0, flipped, p2}, "flipped.part", "damaged"},
      {{p0, (dir / "nothing.part").string(), p2}, "nothing.part", "cannot open"},
      {{p0, scene.string(), p2}, "track.glb", "not a probekit bake part"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> a = {"merge"};
    a.insert(a.end(), c.parts.begin(), c.parts.end());
    a.insert(a.end(), {"-o", (dir / "merged.probes").string()});
    const RunResult r = run_probekit(a);
    // A part that cannot be read is an i/o failure (3); every other refusal is bad data (1).
    EXPECT_EQ(r.exit_code, std::string(c.says) == "cannot open" ? 3 : 1) << c.says << ": " << r.err;
    EXPECT_NE(r.err.find("probekit: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << c.says << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "merged.probes"));
  // The maps must be beside the merged world (they are beside w.probes, not in other/).
  fs::create_directories(dir / "other");
  const RunResult elsewhere = run_probekit({"merge", p0, p1, p2, "-o", (dir / "other" / "w.probes").string()});
  EXPECT_EQ(elsewhere.exit_code, 1) << elsewhere.err;
  EXPECT_NE(elsewhere.err.find("w.env0."), std::string::npos) << elsewhere.err;
  EXPECT_FALSE(fs::exists(dir / "other" / "w.probes"));
  EXPECT_EQ(
      run_probekit({"merge", p0, p1, p2, "-o", (dir / "other" / "w.probes").string(), "--no-check-maps"}).exit_code, 0);
  EXPECT_TRUE(read_probes_file(dir / "other" / "w.probes").ok());
}

}  // namespace
}  // namespace probekit::cli::test
