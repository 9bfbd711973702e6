// The lookup's AVX2 paths against the portable ones, and the in-place entry points against
// sample(): random worlds with invalid probes, overlapping volumes of several priorities, mixed
// environment maps, points crowded onto box and fade boundaries, after a file round trip in
// every probe encoding. (On a CPU without AVX2 both lookups are portable and the comparison is
// trivially exact; the other checks still run.)
#include <limits>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/runtime/world/lookup.h"
#include "world/world_test_util.h"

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
    const ProbeGridDims dims{1 + static_cast<std::uint32_t>(rng.next() % 5),
                             1 + static_cast<std::uint32_t>(rng.next() % 5),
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
      pts.push_back(
          local_to_world(v.box, {l.x * v.box.half_extents.x, l.y * v.box.half_extents.y, l.z * v.box.half_extents.z}));
    }
  }
  return pts;
}

WorldLookup build_lookup(const ProbeWorld& w, bool simd) {
  return WorldLookup(w, {}, simd ? KernelChoice::automatic : KernelChoice::portable);
}

// sample_batch over the whole of pts, with and without the environment, then (max_len > 0) over
// sub-batches of 1 to max_len points from shifting starts (tail groups, batches shorter than a
// group, chunks that start anywhere): every result must be sample()'s bits. Fatal failures
// inside; callers wrap the call in ASSERT_NO_FATAL_FAILURE.
void expect_batches_match_points(const WorldLookup& lk, std::span<const Vec3> pts, std::size_t max_len) {
  std::vector<LightingSample> expect(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) expect[k] = lk.sample(pts[k]);
  std::vector<RadianceSh> sh(pts.size()), sh_only(pts.size());
  std::vector<EnvBlend> env(pts.size());
  lk.sample_batch(pts, sh, env);
  lk.sample_batch(pts, sh_only);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    ASSERT_EQ(sh[k], expect[k].sh) << k;
    ASSERT_EQ(env[k], expect[k].environment) << k;
    ASSERT_EQ(sh_only[k], expect[k].sh) << k;
  }
  if (max_len == 0) return;
  std::size_t start = 0;
  for (std::size_t len = 1; start + len <= pts.size(); len = len % max_len + 1) {
    const std::span<const Vec3> part = pts.subspan(start, len);
    lk.sample_batch(part, std::span<RadianceSh>(sh.data(), len), std::span<EnvBlend>(env.data(), len));
    lk.sample_batch(part, std::span<RadianceSh>(sh_only.data(), len));
    for (std::size_t j = 0; j < len; ++j) {
      ASSERT_EQ(sh[j], expect[start + j].sh) << start + j;
      ASSERT_EQ(env[j], expect[start + j].environment) << start + j;
      ASSERT_EQ(sh_only[j], expect[start + j].sh) << start + j;
    }
    start += len + len / 3;
  }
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
            << to_string(enc) << " point " << k;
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
      // The batch gives the per-point results, with and without the environment, in both
      // lookups.
      for (const WorldLookup* lk : {&fast, &portable})
        ASSERT_NO_FATAL_FAILURE(expect_batches_match_points(*lk, pts, 0));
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
    ProbeVolume top =
        make_probe_volume(test::axis_box({0, 0, 0}, {4, 4, 4}), {3, 3, 3}, {1, 1, 1}, test::constant_probe(2.0f));
    top.priority = 1;
    ProbeVolume holes =
        make_probe_volume(test::axis_box({2, 0, 0}, {4, 4, 4}), {3, 3, 3}, {2, 2, 2}, test::constant_probe(5.0f));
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

