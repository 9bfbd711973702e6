// The world lookup: trilinear interpolation, box shapes, thin volumes, invalid probes, the
// priority/overlap rule, environment-map weights and the index against brute force.
#include <array>
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "probekit/runtime/world/lookup.h"
#include "world/world_test_util.h"

namespace probekit {
namespace {

using test::affine_probe;
using test::axis_box;
using test::constant_probe;
using test::make_affine_volume;
using test::max_abs;
using test::max_abs_diff;
using test::Rng;

// Independent reference for one volume, in double: trilinear weights of the 8 probes around p
// (box-local grid coordinates clamped to the grid), written from the placement rule.
struct Corners {
  std::array<std::size_t, 8> index{};
  std::array<double, 8> weight{};
};
Corners reference_corners(const ProbeVolume& v, const Vec3& p) {
  const Vec3 l = world_to_local(v.box, p);
  std::array<std::size_t, 3> i0{}, i1{};
  std::array<double, 3> f{};
  for (int a = 0; a < 3; ++a) {
    const auto au = static_cast<std::size_t>(a);
    const std::uint32_t n = v.density[a];
    if (n == 1) {
      i0[au] = i1[au] = 0;
      f[au] = 0.0;
      continue;
    }
    double g = (static_cast<double>(l[a]) / v.box.half_extents[a] + 1.0) * 0.5 * (n - 1);
    g = std::clamp(g, 0.0, static_cast<double>(n - 1));
    const auto c = std::min(static_cast<std::size_t>(g), static_cast<std::size_t>(n - 2));
    i0[au] = c;
    i1[au] = c + 1;
    f[au] = g - static_cast<double>(c);
  }
  Corners out;
  for (std::size_t c = 0; c < 8; ++c) {
    const std::size_t x = (c & 1) ? i1[0] : i0[0], y = (c & 2) ? i1[1] : i0[1], z = (c & 4) ? i1[2] : i0[2];
    out.index[c] =
        v.probe_index(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), static_cast<std::uint32_t>(z));
    out.weight[c] = ((c & 1) ? f[0] : 1 - f[0]) * ((c & 2) ? f[1] : 1 - f[1]) * ((c & 4) ? f[2] : 1 - f[2]);
  }
  return out;
}

// sum_valid t_i L_i / V and V.
RadianceSh reference_renormalised(const ProbeVolume& v, const Vec3& p, double* validity) {
  const Corners c = reference_corners(v, p);
  std::array<double, 27> acc{};
  double sum = 0;
  for (std::size_t k = 0; k < 8; ++k) {
    if (!v.is_valid(c.index[k])) continue;
    sum += c.weight[k];
    for (int ch = 0; ch < 3; ++ch) {
      for (int i = 0; i < 9; ++i)
        acc[static_cast<std::size_t>(9 * ch + i)] += c.weight[k] * v.probes[c.index[k]].at(ch, i);
    }
  }
  *validity = sum;
  RadianceSh out;
  for (int ch = 0; ch < 3; ++ch) {
    for (int i = 0; i < 9; ++i)
      out.at(ch, i) = sum > 0 ? static_cast<float>(acc[static_cast<std::size_t>(9 * ch + i)] / sum) : 0.0f;
  }
  return out;
}

ProbeWorld world_with(std::vector<ProbeVolume> volumes, const RadianceSh& global = constant_probe(0.25f)) {
  ProbeWorld w;
  w.global_probe = global;
  w.volumes = std::move(volumes);
  EXPECT_TRUE(validate_world(w).ok()) << validate_world(w).error().to_string();
  return w;
}

TEST(WorldLookup, OutsideEveryVolumeGivesTheGlobalProbe) {
  const ProbeWorld empty = world_with({});
  const WorldLookup lk_empty(empty);
  EXPECT_EQ(lk_empty.sample({1, 2, 3}).sh, empty.global_probe);

  const ProbeWorld w = world_with({make_affine_volume(axis_box({0, 0, 0}, {2, 2, 2}), {3, 3, 3}, {0.5f, 0.5f, 0.5f})});
  const WorldLookup lk(w);
  EXPECT_EQ(lk.sample({5, 0, 0}).sh, w.global_probe);
  EXPECT_EQ(lk.sample({0, -2.0f, 0}).sh, w.global_probe);  // on the face: weight 0
  const float nan = std::nanf("");
  EXPECT_EQ(lk.sample({nan, 0, 0}).sh, w.global_probe);
  EXPECT_EQ(lk.sample({0, INFINITY, 0}).sh, w.global_probe);
}

TEST(WorldLookup, TrilinearReproducesAffineFieldsExactly) {
  const ProbeVolume v = make_affine_volume(axis_box({1, 2, -3}, {4, 3, 2}), {5, 4, 3}, {0.5f, 0.5f, 0.5f});
  const ProbeWorld w = world_with({v});
  const WorldLookup lk(w);
  Rng rng(1);
  float worst = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 p = Vec3{1, 2, -3} + Vec3{rng.uniform(-3.4f, 3.4f), rng.uniform(-2.4f, 2.4f), rng.uniform(-1.4f, 1.4f)};
    worst = std::max(worst, max_abs_diff(lk.sample(p).sh, affine_probe(p)));
  }
  EXPECT_LT(worst, 2e-6f);
}

