// probekit bake on the track's own .glb: the sky the file carries (scene extras.probekit_sky) is
// used unless --sky says otherwise, so a bake of `probekit track --export` sees the demo's light.
#include <gtest/gtest.h>

#include "cli_runner.h"

namespace probekit::cli::test {
namespace {

TEST(CliBakeTrack, UsesTheSkyTheGlbCarriesUnlessToldOtherwise) {
  probekit::testing::ScratchDir dir("probekit-cli-bake-track");
  const std::string glb = (dir / "t.glb").string();
  ASSERT_EQ(run_probekit({"track", "--length", "300", "--seed", "4", "--export", glb}).exit_code, 0);
  const std::vector<std::string> draft = {"--face-size",  "4",          "--samples", "1",       "--bounces", "1",
                                          "--no-envmaps", "--progress", "none",      "--no-log"};
  auto bake = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {"bake", glb, "-o", (dir / out).string()};
    args.insert(args.end(), draft.begin(), draft.end());
    args.insert(args.end(), extra.begin(), extra.end());
    return run_probekit(args);
  };
  const RunResult automatic = bake("auto.probes", {});
  ASSERT_EQ(automatic.exit_code, 0) << automatic.err;
  EXPECT_NE(automatic.out.find("probekit_sky"), std::string::npos) << automatic.out;
  const RunResult black = bake("none.probes", {"--sky", "none"});
  ASSERT_EQ(black.exit_code, 0) << black.err;
  EXPECT_EQ(black.out.find("probekit_sky"), std::string::npos) << black.out;
  // The sky lights the probes: the two worlds differ.
  EXPECT_NE(slurp(dir / "auto.probes"), slurp(dir / "none.probes"));
}

}  // namespace
}  // namespace probekit::cli::test
