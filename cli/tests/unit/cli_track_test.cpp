// probekit track through the real program: byte-identical output for a seed, a GLB carrying the
// volumes, the sidecar, the map, and the usage errors. (The import round trip of the same bytes
// is tested in scene/tests/unit/gltf_export_test.cpp; cli tests do not link probekit::scene.)
#include <gtest/gtest.h>

#include "cli_runner.h"

namespace probekit::cli::test {
namespace {

std::size_t occurrences(const std::string& text, const std::string& word) {
  std::size_t n = 0;
  for (std::size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++n;
  return n;
}

TEST(CliTrack, WritesTheSameBytesForASeed) {
  probekit::testing::ScratchDir dir("probekit-cli-track");
  const std::string a = (dir / "a.glb").string(), b = (dir / "b.glb").string(), c = (dir / "c.glb").string();
  const std::string json = (dir / "v.json").string(), png = (dir / "map.png").string();
  RunResult r = run_probekit({"track", "--length", "400", "--seed", "3", "--export", a, "--volumes-json", json,
                              "--picture", png, "--picture-size", "256"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("volumes:"), std::string::npos);
  EXPECT_NE(r.out.find("compact32"), std::string::npos);
  ASSERT_EQ(run_probekit({"track", "--length", "400", "--seed", "3", "--export", b}).exit_code, 0);
  ASSERT_EQ(run_probekit({"track", "--length", "400", "--seed", "4", "--export", c}).exit_code, 0);
  EXPECT_EQ(slurp(a), slurp(b));
  EXPECT_NE(slurp(a), slurp(c));
  const std::string glb = slurp(a);
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  // One "probekit_volume" marker per volume node, one "fade" per sidecar entry.
  const std::size_t volumes = occurrences(glb, "\"probekit_volume\":true");
  EXPECT_GT(volumes, 10u);
  EXPECT_EQ(occurrences(slurp(json), "\"fade\""), volumes);
  EXPECT_EQ(slurp(png).substr(1, 3), "PNG");
}

// A signal while the track is generated or exported: exit 130, none of its three files written.
TEST(CliTrack, ASignalStopsItWithNothingWritten) {
  probekit::testing::ScratchDir dir("probekit-cli-track");
  const std::string glb = (dir / "t.glb").string();
  std::string err;
  const int code = signal_probekit_once({"track", "--length", "12000", "--export", glb, "--volumes-json",
                                         (dir / "v.json").string(), "--picture", (dir / "map.png").string(),
                                         "--picture-size", "4096"},
                                        dir / ".t.glb.lock", SIGTERM, dir.path(), &err);
  EXPECT_EQ(code, 130) << err;
  EXPECT_NE(err.find("track cancelled"), std::string::npos) << err;
  EXPECT_TRUE(std::filesystem::is_empty(dir.path())) << "a file, a staging folder or the lock was left";
}

TEST(CliTrack, UsageErrors) {
  probekit::testing::ScratchDir dir("probekit-cli-track");
  EXPECT_EQ(run_probekit({"track"}).exit_code, 2);  // --export is required
  EXPECT_EQ(run_probekit({"track", "--export", (dir / "t.gltf").string()}).exit_code, 2);
  const RunResult r = run_probekit({"track", "--length", "10", "--export", (dir / "t.glb").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("length_m"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "t.glb"));
}

}  // namespace
}  // namespace probekit::cli::test