TEST(WorldLookup, RotatedAndScaledBoxesReproduceAffineFields) {
  Rng rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const OrientedBox box{
        rng.vec(-20, 20), rng.rotation(), {rng.uniform(0.5f, 6), rng.uniform(0.5f, 6), rng.uniform(0.5f, 6)}};
    const ProbeGridDims dims{2 + static_cast<std::uint32_t>(rng.next() % 6),
                             2 + static_cast<std::uint32_t>(rng.next() % 6),
                             2 + static_cast<std::uint32_t>(rng.next() % 6)};
    const Vec3 fade = box.half_extents * 0.25f;
    const ProbeWorld w = world_with({make_affine_volume(box, dims, fade)});
    const WorldLookup lk(w);
    float worst = 0;
    for (int k = 0; k < 200; ++k) {
      // Points in the inner box, where the fade weight is exactly one.
      const Vec3 l{rng.uniform(-0.74f, 0.74f) * box.half_extents.x, rng.uniform(-0.74f, 0.74f) * box.half_extents.y,
                   rng.uniform(-0.74f, 0.74f) * box.half_extents.z};
      const Vec3 p = local_to_world(box, l);
      worst = std::max(worst, max_abs_diff(lk.sample(p).sh, affine_probe(p)));
    }
    EXPECT_LT(worst, 2e-5f) << "trial " << trial;
  }
}

TEST(WorldLookup, ProbesAreReturnedAtTheirOwnPositions) {
  Rng rng(3);
  const OrientedBox box{{3, 1, 2}, quat_from_axis_angle({0.3f, 1, 0.2f}, 0.7f), {3, 2, 4}};
  ProbeVolume v = make_probe_volume(box, {4, 3, 5}, {1, 1, 1});
  for (auto& p : v.probes) p = test::random_probe(rng);
  const ProbeWorld w = world_with({v});
  const WorldLookup lk(w);
  // Interior probes (faces have zero weight and the first interior slice may be in the fade).
  for (std::uint32_t k = 1; k + 1 < 5; ++k) {
    for (std::uint32_t j = 1; j + 1 < 3; ++j) {
      for (std::uint32_t i = 1; i + 1 < 4; ++i) {
        const Vec3 l = v.local_probe_position(i, j, k);
        if (std::fabs(l.x) > 2 || std::fabs(l.y) > 1 || std::fabs(l.z) > 3) continue;
        EXPECT_LT(max_abs_diff(lk.sample(v.probe_position(i, j, k)).sh, v.probes[v.probe_index(i, j, k)]), 2e-6f);
      }
    }
  }
}

