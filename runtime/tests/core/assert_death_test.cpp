// PROBEKIT_ASSERT fires on a caller's mistakes in the test build: spans of mismatched sizes and
// output buffers that are too small stop the program with the file, the line and the message.
#include <array>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/half.h"
#include "probekit/runtime/sh/storage.h"
#include "probekit/runtime/world/batch_lighting.h"
#include "probekit/runtime/world/lookup.h"

namespace probekit {
namespace {

class AssertDeathTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!PROBEKIT_ASSERTS_ENABLED) GTEST_SKIP() << "built without PROBEKIT_ASSERTS and with NDEBUG";
    GTEST_FLAG_SET(death_test_style, "threadsafe");
  }
};

TEST_F(AssertDeathTest, HalfBatchWithMismatchedSpans) {
  const std::array<float, 4> in = {1, 2, 3, 4};
  std::array<std::uint16_t, 3> out{};
  EXPECT_DEATH(float_to_half_batch(in, out), "probekit assertion failed: .*in and out must have the same size");
  std::array<float, 5> back{};
  EXPECT_DEATH(half_to_float_batch(out, back), "probekit assertion failed: .*in and out must have the same size");
}

TEST_F(AssertDeathTest, SampleBatchWithMismatchedSpans) {
  const ProbeWorld world;  // the lookup keeps pointers into it: it must outlive the lookup
  const WorldLookup lookup{world};
  const std::vector<Vec3> positions(3);
  std::vector<RadianceSh> sh(2);
  EXPECT_DEATH(sample_lighting_batch(lookup, positions, sh, {}), "sh_out needs one entry per position");
  std::vector<RadianceSh> enough(3);
  std::vector<EnvBlend> env(1);
  EXPECT_DEATH(sample_lighting_batch(lookup, positions, enough, env), "env_out is empty or has one entry per position");
}

TEST_F(AssertDeathTest, ShStorageEncodeIntoATooSmallBuffer) {
  const RadianceSh sh{};
  std::vector<std::uint8_t> small(sh_encoded_size(ShEncoding::half) - 1);
  EXPECT_DEATH(encode_sh(sh, ShEncoding::half, small), "out is smaller than one encoded probe");
  const std::vector<RadianceSh> two(2);
  std::vector<std::uint8_t> one(sh_encoded_size(ShEncoding::compact32));
  EXPECT_DEATH(encode_sh_array(two, ShEncoding::compact32, one), "out is smaller than the encoded probes");
}

TEST_F(AssertDeathTest, NothingFiresForCorrectCalls) {
  const std::array<float, 2> in = {1, 2};
  std::array<std::uint16_t, 2> out{};
  float_to_half_batch(in, out);
  EXPECT_EQ(out[0], float_to_half(1.0f));
  std::vector<std::uint8_t> exact(sh_encoded_size(ShEncoding::half));
  encode_sh(RadianceSh{}, ShEncoding::half, exact);
}

}  // namespace
}  // namespace probekit
