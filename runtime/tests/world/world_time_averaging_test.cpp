// Time averaging: frame-rate independence, first frame and reset, the batch form.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/world/time_averaging.h"
#include "world/world_test_util.h"

namespace probekit {
namespace {

using test::constant_probe;
using test::max_abs_diff;

TEST(WorldTimeAveraging, HistoryFractionIsAHalfLife) {
  EXPECT_FLOAT_EQ(history_fraction(0.1f, 0.1f), 0.5f);
  EXPECT_FLOAT_EQ(history_fraction(0.2f, 0.1f), 0.25f);
  EXPECT_FLOAT_EQ(history_fraction(0.0f, 0.1f), 1.0f);
  EXPECT_FLOAT_EQ(history_fraction(-1.0f, 0.1f), 1.0f);
  EXPECT_FLOAT_EQ(history_fraction(std::nanf(""), 0.1f), 1.0f);
  EXPECT_FLOAT_EQ(history_fraction(0.016f, 0.0f), 0.0f);
  EXPECT_FLOAT_EQ(history_fraction(INFINITY, 0.1f), 0.0f);
  // Two half steps are one whole step.
  const float h = history_fraction(1.0f / 120, 0.15f);
  EXPECT_NEAR(h * h, history_fraction(1.0f / 60, 0.15f), 1e-7f);
}

TEST(WorldTimeAveraging, FirstFrameAndResetTakeTheTargetDirectly) {
  TemporalSh t;
  EXPECT_FALSE(t.has_history());
  const RadianceSh a = constant_probe(3.0f), b = constant_probe(1.0f);
  EXPECT_EQ(t.update(a, 1.0f / 60, 0.2f), a);  // never fades in from black
  EXPECT_TRUE(t.has_history());
  const RadianceSh mid = t.update(b, 0.2f, 0.2f);  // one half-life: half way
  EXPECT_LT(max_abs_diff(mid, (a + b) * 0.5f), 1e-6f);
  t.reset();
  EXPECT_EQ(t.update(b, 1.0f / 60, 0.2f), b);  // teleport: no glide from the old place
  // Zero half-life: no averaging at all.
  TemporalSh z;
  z.update(a, 0.016f, 0.0f);
  EXPECT_EQ(z.update(b, 0.016f, 0.0f), b);
}

// Runs `seconds` at `hz` towards a target that moves linearly from a to b, returns the value.
RadianceSh run(float hz, float seconds, float half_life, const RadianceSh& a, const RadianceSh& b, bool ramp) {
  TemporalSh t;
  t.update(a, 0.0f, half_life);
  const int frames = static_cast<int>(std::lround(seconds * hz));
  const float dt = 1.0f / hz;
  for (int k = 1; k <= frames; ++k) {
    const float time = static_cast<float>(k) * dt;
    const RadianceSh target = ramp ? lerp(a, b, std::min(1.0f, time / seconds)) : b;
    t.update(target, dt, half_life);
  }
  return t.value();
}

TEST(WorldTimeAveraging, FrameRateIndependent) {
  const RadianceSh a = constant_probe(0.0f) + constant_probe(1.0f), b = constant_probe(5.0f);
  // A step in the target: every frame rate lands on the same curve.
  const RadianceSh r30 = run(30, 0.5f, 0.1f, a, b, false);
  const RadianceSh r144 = run(144, 0.5f, 0.1f, a, b, false);
  const RadianceSh r60 = run(60, 0.5f, 0.1f, a, b, false);
  EXPECT_LT(max_abs_diff(r30, r144), 1e-4f);
  EXPECT_LT(max_abs_diff(r30, r60), 1e-4f);
  // Against the exact curve: b + (a - b) 0.5^(t / half_life).
  const RadianceSh exact = b + (a - b) * std::exp2(-0.5f / 0.1f);
  EXPECT_LT(max_abs_diff(r60, exact), 1e-4f);
  // A moving target is sampled once per frame, so frame rates agree to within one frame's change
  // of the target (here 1/9 of the ramp at 30 Hz), not exactly.
  const RadianceSh m30 = run(30, 0.3f, 0.1f, a, b, true);
  const RadianceSh m240 = run(240, 0.3f, 0.1f, a, b, true);
  EXPECT_LT(max_abs_diff(m30, m240), test::max_abs(b - a) / 9.0f);
  // A fixed fraction per frame (what this avoids) would be far off: 0.9 per frame for 0.5 s.
  RadianceSh naive30 = a, naive144 = a;
  for (int k = 0; k < 15; ++k) naive30 = lerp(b, naive30, 0.9f);
  for (int k = 0; k < 72; ++k) naive144 = lerp(b, naive144, 0.9f);
  EXPECT_GT(max_abs_diff(naive30, naive144), 100 * max_abs_diff(r30, r144));
}

TEST(WorldTimeAveraging, BatchMatchesPerObject) {
  test::Rng rng(1);
  const std::size_t n = 50;
  std::vector<RadianceSh> history(n), targets(n);
  std::vector<std::uint8_t> has(n, 0);
  std::vector<TemporalSh> single(n);
  for (int frame = 0; frame < 5; ++frame) {
    for (auto& t : targets) t = test::random_probe(rng);
    if (frame == 3) {
      has[7] = 0;  // object 7 teleported
      single[7].reset();
    }
    update_temporal_sh(history, has, targets, 1.0f / 60, 0.1f);
    for (std::size_t k = 0; k < n; ++k) {
      single[k].update(targets[k], 1.0f / 60, 0.1f);
      ASSERT_EQ(history[k], single[k].value()) << "frame " << frame << " object " << k;
    }
    EXPECT_EQ(has[7], 1);
  }
}

}  // namespace
}  // namespace probekit