TEST(WorldLookup, PointLineAndSheetVolumes) {
  Rng rng(4);
  const OrientedBox box{{0, 0, 0}, quat_from_axis_angle({0, 1, 0}, 0.4f), {4, 2, 3}};
  const Vec3 fade{1, 0.5f, 1};
  // A single probe: the same lighting everywhere in the inner box.
  {
    ProbeVolume v = make_probe_volume(box, {1, 1, 1}, fade, test::random_probe(rng));
    EXPECT_EQ(v.local_probe_position(0, 0, 0), Vec3{});
    const ProbeWorld w = world_with({v});
    const WorldLookup lk(w);
    for (int k = 0; k < 100; ++k) {
      const Vec3 p = local_to_world(box, {rng.uniform(-3, 3), rng.uniform(-1.5f, 1.5f), rng.uniform(-2, 2)});
      EXPECT_LT(max_abs_diff(lk.sample(p).sh, v.probes[0]), 1e-6f);
    }
  }
  // A line of probes along local x: varies with x only, and interpolates between slices.
  {
    ProbeVolume v = make_probe_volume(box, {5, 1, 1}, fade);
    for (auto& p : v.probes) p = test::random_probe(rng);
    EXPECT_EQ(v.local_probe_position(2, 0, 0), (Vec3{0, 0, 0}));
    EXPECT_EQ(v.local_probe_position(4, 0, 0), (Vec3{4, 0, 0}));
    const ProbeWorld w = world_with({v});
    const WorldLookup lk(w);
    for (int k = 0; k < 100; ++k) {
      const float x = rng.uniform(-3, 3);
      const RadianceSh on_axis = lk.sample(local_to_world(box, {x, 0, 0})).sh;
      const RadianceSh off_axis = lk.sample(local_to_world(box, {x, rng.uniform(-1.5f, 1.5f), rng.uniform(-2, 2)})).sh;
      EXPECT_LT(max_abs_diff(on_axis, off_axis), 2e-6f);
      const float g = (x / 4 + 1) * 2;  // grid coordinate, 4 cells
      const auto i = static_cast<std::size_t>(g);
      const RadianceSh expect = lerp(v.probes[i], v.probes[i + 1], g - static_cast<float>(i));
      EXPECT_LT(max_abs_diff(on_axis, expect), 2e-6f);
    }
  }
  // A sheet in local x-z: independent of local y; affine fields in x and z are exact.
  {
    const ProbeVolume v = make_affine_volume(box, {3, 1, 4}, fade);
    const ProbeWorld w = world_with({v});
    const WorldLookup lk(w);
    for (int k = 0; k < 100; ++k) {
      const float x = rng.uniform(-3, 3), z = rng.uniform(-2, 2);
      const RadianceSh a = lk.sample(local_to_world(box, {x, 0, z})).sh;
      const RadianceSh b = lk.sample(local_to_world(box, {x, rng.uniform(-1.5f, 1.5f), z})).sh;
      EXPECT_LT(max_abs_diff(a, b), 2e-6f);
      EXPECT_LT(max_abs_diff(a, affine_probe(local_to_world(box, {x, 0, z}))), 1e-5f);
    }
  }
}