// sample_batch decides groups of 8 points whose only candidate is the same volume in one 8-lane
// pass (find_one_volume8_avx2). Runs of points fully inside one lone volume, runs straddling its
// faces and fade region (some lanes outside: the global probe), runs in a volume with invalid
// probes and all-invalid cells, runs mixing lone and overlapping volumes, and batches of every
// length and start (tail groups under 8): each result must be sample()'s and explain()'s bits.
TEST(WorldLookupSimd, BatchDecidesGroupsOfOneVolumeLikeThePointPath) {
  Rng rng(70);
  ProbeWorld w;
  w.global_probe = test::random_probe(rng);
  w.environment_maps = {{"a.exr", {}}, {"b.exr", {}}};
  w.settings.global_environment_map = 1;
  // 0: lone, rotated, all valid. 1: lone, with holes (its two lowest probe layers invalid, so
  // the cells of its lowest layer have none valid). 2, 3: an overlapping pair. 4: lone, of
  // density 1 on one axis.
  const OrientedBox boxes[] = {{{-60, 0, 0}, rng.rotation(), {8, 3, 6}},
                               {{0, 0, 0}, rng.rotation(), {7, 4, 5}},
                               {{60, 0, 0}, rng.rotation(), {6, 5, 4}},
                               {{63, 1, 1}, rng.rotation(), {5, 4, 6}},
                               {{0, 0, 60}, rng.rotation(), {6, 2, 6}}};
  const ProbeGridDims dims[] = {{5, 3, 4}, {4, 4, 3}, {3, 3, 3}, {4, 2, 3}, {4, 1, 3}};
  for (int k = 0; k < 5; ++k) {
    ProbeVolume v = make_probe_volume(boxes[k], dims[k], boxes[k].half_extents * rng.uniform(0.1f, 0.5f));
    for (auto& p : v.probes) p = test::random_probe(rng, -0.5f, 2.0f);
    if (k == 1) {
      for (std::size_t b = 0; b < v.validity.size(); ++b) v.validity[b] = (b < 32 || rng.next() % 4 == 0) ? 0 : 1;
    }
    if (k == 3) v.priority = 1;
    // Volume 1's map differs from the global one: its empty cells still switch the map.
    const std::int32_t maps[] = {kNoEnvironmentMap, 0, 1, 0, 1};
    v.environment_map = maps[k];
    w.volumes.push_back(std::move(v));
  }
  ASSERT_TRUE(validate_world(w).ok());
  const WorldLookup fast = build_lookup(w, true);
  const WorldLookup portable = build_lookup(w, false);

  // Local coordinates in [-lim, lim] of volume k: well inside (lim < 1) or across the faces.
  auto in_volume = [&](int k, float lim) {
    const Vec3 l = rng.vec(-lim, lim);
    const OrientedBox& b = w.volumes[static_cast<std::size_t>(k)].box;
    return local_to_world(b, {l.x * b.half_extents.x, l.y * b.half_extents.y, l.z * b.half_extents.z});
  };
  std::vector<Vec3> pts;
  for (int run = 0; run < 400; ++run) {
    const int kind = run % 6;
    for (int j = 0; j < 8; ++j) {
      switch (kind) {
        case 0: pts.push_back(in_volume(0, 0.95f)); break;                                // one volume, inside
        case 1: pts.push_back(in_volume(run % 2 ? 0 : 4, 1.15f)); break;                  // straddling faces and fades
        case 2: pts.push_back(in_volume(1, 1.1f)); break;                                 // holes, empty cells
        case 3: pts.push_back(in_volume(static_cast<int>(rng.next() % 5), 1.1f)); break;  // mixed
        case 4: pts.push_back(in_volume(j < 5 ? 0 : 2, 1.0f)); break;  // a lone and an overlapped volume
        default: pts.push_back(in_volume(4, 0.9f)); break;             // the flat volume
      }
    }
  }
  // The lone volumes' points must meet the one-candidate case (else the test proves nothing).
  std::size_t one_candidate = 0;
  for (const Vec3& p : pts) one_candidate += fast.index().candidates(p).size() == 1 ? 1 : 0;
  EXPECT_GT(one_candidate, pts.size() / 2);

  std::vector<LightingSample> expect(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    expect[k] = fast.sample(pts[k]);
    const SampleBreakdown e = fast.explain(pts[k]);
    ASSERT_EQ(e.sample.sh, expect[k].sh) << k;
    ASSERT_EQ(e.sample.environment, expect[k].environment) << k;
  }
  // The whole list, then sub-batches of every length 1..19 from shifting starts.
  for (const WorldLookup* lk : {&fast, &portable}) ASSERT_NO_FATAL_FAILURE(expect_batches_match_points(*lk, pts, 19));
}

