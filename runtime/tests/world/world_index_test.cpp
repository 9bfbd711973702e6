// The volume index: the box/cell overlap test, completeness and order of candidate lists,
// cost that does not grow with the number of volumes, determinism and limits.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/world/index.h"
#include "probekit/runtime/world/lookup.h"
#include "world/world_test_util.h"

namespace probekit {
namespace {

using test::Rng;

bool inside(const OrientedBox& b, const Vec3& p) {
  const Vec3 l = world_to_local(b, p);
  return std::fabs(l.x) < b.half_extents.x && std::fabs(l.y) < b.half_extents.y && std::fabs(l.z) < b.half_extents.z;
}

TEST(WorldIndex, BoxAabbOverlapAgreesWithPointSampling) {
  Rng rng(1);
  int overlapping = 0, separate = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const OrientedBox b{rng.vec(-3, 3), rng.rotation(), rng.vec(0.1f, 2)};
    const Vec3 c = rng.vec(-3, 3), e = rng.vec(0.1f, 2);
    const Aabb a{c - e, c + e};
    const bool sat = box_overlaps_aabb(b, a);
    // Points of the box found inside the AABB prove an overlap; the test must then say so.
    bool seen = false;
    for (int k = 0; k < 400 && !seen; ++k) {
      const Vec3 l{rng.uniform(-1, 1) * b.half_extents.x, rng.uniform(-1, 1) * b.half_extents.y,
                   rng.uniform(-1, 1) * b.half_extents.z};
      seen = a.contains(local_to_world(b, l));
    }
    if (seen) {
      EXPECT_TRUE(sat) << trial;
    }
    overlapping += seen ? 1 : 0;
    // Separation along a world axis or a box axis must be reported as such.
    const Aabb bb = world_aabb(b);
    const bool aabb_apart = bb.max.x < a.min.x || bb.min.x > a.max.x || bb.max.y < a.min.y || bb.min.y > a.max.y ||
                            bb.max.z < a.min.z || bb.min.z > a.max.z;
    if (aabb_apart) {
      EXPECT_FALSE(sat) << trial;
    }
    separate += (!sat) ? 1 : 0;
  }
  EXPECT_GT(overlapping, 300);
  EXPECT_GT(separate, 300);
  // A thin box rotated 45 degrees: its AABB covers the corner cell, the box does not.
  const OrientedBox diag{{0, 0, 0}, quat_from_axis_angle({0, 1, 0}, kPi / 4), {10, 1, 0.5f}};
  EXPECT_FALSE(box_overlaps_aabb(diag, Aabb{{4, -1, 4}, {6, 1, 6}}));
  EXPECT_TRUE(box_overlaps_aabb(diag, Aabb{{4, -1, -6}, {6, 1, -4}}));
}

TEST(WorldIndex, CandidatesHoldEveryContainingVolumeInLookupOrder) {
  Rng rng(2);
  std::vector<OrientedBox> boxes;
  std::vector<std::int32_t> prio;
  for (int k = 0; k < 200; ++k) {
    boxes.push_back({rng.vec(-50, 50), rng.rotation(), rng.vec(0.3f, 8)});
    prio.push_back(static_cast<std::int32_t>(rng.next() % 5) - 2);
  }
  for (const float cell : {0.0f, 0.5f, 4.0f, 100.0f}) {
    const VolumeIndex index = VolumeIndex::build(boxes, prio, {cell, std::size_t{1} << 20});
    for (int k = 0; k < 5000; ++k) {
      const Vec3 p = rng.vec(-60, 60);
      const auto c = index.candidates(p);
      for (std::size_t i = 1; i < c.size(); ++i) {
        ASSERT_TRUE(prio[c[i - 1]] > prio[c[i]] || (prio[c[i - 1]] == prio[c[i]] && c[i - 1] < c[i]));
      }
      for (std::uint32_t v = 0; v < boxes.size(); ++v) {
        if (inside(boxes[v], p)) {
          ASSERT_NE(std::find(c.begin(), c.end(), v), c.end()) << "volume " << v << " cell " << cell;
        }
      }
    }
  }
}

TEST(WorldIndex, EmptyAndOutsideQueriesReturnNothing) {
  const VolumeIndex empty;
  EXPECT_TRUE(empty.candidates({0, 0, 0}).empty());
  const std::vector<OrientedBox> boxes = {{{0, 0, 0}, Quat{}, {1, 1, 1}}};
  const std::vector<std::int32_t> prio = {0};
  const VolumeIndex index = VolumeIndex::build(boxes, prio);
  EXPECT_EQ(index.candidates({0, 0, 0}).size(), 1u);
  EXPECT_TRUE(index.candidates({5, 0, 0}).empty());
  EXPECT_TRUE(index.candidates({std::nanf(""), 0, 0}).empty());
  EXPECT_TRUE(index.candidates({0, -INFINITY, 0}).empty());
  EXPECT_TRUE(index.candidates({1e30f, 1e30f, 1e30f}).empty());
}

// Volumes along a closed track `length` metres long: boxes aligned with the tangent, each
// overlapping the next by its fade width (4 m), 24 m wide and 12 m tall.
std::vector<OrientedBox> track_boxes(int count, float length) {
  const int n = 8192;
  std::vector<Vec3> pts;
  for (int k = 0; k <= n; ++k) {
    const float t = 2 * kPi * static_cast<float>(k) / n;
    pts.push_back(
        {std::cos(t) + 0.3f * std::cos(3 * t), 0.01f * std::sin(5 * t), std::sin(t) + 0.25f * std::sin(2 * t)});
  }
  std::vector<float> arc(pts.size(), 0.0f);
  for (std::size_t k = 1; k < pts.size(); ++k) arc[k] = arc[k - 1] + probekit::length(pts[k] - pts[k - 1]);
  const float scale = length / arc.back();
  auto at = [&](float s) {  // point at arc length s (in metres)
    const float u = s / scale;
    const auto it = std::lower_bound(arc.begin(), arc.end(), u);
    const auto k = static_cast<std::size_t>(std::max<std::ptrdiff_t>(1, it - arc.begin()));
    const float f = (u - arc[k - 1]) / std::max(1e-9f, arc[k] - arc[k - 1]);
    return (pts[k - 1] + (pts[k] - pts[k - 1]) * f) * scale;
  };
  std::vector<OrientedBox> out;
  const float seg = length / static_cast<float>(count);
  for (int k = 0; k < count; ++k) {
    const Vec3 a = at(seg * static_cast<float>(k)), b = at(std::min(length, seg * static_cast<float>(k + 1)));
    const Vec3 t = normalize(b - a);
    out.push_back({(a + b) * 0.5f,
                   quat_from_axis_angle({0, 1, 0}, std::atan2(-t.z, t.x)),
                   {0.5f * probekit::length(b - a) + 2.0f, 6.0f, 12.0f}});
  }
  return out;
}

TEST(WorldIndex, CostDoesNotGrowWithTheNumberOfVolumes) {
  // Tracks of 50, 500 and 2000 volumes of the same size (16 m long): 0.8, 8 and 32 km. The
  // candidate lists depend on how volumes overlap locally, not on how many the world holds.
  std::vector<double> mean;
  for (const int count : {50, 500, 2000}) {
    const std::vector<OrientedBox> boxes = track_boxes(count, 16.0f * static_cast<float>(count));
    const std::vector<std::int32_t> prio(boxes.size(), 0);
    const VolumeIndex index = VolumeIndex::build(boxes, prio);
    double total = 0;
    std::size_t worst = 0;
    test::Rng rng(static_cast<std::uint64_t>(count));
    for (int k = 0; k < 4000; ++k) {
      const auto& b = boxes[rng.next() % boxes.size()];
      const Vec3 p = local_to_world(b, {rng.uniform(-8, 8), rng.uniform(-5, 5), rng.uniform(-11, 11)});
      const auto c = index.candidates(p);
      total += static_cast<double>(c.size());
      worst = std::max(worst, c.size());
      ASSERT_FALSE(c.empty());
    }
    mean.push_back(total / 4000);
    EXPECT_LE(worst, 12u) << count << " volumes";
  }
  EXPECT_LT(mean[1], 1.5 * mean[0]);
  EXPECT_LT(mean[2], 1.5 * mean[0]);
}

TEST(WorldIndex, BuildIsDeterministicAndRespectsTheCellCap) {
  Rng rng(3);
  std::vector<OrientedBox> boxes;
  std::vector<std::int32_t> prio;
  for (int k = 0; k < 300; ++k) {
    boxes.push_back({rng.vec(-500, 500), rng.rotation(), rng.vec(0.01f, 30)});
    prio.push_back(static_cast<std::int32_t>(rng.next() % 3));
  }
  const VolumeIndex a = VolumeIndex::build(boxes, prio);
  const VolumeIndex b = VolumeIndex::build(boxes, prio);
  EXPECT_EQ(a.cell_counts(), b.cell_counts());
  EXPECT_EQ(a.cell_size(), b.cell_size());
  for (int k = 0; k < 5000; ++k) {
    const Vec3 p = rng.vec(-520, 520);
    const auto ca = a.candidates(p), cb = b.candidates(p);
    ASSERT_TRUE(std::equal(ca.begin(), ca.end(), cb.begin(), cb.end()));
  }
  const VolumeIndex capped = VolumeIndex::build(boxes, prio, {0.001f, 1000});
  EXPECT_LE(capped.cell_count(), 1000u);
  EXPECT_GE(capped.cell_count(), 1u);
  // A capped index still finds every containing volume.
  for (int k = 0; k < 5000; ++k) {
    const Vec3 p = rng.vec(-520, 520);
    const auto c = capped.candidates(p);
    for (std::uint32_t v = 0; v < boxes.size(); ++v) {
      if (inside(boxes[v], p)) {
        ASSERT_NE(std::find(c.begin(), c.end(), v), c.end());
      }
    }
  }
}

TEST(WorldIndex, HeavyOverlapGrowsCellsInsteadOfMemory) {
  // 300 identical world-sized boxes with tiny cells would list every box in every cell.
  std::vector<OrientedBox> boxes(300, OrientedBox{{0, 0, 0}, Quat{}, {1000, 1000, 1000}});
  std::vector<std::int32_t> prio(boxes.size(), 0);
  const VolumeIndex index = VolumeIndex::build(boxes, prio, {1.0f, std::size_t{1} << 20});
  EXPECT_LE(index.memory_bytes(), std::size_t{12} << 20);
  EXPECT_EQ(index.candidates({1, 2, 3}).size(), 300u);
}

}  // namespace
}  // namespace probekit