TEST(WorldLookup, InvalidProbesAreDroppedAndTheRestRenormalised) {
  Rng rng(5);
  ProbeVolume v = make_probe_volume(axis_box({0, 0, 0}, {3, 3, 3}), {4, 4, 4}, {0.5f, 0.5f, 0.5f});
  for (auto& p : v.probes) p = test::random_probe(rng, 0.5f, 1.5f);
  for (std::size_t k = 0; k < v.validity.size(); ++k) v.validity[k] = (rng.next() % 4 == 0) ? 0 : 1;
  ProbeWorld w = world_with({v});
  w.settings.validity_fade = 0.05f;
  const WorldLookup lk(w);
  int checked = 0;
  for (int k = 0; k < 3000; ++k) {
    const Vec3 p = rng.vec(-2.4f, 2.4f);
    double validity = 0;
    const RadianceSh expect = reference_renormalised(w.volumes[0], p, &validity);
    const RadianceSh got = lk.sample(p).sh;
    if (validity >= 0.05) {
      EXPECT_LT(max_abs_diff(got, expect), 1e-5f) << "V = " << validity;
      ++checked;
    } else {
      // Fading out: (V / validity_fade) of the volume over the global probe.
      const float a = static_cast<float>(validity / 0.05);
      EXPECT_LT(max_abs_diff(got, expect * a + w.global_probe * (1 - a)), 1e-5f);
    }
  }
  EXPECT_GT(checked, 2000);
}

TEST(WorldLookup, AllInvalidCellFallsThroughToWhatIsBeneath) {
  const RadianceSh low = constant_probe(2.0f);
  ProbeVolume base = make_probe_volume(axis_box({0, 0, 0}, {10, 10, 10}), {2, 2, 2}, {1, 1, 1}, low);
  ProbeVolume top =
      make_probe_volume(axis_box({0, 0, 0}, {2, 2, 2}), {2, 2, 2}, {0.5f, 0.5f, 0.5f}, constant_probe(7.0f));
  top.priority = 1;
  std::fill(top.validity.begin(), top.validity.end(), 0);
  const ProbeWorld w = world_with({base, top});
  const WorldLookup lk(w);
  EXPECT_LT(max_abs_diff(lk.sample({0.2f, 0.1f, -0.3f}).sh, low), 1e-6f);
  // Without the base volume, the global probe shows through.
  const ProbeWorld w2 = world_with({top});
  const WorldLookup lk2(w2);
  EXPECT_EQ(lk2.sample({0.2f, 0.1f, -0.3f}).sh, w2.global_probe);
}

TEST(WorldLookup, HigherPriorityLiesOnTopAndFadesOverWhatIsBeneath) {
  const RadianceSh low = constant_probe(1.0f), high = constant_probe(5.0f);
  ProbeVolume base = make_probe_volume(axis_box({0, 0, 0}, {20, 20, 20}), {2, 2, 2}, {2, 2, 2}, low);
  ProbeVolume top = make_probe_volume(axis_box({0, 0, 0}, {4, 4, 4}), {2, 2, 2}, {2, 2, 2}, high);
  top.priority = 3;
  for (int order = 0; order < 2; ++order) {
    // The file order must not matter, only the priority.
    const ProbeWorld w = order == 0 ? world_with({base, top}) : world_with({top, base});
    const WorldLookup lk(w);
    EXPECT_LT(max_abs_diff(lk.sample({1, 1, 1}).sh, high), 1e-6f);
    for (float x = 2.0f; x <= 4.0f; x += 0.125f) {
      const float f = fade_curve((4.0f - x) / 2.0f);
      EXPECT_LT(max_abs_diff(lk.sample({x, 0, 0}).sh, high * f + low * (1 - f)), 1e-5f) << x;
    }
    EXPECT_LT(max_abs_diff(lk.sample({6, 0, 0}).sh, low), 1e-6f);
  }
}

