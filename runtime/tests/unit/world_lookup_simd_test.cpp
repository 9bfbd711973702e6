// The lookup's AVX2 paths against the portable ones, and the in-place entry points against
// sample(): random worlds with invalid probes, overlapping volumes of several priorities, mixed
// environment maps, points crowded onto box and fade boundaries, after a file round trip in
// every probe encoding. (On a CPU without AVX2 both lookups are portable and the comparison is
// trivially exact; the other checks still run.)
#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include "probekit/runtime/cpu_features.h"
#include "probekit/runtime/probes_file.h"
#include "probekit/runtime/world_lookup.h"
#include "world_test_util.h"

namespace probekit {
namespace {

using test::Rng;

ProbeWorld mixed_world(Rng& rng, int volumes, float spread, bool overrides) {
  ProbeWorld w;
  w.global_probe = test::random_probe(rng);
  w.environment_maps = {{"a.exr", {}}, {"b.exr", {}}};
  w.settings.global_environment_map = 1;
  for (int k = 0; k < volumes; ++k) {
    const OrientedBox box{rng.vec(-spread, spread), rng.rotation(), rng.vec(1.0f, 5)};
    const ProbeGridDims dims{1 + static_cast<std::uint32_t>(rng.next() % 5), 1 + static_cast<std::uint32_t>(rng.next() % 5),
                             1 + static_cast<std::uint32_t>(rng.next() % 5)};
    ProbeVolume v = make_probe_volume(box, dims, box.half_extents * rng.uniform(0.05f, 0.6f));
    for (auto& p : v.probes) p = test::random_probe(rng, -0.5f, 2.0f);
    // Half the volumes all valid (the AVX2 pass's commonest case), the rest with holes.
    if (k % 2 == 1) {
      for (auto& b : v.validity) b = rng.next() % 4 == 0 ? 0 : 1;
    }
    v.priority = static_cast<std::int32_t>(rng.next() % 3);
    v.environment_map = static_cast<std::int32_t>(rng.next() % 3) - 1;
    if (overrides && rng.next() % 3 == 0) v.overrides.ambient.push_back({rng.vec(0, 0.5f)});
    w.volumes.push_back(std::move(v));
  }
  EXPECT_TRUE(validate_world(w).ok());
  return w;
}

// Points anywhere, and points near each volume's faces and fade boundaries (local coordinates
// up to 5 % beyond the box).
std::vector<Vec3> probe_points(Rng& rng, const ProbeWorld& w, float spread, int anywhere, int per_volume) {
  std::vector<Vec3> pts;
  for (int k = 0; k < anywhere; ++k) pts.push_back(rng.vec(-spread - 5, spread + 5));
  for (const ProbeVolume& v : w.volumes) {
    for (int k = 0; k < per_volume; ++k) {
      Vec3 l = rng.vec(-1.05f, 1.05f);
      const int axis = static_cast<int>(rng.next() % 3);
      // Crowd one axis onto the face or the inner fade box.
      const float edge = rng.next() % 2 ? 1.0f : 1.0f - v.fade_distance[axis] / v.box.half_extents[axis];
      l[axis] = (rng.next() % 2 ? edge : -edge) + rng.uniform(-1e-3f, 1e-3f);
      pts.push_back(local_to_world(v.box, {l.x * v.box.half_extents.x, l.y * v.box.half_extents.y, l.z * v.box.half_extents.z}));
    }
  }
  return pts;
}

WorldLookup build_lookup(const ProbeWorld& w, bool simd) {
  ::setenv("PROBEKIT_NO_SIMD", simd ? "0" : "1", 1);
  refresh_cpu_features_for_testing();
  WorldLookup lk(w);
  ::unsetenv("PROBEKIT_NO_SIMD");
  refresh_cpu_features_for_testing();
  return lk;
}

TEST(WorldLookupSimd, FastAndPortablePathsAgreeInEveryEncoding) {
  for (const bool overrides : {false, true}) {
    Rng rng(overrides ? 41 : 40);
    const float spread = 9.0f;
    const ProbeWorld original = mixed_world(rng, 40, spread, overrides);
    for (const ShEncoding enc : {ShEncoding::float32, ShEncoding::half, ShEncoding::compact32}) {
      ProbesWriteOptions opt;
      opt.encoding = enc;
      const auto bytes = write_probes(original, opt);
      ASSERT_TRUE(bytes.ok());
      const Result<ProbeWorld> w = read_probes(*bytes);
      ASSERT_TRUE(w.ok());
      const WorldLookup fast = build_lookup(*w, true);
      const WorldLookup portable = build_lookup(*w, false);
      const std::vector<Vec3> pts = probe_points(rng, *w, spread, 4000, 60);
      int single = 0, several = 0;
      for (std::size_t k = 0; k < pts.size(); ++k) {
        const Vec3& p = pts[k];
        const LightingSample a = fast.sample(p);
        const LightingSample b = portable.sample(p);
        // FMA against separate multiply and add: a few ulps of the largest term.
        ASSERT_LT(test::max_abs_diff(a.sh, b.sh), 2e-6f * std::max(1.0f, test::max_abs(b.sh)))
            << sh_encoding_name(enc) << " point " << k;
        // The weights are computed without FMA on both paths: the same bits.
        ASSERT_EQ(a.environment, b.environment) << k;
        // Each lookup's fast paths give its general path's bits, and the in-place calls its sample().
        const SampleBreakdown e = fast.explain(p);
        ASSERT_EQ(e.sample.sh, a.sh) << k;
        ASSERT_EQ(e.sample.environment, a.environment) << k;
        ASSERT_EQ(portable.explain(p).sample.sh, b.sh) << k;
        RadianceSh sh;
        EnvBlend env;
        fast.sample_to(p, sh, env);
        ASSERT_EQ(sh, a.sh);
        ASSERT_EQ(env, a.environment);
        fast.sample_sh_to(p, sh);
        ASSERT_EQ(sh, a.sh);
        ASSERT_EQ(fast.sample_sh(p), a.sh);
        single += e.volumes.size() == 1 ? 1 : 0;
        several += e.volumes.size() > 1 ? 1 : 0;
      }
      // The grouped, prefetching batch gives the per-point results, with and without the
      // environment, in both lookups.
      for (const WorldLookup* lk : {&fast, &portable}) {
        std::vector<RadianceSh> sh(pts.size()), sh_only(pts.size());
        std::vector<EnvBlend> env(pts.size());
        lk->sample_batch(pts, sh, env);
        lk->sample_batch(pts, sh_only);
        for (std::size_t k = 0; k < pts.size(); ++k) {
          const LightingSample s = lk->sample(pts[k]);
          ASSERT_EQ(sh[k], s.sh) << k;
          ASSERT_EQ(env[k], s.environment) << k;
          ASSERT_EQ(sh_only[k], s.sh) << k;
        }
      }
      // Both the one-volume cases and the layered ones were exercised.
      EXPECT_GT(single, 1000);
      EXPECT_GT(several, 300);
    }
  }
}

TEST(WorldLookupSimd, InvalidCellsAndOverlapsFallBackCorrectly) {
  // One fully valid volume over a volume whose probes are all invalid, of equal and of lower
  // priority: wherever the top volume does not cover, the fast pass must hand over to the rule.
  for (const std::int32_t lower_priority : {0, 1}) {
    ProbeWorld w;
    w.global_probe = test::constant_probe(0.3f);
    ProbeVolume top = make_probe_volume(test::axis_box({0, 0, 0}, {4, 4, 4}), {3, 3, 3}, {1, 1, 1}, test::constant_probe(2.0f));
    top.priority = 1;
    ProbeVolume holes = make_probe_volume(test::axis_box({2, 0, 0}, {4, 4, 4}), {3, 3, 3}, {2, 2, 2}, test::constant_probe(5.0f));
    holes.priority = lower_priority;
    for (std::size_t k = 0; k < holes.validity.size(); ++k) holes.validity[k] = k % 2 == 0 ? 1 : 0;
    w.volumes = {top, holes};
    ASSERT_TRUE(validate_world(w).ok());
    const WorldLookup fast = build_lookup(w, true);
    const WorldLookup portable = build_lookup(w, false);
    Rng rng(50 + static_cast<std::uint64_t>(lower_priority));
    for (int k = 0; k < 5000; ++k) {
      const Vec3 p = rng.vec(-6, 7);
      const LightingSample a = fast.sample(p);
      const SampleBreakdown e = fast.explain(p);
      ASSERT_EQ(e.sample.sh, a.sh) << k;
      ASSERT_LT(test::max_abs_diff(a.sh, portable.sample(p).sh), 2e-6f * std::max(1.0f, test::max_abs(a.sh))) << k;
    }
  }
}

}  // namespace
}  // namespace probekit
