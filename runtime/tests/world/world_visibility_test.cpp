// Probe visibility: the occluder-plane words and the lookup's per-corner rule (world/visibility.h).
#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/world/lookup.h"
#include "probekit/runtime/world/visibility.h"
#include "world/world_test_util.h"

namespace probekit {
namespace {

using test::axis_box;
using test::constant_probe;
using test::Rng;

TEST(OccluderPlane, WordsKeepNormalAndOffset) {
  Rng rng(7);
  const float diagonal = 3.0f;
  for (int k = 0; k < 2000; ++k) {
    OccluderPlane plane;
    plane.normal = normalize(rng.vec(-1.0f, 1.0f));
    plane.offset = rng.uniform(-diagonal, diagonal);
    const std::uint32_t word = encode_occluder_plane(plane, diagonal);
    ASSERT_NE(word, kClearOctant);
    const OccluderPlane back = decode_occluder_plane(word, diagonal);
    EXPECT_GT(dot(back.normal, plane.normal), std::cos(0.3f * 3.14159265f / 180.0f)) << k;
    EXPECT_NEAR(back.offset, plane.offset, diagonal / 4094.0f) << k;
  }
}

TEST(OccluderPlane, VisibilityFallsOverTheBandBehindThePlane) {
  const float diagonal = 3.2f;
  const float band = kVisibilityBand * diagonal;
  // A wall 1 m in front of the probe along +x: the normal points back at the probe.
  const std::uint32_t word = encode_occluder_plane({{-1.0f, 0.0f, 0.0f}, 1.0f}, diagonal);
  EXPECT_FLOAT_EQ(occluder_visibility(word, {0.5f, 0.3f, 0.0f}, diagonal), 1.0f);
  EXPECT_NEAR(occluder_visibility(word, {1.0f + 0.5f * band, 0.0f, 0.0f}, diagonal), 0.5f, 0.02f);
  EXPECT_FLOAT_EQ(occluder_visibility(word, {1.5f, -0.2f, 0.1f}, diagonal), 0.0f);
  EXPECT_FLOAT_EQ(occluder_visibility(kClearOctant, {9.0f, 9.0f, 9.0f}, diagonal), 1.0f);
}

// One cell (2 x 2 x 2 probes, 2 m apart): the four probes at local x = -1 hold `left`, those at
// x = +1 hold `right`. With a wall, a plane at local x = wall_x in each probe's octant facing
// the cell hides the other side.
ProbeWorld wall_world(float left, float right, bool with_wall, float wall_x = 0.5f, const Quat& rotation = {}) {
  ProbeWorld world;
  world.global_probe = constant_probe(100.0f);
  ProbeVolume v =
      make_probe_volume({{1.0f, 2.0f, 3.0f}, rotation, {1.0f, 1.0f, 1.0f}}, {2, 2, 2}, {0.01f, 0.01f, 0.01f});
  for (std::uint32_t k = 0; k < 2; ++k)
    for (std::uint32_t j = 0; j < 2; ++j)
      for (std::uint32_t i = 0; i < 2; ++i) v.probes[v.probe_index(i, j, k)] = constant_probe(i == 0 ? left : right);
  if (with_wall) {
    const float diagonal = cell_diagonal(v);
    v.visibility.assign(v.probe_count() * kOctantsPerProbe, kClearOctant);
    for (std::uint32_t k = 0; k < 2; ++k) {
      for (std::uint32_t j = 0; j < 2; ++j) {
        for (std::uint32_t i = 0; i < 2; ++i) {
          const float probe_x = i == 0 ? -1.0f : 1.0f;
          const OccluderPlane plane{{i == 0 ? -1.0f : 1.0f, 0.0f, 0.0f}, std::fabs(wall_x - probe_x)};
          const int octant = octant_index(i == 0, j == 0, k == 0);
          v.visibility[v.probe_index(i, j, k) * kOctantsPerProbe + static_cast<std::size_t>(octant)] =
              encode_occluder_plane(plane, diagonal);
        }
      }
    }
  }
  world.volumes.push_back(std::move(v));
  return world;
}

Vec3 at_local(const ProbeWorld& world, const Vec3& local) { return local_to_world(world.volumes[0].box, local); }

TEST(WorldVisibility, AWallKeepsEachSideToItsOwnProbes) {
  const ProbeWorld open = wall_world(10.0f, 1.0f, false);
  const ProbeWorld walled = wall_world(10.0f, 1.0f, true);
  ASSERT_TRUE(validate_world(walled).ok());
  const WorldLookup open_lookup(open), walled_lookup(walled);
  const Vec3 left_of_wall = at_local(walled, {0.0f, 0.1f, -0.2f});
  const Vec3 right_of_wall = at_local(walled, {0.8f, -0.3f, 0.4f});
  // Without the planes the point left of the wall mixes both sides half and half.
  EXPECT_NEAR(open_lookup.sample_sh(left_of_wall).at(0, 0), 5.5f, 1e-4f);
  EXPECT_NEAR(walled_lookup.sample_sh(left_of_wall).at(0, 0), 10.0f, 1e-4f);
  EXPECT_NEAR(walled_lookup.sample_sh(right_of_wall).at(0, 0), 1.0f, 1e-4f);
}

TEST(WorldVisibility, TheRuleIsTheSameInARotatedBox) {
  const Quat turn = normalize(Quat{0.3f, -0.5f, 0.2f, 0.7f});
  const ProbeWorld walled = wall_world(10.0f, 1.0f, true, 0.5f, turn);
  const WorldLookup lookup(walled);
  EXPECT_NEAR(lookup.sample_sh(at_local(walled, {0.0f, 0.1f, -0.2f})).at(0, 0), 10.0f, 1e-3f);
  EXPECT_NEAR(lookup.sample_sh(at_local(walled, {0.8f, -0.3f, 0.4f})).at(0, 0), 1.0f, 1e-3f);
}

TEST(WorldVisibility, ThePlanesChangeNothingOnTheProbesSideOfThem) {
  // The left probes see a wall at local x = 0.8; points short of it keep all 8 probes.
  const ProbeWorld open = wall_world(10.0f, 1.0f, false);
  ProbeWorld walled = open;
  ProbeVolume& v = walled.volumes[0];
  v.visibility.assign(v.probe_count() * kOctantsPerProbe, kClearOctant);
  for (std::uint32_t k = 0; k < 2; ++k)
    for (std::uint32_t j = 0; j < 2; ++j)
      v.visibility[v.probe_index(0, j, k) * kOctantsPerProbe +
                   static_cast<std::size_t>(octant_index(true, j == 0, k == 0))] =
          encode_occluder_plane({{-1.0f, 0.0f, 0.0f}, 1.8f}, cell_diagonal(v));
  const WorldLookup open_lookup(open), walled_lookup(walled);
  Rng rng(3);
  for (int k = 0; k < 200; ++k) {
    const Vec3 local{rng.uniform(-0.98f, 0.75f), rng.uniform(-0.98f, 0.98f), rng.uniform(-0.98f, 0.98f)};
    const Vec3 p = at_local(open, local);
    EXPECT_NEAR(walled_lookup.sample_sh(p).at(1, 4), open_lookup.sample_sh(p).at(1, 4), 1e-4f) << k;
  }
  // Past the wall the left probes drop out.
  EXPECT_NEAR(walled_lookup.sample_sh(at_local(open, {0.95f, 0.0f, 0.0f})).at(0, 0), 1.0f, 1e-4f);
}

TEST(WorldVisibility, APointNoProbeSeesKeepsTheValidityWeights) {
  // Both sides' planes hide the point (a wall 0.6 m thick around x = 0): it lies inside the wall.
  ProbeWorld world = wall_world(10.0f, 1.0f, true, 0.3f);
  ProbeVolume& v = world.volumes[0];
  const float diagonal = cell_diagonal(v);
  for (std::uint32_t k = 0; k < 2; ++k)
    for (std::uint32_t j = 0; j < 2; ++j) {
      const OccluderPlane plane{{-1.0f, 0.0f, 0.0f}, 0.7f};  // the left probes' wall face at x = -0.3
      v.visibility[v.probe_index(0, j, k) * kOctantsPerProbe +
                   static_cast<std::size_t>(octant_index(true, j == 0, k == 0))] =
          encode_occluder_plane(plane, diagonal);
    }
  const WorldLookup lookup(world);
  EXPECT_NEAR(lookup.sample_sh(at_local(world, {0.0f, 0.0f, 0.0f})).at(0, 0), 5.5f, 1e-4f);
}

TEST(WorldVisibility, BatchesAndExplainAgreeWithSample) {
  const ProbeWorld walled = wall_world(10.0f, 1.0f, true);
  Rng rng(11);
  std::vector<Vec3> points;
  for (int k = 0; k < 300; ++k) points.push_back(at_local(walled, rng.vec(-1.2f, 1.2f)));
  for (const KernelChoice kernels : {KernelChoice::portable, KernelChoice::automatic}) {
    const WorldLookup lookup(walled, {}, kernels);
    std::vector<RadianceSh> batch(points.size());
    lookup.sample_batch(points, batch);
    for (std::size_t k = 0; k < points.size(); ++k) {
      const RadianceSh one = lookup.sample_sh(points[k]);
      EXPECT_EQ(std::memcmp(&one, &batch[k], sizeof(one)), 0) << k;
      const SampleBreakdown why = lookup.explain(points[k]);
      EXPECT_EQ(std::memcmp(&why.sample.sh, &one, sizeof(one)), 0) << k;
    }
  }
}

TEST(WorldVisibility, PortableAndAvx2LookupsAgree) {
  // Random planes through every cell of a rotated grid: every corner test runs.
  ProbeWorld world;
  world.global_probe = constant_probe(2.0f);
  Rng rng(21);
  ProbeVolume v = make_probe_volume({{0, 1, 0}, rng.rotation(), {3, 2, 4}}, {4, 3, 5}, {0.5f, 0.5f, 0.5f});
  for (auto& p : v.probes) p = test::affine_probe(rng.vec(-1, 1), rng.uniform(0, 3));
  test::add_random_walls(v, rng, 4, -0.2f, 0.6f);
  world.volumes.push_back(std::move(v));
  const WorldLookup portable(world, {}, KernelChoice::portable), fast(world, {}, KernelChoice::automatic);
  std::vector<Vec3> points;
  for (int k = 0; k < 2000; ++k) points.push_back(at_local(world, rng.vec(-3.2f, 3.2f)));
  std::vector<RadianceSh> batch(points.size());
  fast.sample_batch(points, batch);
  for (std::size_t k = 0; k < points.size(); ++k) {
    // The AVX2 kernels sum in another order (world_lookup_simd_test's tolerance); one lookup's
    // point and batch paths give the same bits.
    const RadianceSh a = portable.sample_sh(points[k]), b = fast.sample_sh(points[k]);
    ASSERT_LT(test::max_abs_diff(a, b), 2e-6f * std::max(1.0f, test::max_abs(b))) << k;
    ASSERT_EQ(std::memcmp(&b, &batch[k], sizeof(b)), 0) << k;
  }
}

TEST(WorldVisibility, WrongLengthsAreRefused) {
  ProbeWorld world = wall_world(1.0f, 1.0f, true);
  world.volumes[0].visibility.pop_back();
  const Status st = validate_world(world);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().element, "volumes[0].visibility") << st.error().to_string();
}

}  // namespace
}  // namespace probekit