TEST(WorldLookup, EqualPrioritiesBlendByWeight) {
  const RadianceSh a = constant_probe(1.0f), b = constant_probe(3.0f);
  const ProbeVolume va = make_probe_volume(axis_box({-3, 0, 0}, {4, 4, 4}), {2, 2, 2}, {2, 4, 4}, a);
  const ProbeVolume vb = make_probe_volume(axis_box({3, 0, 0}, {4, 4, 4}), {2, 2, 2}, {2, 4, 4}, b);
  const ProbeWorld w = world_with({va, vb});
  const WorldLookup lk(w);
  for (float x = -0.9f; x <= 0.9f; x += 0.1f) {
    const Vec3 p{x, 0.3f, -0.2f};
    const float wa = volume_fade_weight(world_to_local(va.box, p), va.box.half_extents, va.fade_distance);
    const float wb = volume_fade_weight(world_to_local(vb.box, p), vb.box.half_extents, vb.fade_distance);
    const float s = wa + wb;
    const RadianceSh expect = s >= 1 ? (a * wa + b * wb) * (1 / s) : a * wa + b * wb + w.global_probe * (1 - s);
    EXPECT_LT(max_abs_diff(lk.sample(p).sh, expect), 1e-5f) << x;
    // Symmetry: swapping the file order gives the same lighting.
    const ProbeWorld w_swapped = world_with({vb, va});
    const WorldLookup lk_swapped(w_swapped);
    EXPECT_LT(max_abs_diff(lk_swapped.sample(p).sh, lk.sample(p).sh), 1e-6f);
  }
}

TEST(WorldLookup, MatchingFadeOverlapsLeaveNoGapToTheGlobalProbe) {
  // Two boxes side by side whose fade regions overlap exactly: the smoothstep weights add up to
  // one across the overlap, so the global probe never shows between them.
  const ProbeVolume va = make_probe_volume(axis_box({-4, 0, 0}, {5, 5, 5}), {2, 2, 2}, {2, 1, 1}, constant_probe(1));
  const ProbeVolume vb = make_probe_volume(axis_box({4, 0, 0}, {5, 5, 5}), {2, 2, 2}, {2, 1, 1}, constant_probe(2));
  const ProbeWorld w = world_with({va, vb});
  const WorldLookup lk(w);
  for (float x = -1.0f; x <= 1.0f; x += 0.05f) {
    const SampleBreakdown b = lk.explain({x, 0, 0});
    EXPECT_LT(b.global_weight, 1e-6f) << x;
  }
}

TEST(WorldLookup, EnvironmentWeightsFollowTheFadeAndSumToOne) {
  ProbeWorld w;
  w.environment_maps = {{"env/tunnel.exr", {0, 0, 0}}, {"env/sky.exr", {0, 50, 0}}, {"env/garage.exr", {8, 0, 0}}};
  w.settings.global_environment_map = 1;
  ProbeVolume tunnel = make_probe_volume(axis_box({0, 0, 0}, {6, 6, 6}), {2, 2, 2}, {2, 2, 2}, constant_probe(1));
  tunnel.environment_map = 0;
  ProbeVolume tunnel2 = make_probe_volume(axis_box({10, 0, 0}, {6, 6, 6}), {2, 2, 2}, {2, 2, 2}, constant_probe(2));
  tunnel2.environment_map = 0;  // shares the tunnel's map
  ProbeVolume light_only = make_probe_volume(axis_box({0, 0, 0}, {1, 1, 1}), {2, 2, 2}, {0.5f, 0.5f, 0.5f});
  light_only.priority = 5;  // on top, but without a map: passes the environment choice through
  w.volumes = {tunnel, tunnel2, light_only};
  ASSERT_TRUE(validate_world(w).ok());
  const WorldLookup lk(w);
  EXPECT_EQ(lk.sample({0.1f, 0, 0}).environment.count, 1u);
  EXPECT_FLOAT_EQ(lk.sample({0.1f, 0, 0}).environment.weight_of(0), 1.0f);
  EXPECT_FLOAT_EQ(lk.sample({30, 0, 0}).environment.weight_of(1), 1.0f);
  // Across the fade to the outside: tunnel f, sky 1 - f.
  for (float y = 4.0f; y <= 6.0f; y += 0.25f) {
    const EnvBlend e = lk.sample({0, y, 0}).environment;
    const float f = fade_curve((6 - y) / 2);
    EXPECT_NEAR(e.weight_of(0), f, 1e-6f);
    EXPECT_NEAR(e.weight_of(1), 1 - f, 1e-6f);
  }
  // Between the two tunnel volumes (they overlap in x in [4, 6]): no switch at all.
  for (float x = 3.0f; x <= 7.0f; x += 0.1f)
    EXPECT_NEAR(lk.sample({x, 0, 0}).environment.weight_of(0), 1.0f, 1e-6f) << x;
  // Weights always sum to one and come heaviest first.
  Rng rng(6);
  for (int k = 0; k < 2000; ++k) {
    const EnvBlend e = lk.sample(rng.vec(-8, 18)).environment;
    float sum = 0;
    for (std::uint32_t i = 0; i < e.count; ++i) {
      sum += e.maps[i].weight;
      EXPECT_GT(e.maps[i].weight, 0.0f);
      if (i > 0) {
        EXPECT_GE(e.maps[i - 1].weight, e.maps[i].weight);
      }
    }
    EXPECT_NEAR(sum, 1.0f, 1e-6f);
  }
  // Without a global map, the uncovered share is named kNoEnvironmentMap.
  w.settings.global_environment_map = kNoEnvironmentMap;
  const WorldLookup lk2(w);
  const EnvBlend e = lk2.sample({0, 5, 0}).environment;
  EXPECT_NEAR(e.weight_of(kNoEnvironmentMap) + e.weight_of(0), 1.0f, 1e-6f);
  EXPECT_GT(e.weight_of(kNoEnvironmentMap), 0.0f);
}

