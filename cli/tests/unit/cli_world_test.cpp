// probekit convert | inspect | sample | volumes render on the hand-made worlds in
// examples/worlds, through the real program.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "probekit/testing/shared_data.h"

namespace probekit::cli {
namespace {

using test::run_probekit;
using test::slurp;

std::filesystem::path example(const char* name) {
  // From the configured source folder, not __FILE__: compiler caches may make __FILE__ relative.
  return probekit::testing::source_dir() / "examples" / "worlds" / name;
}

TEST(CliWorld, ConvertBothWaysIsStable) {
  probekit::testing::ScratchDir dir("probekit-cli-world");
  const std::string src = example("pit_lane.json").string();
  const std::string a = (dir / "a.probes").string(), b = (dir / "b.json").string(), c = (dir / "c.probes").string();
  auto r = run_probekit({"convert", src, a});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote"), std::string::npos);
  ASSERT_EQ(run_probekit({"convert", a, b}).exit_code, 0);
  ASSERT_EQ(run_probekit({"convert", b, c}).exit_code, 0);
  EXPECT_TRUE(slurp(a) == slurp(c));  // JSON -> .probes -> JSON -> .probes loses nothing
  // Re-encoding shrinks the probe data; .probes -> .probes keeps the encoding unless told.
  const std::string small = (dir / "small.probes").string(), kept = (dir / "kept.probes").string();
  ASSERT_EQ(run_probekit({"convert", a, small, "--encoding", "compact32"}).exit_code, 0);
  EXPECT_LT(std::filesystem::file_size(small), std::filesystem::file_size(a));
  ASSERT_EQ(run_probekit({"convert", small, kept}).exit_code, 0);
  EXPECT_TRUE(slurp(small) == slurp(kept));  // no drift from decoding and re-encoding
  const auto info = run_probekit({"inspect", small, "--json"});
  ASSERT_EQ(info.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(info.out)["volumes_per_encoding"]["compact32"], 3);
}

TEST(CliWorld, InspectSummarises) {
  const auto r = run_probekit({"inspect", example("pit_lane.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("volumes:  3"), std::string::npos);
  EXPECT_NE(r.out.find("47 (45 valid, 2 invalid)"), std::string::npos);
  EXPECT_NE(r.out.find("tunnel"), std::string::npos);
  const auto j = run_probekit({"inspect", example("thin_areas.json").string(), "--json"});
  ASSERT_EQ(j.exit_code, 0);
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["volumes"], 3);
  EXPECT_EQ(doc["probes"], 8 + 12 + 1);
  EXPECT_EQ(doc["volume_list"][0]["density"], nlohmann::json::array({8, 1, 1}));
  EXPECT_EQ(doc["bounds"]["min"].size(), 3u);
}

TEST(CliWorld, SampleReportsContributions) {
  // Inside the tunnel: it lies on top of the straight, uses the tunnel map, and sees its light.
  const auto r =
      run_probekit({"sample", example("pit_lane.json").string(), "30", "2", "3", "--normal", "0", "1", "0", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  float share = doc["global_share"].get<float>();
  for (const auto& v : doc["volumes"]) share += v["share"].get<float>();
  EXPECT_NEAR(share, 1.0f, 1e-5f);
  EXPECT_EQ(doc["volumes"][0]["name"], "tunnel");
  EXPECT_EQ(doc["environment"][0]["path"], "env/tunnel.exr");
  EXPECT_EQ(doc["sh_radiance_rgb"].size(), 9u);
  EXPECT_GT(doc["irradiance"][1].get<float>(), 0.0f);
  // Negative coordinates and the text form; far away the global probe takes everything.
  const auto t = run_probekit({"sample", example("pit_lane.json").string(), "-500", "-3.5", "-200"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("outside every volume"), std::string::npos);
  EXPECT_NE(t.out.find("global probe: share 1.0000"), std::string::npos);
  // In the fade between the straight and the sky.
  const auto f = run_probekit({"sample", example("pit_lane.json").string(), "-38", "3", "0", "--json"});
  const auto fd = nlohmann::json::parse(f.out);
  EXPECT_GT(fd["global_share"].get<float>(), 0.1f);
  EXPECT_LT(fd["global_share"].get<float>(), 0.9f);
}

TEST(CliWorld, VolumesRenderWritesAPng) {
  probekit::testing::ScratchDir dir("probekit-cli-world");
  const std::string png = (dir / "layout.png").string();
  const auto r = run_probekit({"volumes", "render", example("thin_areas.json").string(), "-o", png, "--size", "300"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string bytes = slurp(png);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_NE(r.out.find("canopy (2D)"), std::string::npos);
}

TEST(CliWorld, FailuresAreReported) {
  probekit::testing::ScratchDir dir("probekit-cli-world");
  // A missing file: exit 3 (i/o), the file named.
  auto r = run_probekit({"inspect", (dir / "none.probes").string()});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err.rfind("probekit: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("none.probes"), std::string::npos);
  // A damaged .probes: exit 1, the section named.
  const std::string good = (dir / "good.probes").string(), bad = (dir / "bad.probes").string();
  ASSERT_EQ(run_probekit({"convert", example("pit_lane.json").string(), good}).exit_code, 0);
  std::string bytes = slurp(good);
  bytes[600] = static_cast<char>(bytes[600] ^ 0x40);  // inside VOLS
  std::ofstream(bad, std::ios::binary) << bytes;
  r = run_probekit({"sample", bad, "0", "0", "0"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.probes: section VOLS"), std::string::npos) << r.err;
  // A JSON world with a wrong field: exit 1, the field named.
  const std::string broken = (dir / "broken.json").string();
  std::string text = slurp(example("thin_areas.json"));
  text.replace(text.find("\"density\": [8, 1, 1]"), 20, "\"density\": [8, 0, 1]");
  std::ofstream(broken) << text;
  r = run_probekit({"inspect", broken});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("volumes[0].density[1]"), std::string::npos) << r.err;
  // Usage errors: exit 2.
  EXPECT_EQ(run_probekit({"convert", good, (dir / "x.txt").string()}).exit_code, 2);
  EXPECT_EQ(run_probekit({"convert", good, (dir / "x.probes").string(), "--encoding", "bf16"}).exit_code, 2);
  EXPECT_EQ(run_probekit({"convert", good, (dir / "x.json").string(), "--encoding", "half"}).exit_code, 2);
  EXPECT_EQ(run_probekit({"sample", good, "1", "2"}).exit_code, 2);
  EXPECT_EQ(run_probekit({"volumes", "render", good, "-o", (dir / "x.jpg").string()}).exit_code, 2);
}

}  // namespace
}  // namespace probekit::cli
