// White-furnace tests of the path tracer: closed boxes whose every wall emits E and reflects a
// fraction a of what it receives. At any point inside, every direction sees radiance
// L = E (1 + a + ... + a^B) for B bounces, and E / (1 - a) for unlimited bounces; the probe's SH
// is then c_0 = 2 sqrt(pi) L with all other coefficients zero, and its irradiance pi L for any
// normal. This checks emission, next-event estimation with MIS, bounce counting and Russian
// roulette together, against a closed form.
#include <cmath>

#include <gtest/gtest.h>

#include "bake_test_scenes.h"
#include "probekit/bake/capture.h"
#include "probekit/bake/rng.h"

namespace probekit::bake {
namespace {

using testing::add_box;
using testing::add_material;
using testing::finish;
using testing::TraceRig;

double geometric_sum(double a, unsigned bounces) {
  double sum = 0.0, term = 1.0;
  for (unsigned k = 0; k <= bounces; ++k, term *= a) sum += term;
  return sum;
}

scene::Scene furnace(float albedo, float emission) {
  scene::Scene s;
  const auto m = add_material(s, {albedo, albedo, albedo}, {emission, emission, emission});
  add_box(s, m, {-1.0f, -1.0f, -1.0f}, {1.0f, 1.0f, 1.0f}, /*inward=*/true);
  finish(s);
  return s;
}

// Mean radiance of a probe capture from its c_0, and the largest |c_i| / c_0 for i > 0.
struct ShSummary {
  double radiance = 0.0;
  double max_higher = 0.0;
};
ShSummary summarise(const RadianceSh& sh) {
  ShSummary out;
  const double c0 = sh.ch[1][0];
  out.radiance = c0 / (2.0 * std::sqrt(kPiD));
  for (int c = 0; c < 3; ++c) {
    for (int i = 1; i < kShCoeffCount; ++i) out.max_higher = std::max(out.max_higher, std::fabs(sh.at(c, i)) / c0);
  }
  return out;
}

struct FurnaceCase {
  float albedo;
  unsigned bounces;
  unsigned roulette;
  bool sample_emitters;
  int samples_per_texel;
};

class Furnace : public ::testing::TestWithParam<FurnaceCase> {};

TEST_P(Furnace, ProbeSeesTheClosedFormRadiance) {
  const FurnaceCase fc = GetParam();
  const scene::Scene s = furnace(fc.albedo, 1.0f);
  PathSettings ps;
  ps.max_bounces = fc.bounces;
  ps.russian_roulette_bounces = fc.roulette;
  ps.sample_emitters = fc.sample_emitters;
  TraceRig rig(s, ps);
  CaptureSettings cs;
  cs.face_size = 8;
  cs.samples_per_texel = fc.samples_per_texel;
  CaptureWorkspace ws;
  const double expected = geometric_sum(fc.albedo, fc.bounces);
  // Two probes: the centre and near a corner (where the walls' solid angles differ most).
  for (const Vec3 p : {Vec3{0.0f, 0.0f, 0.0f}, Vec3{0.6f, -0.7f, 0.5f}}) {
    const ProbeCapture c = capture_probe(*rig.paths, p, cs, hash_key({7, 1}), ws);
    const ShSummary sum = summarise(c.sh);
    // Measured over 30 to 150 seeds, the relative standard deviation of a capture's mean
    // radiance is 0.4 % with next-event estimation (without it a uniform furnace has no
    // variance at all: every path sees exactly E at every vertex), and 2.6 % at 4 paths a
    // texel with roulette from the first bounce, 0.7 % at the 36 used here: 4 % is 5.7 sigma
    // of the noisiest case and 10 of the others, while a wrong bounce count or MIS weight is
    // off by far more (a^B / sum >= 6 %).
    EXPECT_NEAR(sum.radiance / expected, 1.0, 0.04) << "albedo " << fc.albedo << " bounces " << fc.bounces;
    EXPECT_LT(sum.max_higher, 0.05);
    EXPECT_EQ(c.stats.back_hits, 0u);
    EXPECT_EQ(c.stats.hits, c.stats.rays);
  }
}

INSTANTIATE_TEST_SUITE_P(Bounces, Furnace,
                         ::testing::Values(FurnaceCase{0.5f, 0, 64, true, 4}, FurnaceCase{0.5f, 1, 64, true, 4},
                                           FurnaceCase{0.5f, 3, 64, true, 4}, FurnaceCase{0.8f, 2, 64, false, 4},
                                           FurnaceCase{0.8f, 4, 64, true, 4},
                                           // Roulette from the first bounce on, many bounces:
                                           // E / (1 - a) up to a^41 = 1e-4.
                                           FurnaceCase{0.8f, 40, 1, true, 36}));

TEST(Furnace, UnlimitedBouncesReachEOverOneMinusA) {
  const scene::Scene s = furnace(0.6f, 2.0f);
  PathSettings ps;
  ps.max_bounces = kMaxBounces;
  ps.russian_roulette_bounces = 2;
  TraceRig rig(s, ps);
  CaptureSettings cs;
  cs.face_size = 8;
  cs.samples_per_texel = 16;
  CaptureWorkspace ws;
  const ProbeCapture c = capture_probe(*rig.paths, {0.1f, 0.2f, -0.3f}, cs, hash_key({11}), ws);
  // 0.6^65 is negligible: the truncation is exact to 1e-14. Relative standard deviation of this
  // capture (40 seeds): 0.95 %, so 4 % is 4 sigma.
  EXPECT_NEAR(summarise(c.sh).radiance / (2.0 / (1.0 - 0.6)), 1.0, 0.04);
  // Irradiance is pi L for every normal.
  for (const Vec3 n : {Vec3{1, 0, 0}, Vec3{0, -1, 0}, Vec3{0.3f, 0.4f, -0.8f}}) {
    EXPECT_NEAR(testing::irradiance(c.sh, n).y / (kPi * 5.0f), 1.0f, 0.05f);
  }
}

}  // namespace
}  // namespace probekit::bake