ProbeWorld random_world(Rng& rng, int volumes, float spread) {
  ProbeWorld w;
  w.global_probe = test::random_probe(rng);
  w.environment_maps = {{"a.exr", {}}, {"b.exr", {}}, {"c.exr", {}}};
  w.settings.global_environment_map = 2;
  for (int k = 0; k < volumes; ++k) {
    const OrientedBox box{rng.vec(-spread, spread), rng.rotation(), rng.vec(0.5f, 5)};
    ProbeVolume v = make_probe_volume(
        box,
        {1 + static_cast<std::uint32_t>(rng.next() % 4), 1 + static_cast<std::uint32_t>(rng.next() % 4),
         1 + static_cast<std::uint32_t>(rng.next() % 4)},
        box.half_extents * rng.uniform(0.1f, 1.0f));
    for (auto& p : v.probes) p = test::random_probe(rng);
    for (auto& b : v.validity) b = rng.next() % 5 == 0 ? 0 : 1;
    v.priority = static_cast<std::int32_t>(rng.next() % 3);
    v.environment_map = static_cast<std::int32_t>(rng.next() % 4) - 1;
    if (rng.next() % 4 == 0) v.overrides.directional.push_back({normalize(rng.vec(-1, 1)), rng.vec(0, 2)});
    if (rng.next() % 4 == 0) v.overrides.ambient.push_back({rng.vec(0, 0.5f)});
    w.volumes.push_back(std::move(v));
  }
  EXPECT_TRUE(validate_world(w).ok()) << validate_world(w).error().to_string();
  return w;
}

TEST(WorldLookup, IndexGivesExactlyTheBruteForceResult) {
  Rng rng(7);
  const ProbeWorld w = random_world(rng, 60, 25);
  for (const float cell : {0.0f, 0.7f, 13.0f}) {
    const WorldLookup lk(w, VolumeIndexSettings{cell, std::size_t{1} << 20});
    for (int k = 0; k < 20000; ++k) {
      const Vec3 p = rng.vec(-32, 32);
      const LightingSample a = lk.sample(p);
      const LightingSample b = lk.sample_without_index(p);
      ASSERT_EQ(std::memcmp(&a.sh, &b.sh, sizeof(RadianceSh)), 0) << "cell " << cell << " point " << k;
      ASSERT_EQ(a.environment, b.environment);
      ASSERT_EQ(lk.sample_sh(p), a.sh);
    }
  }
}

