// WorldLookup::sample_batch stops the program when its spans do not match (PROBEKIT_ASSERT).
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/world/lookup.h"

namespace probekit {
namespace {

TEST(LookupDeathTest, SampleBatchWithMismatchedSpans) {
  if (!PROBEKIT_ASSERTS_ENABLED) GTEST_SKIP() << "built without PROBEKIT_ASSERTS and with NDEBUG";
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const ProbeWorld world;  // the lookup keeps pointers into it: it must outlive the lookup
  const WorldLookup lookup{world};
  const std::vector<Vec3> positions(4);
  std::vector<RadianceSh> sh(3);
  EXPECT_DEATH(lookup.sample_batch(positions, sh, {}),
               "probekit assertion failed: .*sh_out needs one entry per position");
  std::vector<RadianceSh> enough(4);
  std::vector<EnvBlend> env(5);
  EXPECT_DEATH(lookup.sample_batch(positions, enough, env), "env_out must be empty or have one entry per position");
  lookup.sample_batch(positions, enough, {});  // matching spans: no assertion
}

}  // namespace
}  // namespace probekit
