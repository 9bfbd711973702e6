// Batch assignment and per-vertex lighting: equal to single lookups, and a large mesh across two
// volumes gets different light at its two ends.
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/world/batch_lighting.h"
#include "world/world_test_util.h"

namespace probekit {
namespace {

ProbeWorld two_rooms() {
  ProbeWorld w;
  w.global_probe = test::constant_probe(0.1f);
  w.environment_maps = {{"a.exr", {}}, {"b.exr", {}}};
  ProbeVolume dark =
      make_probe_volume(test::axis_box({-5, 0, 0}, {5, 3, 3}), {4, 2, 2}, {1, 1, 1}, test::ambient_probe(0.2f));
  ProbeVolume bright =
      make_probe_volume(test::axis_box({5, 0, 0}, {5, 3, 3}), {4, 2, 2}, {1, 1, 1}, test::ambient_probe(4.0f));
  dark.environment_map = 0;
  bright.environment_map = 1;
  w.volumes = {dark, bright};
  EXPECT_TRUE(validate_world(w).ok());
  return w;
}

TEST(WorldBatch, BatchEqualsSingleLookups) {
  const ProbeWorld w = two_rooms();
  const WorldLookup lk(w);
  test::Rng rng(1);
  std::vector<Vec3> pos(1000);
  for (auto& p : pos) p = rng.vec(-12, 12);
  std::vector<RadianceSh> sh(pos.size()), sh2(pos.size());
  std::vector<EnvBlend> env(pos.size());
  std::vector<IrradianceSh> irr(pos.size());
  sample_lighting_batch(lk, pos, sh, env);
  sample_lighting_batch(lk, pos, sh2);
  sample_irradiance_sh_batch(lk, pos, irr);
  for (std::size_t k = 0; k < pos.size(); ++k) {
    const LightingSample s = lk.sample(pos[k]);
    ASSERT_EQ(sh[k], s.sh);
    ASSERT_EQ(sh2[k], s.sh);
    ASSERT_EQ(env[k], s.environment);
    ASSERT_EQ(irr[k], convolve_cosine(s.sh));
  }
}

TEST(WorldBatch, LargeMeshGetsLightPerVertex) {
  const ProbeWorld w = two_rooms();
  const WorldLookup lk(w);
  // A 16 m trailer from the dark room into the bright one, vertices every 10 cm, normals up.
  std::vector<Vec3> pos, nrm;
  for (int k = 0; k <= 160; ++k) {
    pos.push_back({-8.0f + 0.1f * static_cast<float>(k), 0.5f, 0.0f});
    nrm.push_back(normalize(Vec3{0.1f * static_cast<float>(k % 3), 1, 0}));
  }
  std::vector<Vec3> e(pos.size());
  light_vertices(lk, pos, nrm, e);
  for (std::size_t k = 0; k < pos.size(); ++k) {
    const Vec3 expect = eval_irradiance(convolve_cosine(lk.sample(pos[k]).sh), nrm[k]);
    ASSERT_EQ(e[k], expect);
  }
  EXPECT_GT(e.back().x, 10.0f * e.front().x);  // the two ends are lit differently
}

}  // namespace
}  // namespace probekit