TEST(WorldLookup, ExplainAccountsForEveryShare) {
  Rng rng(8);
  const ProbeWorld w = random_world(rng, 30, 10);
  const WorldLookup lk(w);
  int multi = 0;
  for (int k = 0; k < 3000; ++k) {
    const Vec3 p = rng.vec(-12, 12);
    const SampleBreakdown b = lk.explain(p);
    float total = b.global_weight;
    float env_total = 0;
    for (const auto& c : b.volumes) {
      total += c.effective;
      env_total += c.environment;
      EXPECT_GT(c.fade, 0.0f);
      EXPECT_LE(c.weight, c.fade);
      EXPECT_LE(c.effective, c.weight + 1e-6f);
    }
    EXPECT_NEAR(total, 1.0f, 1e-5f);
    EXPECT_LE(env_total, 1.0f + 1e-5f);
    multi += b.volumes.size() > 1 ? 1 : 0;
    const RadianceSh s = lk.sample(p).sh;
    // explain() always takes the general path; sample() may take the fast path: same values.
    EXPECT_EQ(b.sample.sh, s);
    EXPECT_LT(max_abs_diff(b.probes_sh + b.overrides_sh, s), 1e-5f * std::max(1.0f, max_abs(s)));
    EXPECT_EQ(b.sample.environment, lk.sample(p).environment);
  }
  EXPECT_GT(multi, 100);  // the test saw overlaps
}

TEST(WorldLookup, FastPathGivesTheGeneralPathsValues) {
  // No overrides and every volume with a map: the fast path is taken wherever a volume covers
  // fully; explain() computes the same points through the general layering.
  Rng rng(9);
  ProbeWorld w = random_world(rng, 20, 8);
  int fast = 0;
  for (auto& v : w.volumes) {
    v.overrides = {};
    v.environment_map = 0;
  }
  const WorldLookup lk(w);
  for (int k = 0; k < 5000; ++k) {
    const Vec3 p = rng.vec(-10, 10);
    const SampleBreakdown b = lk.explain(p);
    const LightingSample s = lk.sample(p);
    ASSERT_EQ(b.sample.sh, s.sh);
    ASSERT_EQ(b.sample.environment, s.environment);
    ASSERT_EQ(lk.sample_sh(p), s.sh);
    fast += (!b.volumes.empty() && b.volumes[0].weight == 1.0f) ? 1 : 0;
  }
  EXPECT_GT(fast, 100);  // points where the fast path applies were among them
}

TEST(WorldLookup, OverridesAddInsideTheVolumeWeightedByItsFade) {
  ProbeVolume v = make_probe_volume(axis_box({0, 0, 0}, {4, 4, 4}), {2, 2, 2}, {2, 2, 2}, constant_probe(1));
  const Vec3 d = normalize(Vec3{1, 2, 0.5f});
  v.overrides.directional.push_back({d, {2, 1, 0.5f}});
  v.overrides.ambient.push_back({{0.1f, 0.2f, 0.3f}});
  // A higher volume on top does not hide the overrides of the one beneath.
  ProbeVolume top = make_probe_volume(axis_box({0, 0, 0}, {1, 1, 1}), {2, 2, 2}, {0.5f, 0.5f, 0.5f}, constant_probe(3));
  top.priority = 2;
  const ProbeWorld w = world_with({v, top});
  const WorldLookup lk(w);
  const RadianceSh light = constant_override_sh(v.overrides);
  EXPECT_GT(max_abs(light), 0.1f);
  EXPECT_LT(max_abs_diff(lk.sample({0, 0, 0}).sh, constant_probe(3) + light), 1e-5f);
  EXPECT_LT(max_abs_diff(lk.sample({0, 1.5f, 1.5f}).sh, constant_probe(1) + light), 1e-5f);
  const float f = fade_curve((4 - 3.0f) / 2);
  EXPECT_LT(max_abs_diff(lk.sample({3, 0, 0}).sh, (constant_probe(1) + light) * f + w.global_probe * (1 - f)), 1e-5f);
  EXPECT_EQ(lk.sample({5, 0, 0}).sh, w.global_probe);
}

}  // namespace
}  // namespace probekit