// sample_batch sorts each chunk of points by candidate list and classifies each run of a shared
// list by the volumes that contain each point: those one volume owns go through its one-volume
// run, those inside exactly two through the two-volume run, those inside none get the global
// probe, the rest go point by point. A chain of overlapping, rotated volumes (a road: neighbours overlap at their
// fades, so index cells list two or three volumes while most points lie in one), some with
// holes and empty cells, higher-priority detail volumes on top, points in random order across
// chunk boundaries: each result must be sample()'s and explain()'s bits.
TEST(WorldLookupSimd, BatchDecidesSharedCandidateListsLikeThePointPath) {
  Rng rng(71);
  ProbeWorld w;
  w.global_probe = test::random_probe(rng);
  w.environment_maps = {{"a.exr", {}}, {"b.exr", {}}};
  w.settings.global_environment_map = 1;
  constexpr int kSegments = 12;
  for (int k = 0; k < kSegments; ++k) {
    const float a = 0.15f * static_cast<float>(k);
    const OrientedBox box{{60.0f * std::sin(a), 0.0f, 60.0f * (1.0f - std::cos(a))},
                          quat_from_axis_angle({0, 1, 0}, -a),
                          {6.0f, 3.0f, 5.0f}};
    ProbeVolume v = make_probe_volume(box, {4, 2, 3}, {2.0f, 1.0f, 1.5f});
    for (auto& p : v.probes) p = test::random_probe(rng, -0.5f, 2.0f);
    if (k % 3 == 1) {
      for (std::size_t b = 0; b < v.validity.size(); ++b) v.validity[b] = (b < 8 || rng.next() % 4 == 0) ? 0 : 1;
    }
    v.environment_map = (k / 4) % 2 == 0 ? 0 : kNoEnvironmentMap;
    w.volumes.push_back(std::move(v));
    if (k % 4 == 2) {
      ProbeVolume d = make_probe_volume({box.centre, box.rotation, {2.0f, 1.5f, 2.0f}}, {2, 2, 2}, {0.5f, 0.5f, 0.5f});
      for (auto& p : d.probes) p = test::random_probe(rng, -0.5f, 2.0f);
      d.priority = 1;
      w.volumes.push_back(std::move(d));
    }
  }
  ASSERT_TRUE(validate_world(w).ok());
  const WorldLookup fast = build_lookup(w, true);
  const WorldLookup portable = build_lookup(w, false);

  // Points along the chain, inside, across the faces and in the overlaps, shuffled.
  std::vector<Vec3> pts;
  for (int k = 0; k < 2600; ++k) {
    const OrientedBox& b = w.volumes[rng.next() % w.volumes.size()].box;
    const Vec3 l = rng.vec(-1.1f, 1.1f);
    pts.push_back(local_to_world(b, {l.x * b.half_extents.x, l.y * b.half_extents.y, l.z * b.half_extents.z}));
  }
  // Clusters in one spot (as objects kept in spatial order are): many share a cell's list.
  for (int k = 0; k < 80; ++k) {
    const Vec3 c = pts[rng.next() % pts.size()];
    for (int j = 0; j < 11; ++j) pts.push_back(c + rng.vec(-0.4f, 0.4f));
  }
  for (std::size_t k = pts.size() - 1; k > 0; --k) std::swap(pts[k], pts[rng.next() % (k + 1)]);
  // The case this test is about must occur: a list of several volumes, exactly one containing
  // the point (else it proves nothing).
  std::size_t shared_one = 0, shared_two = 0;
  for (const Vec3& p : pts) {
    const auto c = fast.index().candidates(p);
    if (c.size() < 2) continue;
    std::size_t inside = 0;
    for (const std::uint32_t v : c) {
      const ProbeVolume& vol = w.volumes[v];
      inside += volume_fade_weight(world_to_local(vol.box, p), vol.box.half_extents, vol.fade_distance) > 0.0f ? 1 : 0;
    }
    shared_one += inside == 1 ? 1 : 0;
    shared_two += inside == 2 ? 1 : 0;
  }
  EXPECT_GT(shared_one, pts.size() / 4);
  // And points inside exactly two (neighbours at their overlap, or a detail volume over its
  // road volume): the two-volume runs.
  EXPECT_GT(shared_two, pts.size() / 10);

  for (const WorldLookup* lk : {&fast, &portable}) ASSERT_NO_FATAL_FAILURE(expect_batches_match_points(*lk, pts, 13));
  for (std::size_t k = 0; k < pts.size(); k += 7) {
    const SampleBreakdown e = fast.explain(pts[k]);
    const LightingSample s = fast.sample(pts[k]);
    ASSERT_EQ(e.sample.sh, s.sh) << k;
    ASSERT_EQ(e.sample.environment, s.environment) << k;
  }
}

// A world of no volumes has an index of no cells: the batch must not read it (asan), and every
// point, finite or not, is the global probe with the global map.
TEST(WorldLookupSimd, BatchInAWorldWithoutVolumesIsTheGlobalProbe) {
  Rng rng(72);
  ProbeWorld w;
  w.global_probe = test::random_probe(rng);
  w.environment_maps = {{"sky.exr", {}}};
  w.settings.global_environment_map = 0;
  ASSERT_TRUE(validate_world(w).ok());
  for (const bool simd : {true, false}) {
    const WorldLookup lk = build_lookup(w, simd);
    std::vector<Vec3> pts;
    for (int k = 0; k < 37; ++k) pts.push_back(rng.vec(-100.0f, 100.0f));
    pts.push_back({std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f});
    std::vector<RadianceSh> sh(pts.size());
    std::vector<EnvBlend> env(pts.size());
    lk.sample_batch(pts, sh, env);
    for (std::size_t k = 0; k < pts.size(); ++k) {
      EXPECT_EQ(sh[k], w.global_probe) << k;
      ASSERT_EQ(env[k].count, 1u) << k;
      EXPECT_EQ(env[k].maps[0].map, 0) << k;
      EXPECT_EQ(env[k].maps[0].weight, 1.0f) << k;
    }
  }
}

}  // namespace
}  // namespace probekit
