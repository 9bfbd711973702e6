// Counter-based random numbers and the sampling helpers.
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "probekit/bake/rng.h"
#include "probekit/bake/sampling.h"
#include "probekit/runtime/sh/cubemap.h"

namespace probekit::bake {
namespace {

TEST(Rng, IsAPureFunctionOfKeyAndCounter) {
  Rng a(hash_key({1, 2, 3}));
  Rng b(hash_key({1, 2, 3}));
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next_u64(), b.next_u64());
  // Order and value of the key parts matter.
  EXPECT_NE(hash_key({1, 2, 3}), hash_key({3, 2, 1}));
  EXPECT_NE(hash_key({1, 2, 3}), hash_key({1, 2, 4}));
  EXPECT_NE(hash_key({0}), hash_key({0, 0}));
}

TEST(Rng, FloatsAreUniformInTheUnitInterval) {
  Rng r(hash_key({42}));
  constexpr int kN = 200000;
  double sum = 0.0, sum2 = 0.0;
  int bins[10] = {};
  for (int i = 0; i < kN; ++i) {
    const float u = r.next_float();
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    sum += u;
    sum2 += static_cast<double>(u) * u;
    ++bins[static_cast<int>(u * 10.0f)];
  }
  // Mean 1/2 and variance 1/12; standard errors 6.5e-4 and 1.9e-4: 5 sigma bounds.
  EXPECT_NEAR(sum / kN, 0.5, 0.0033);
  EXPECT_NEAR(sum2 / kN - (sum / kN) * (sum / kN), 1.0 / 12.0, 0.001);
  // Each decile holds 20000 +- 134 (binomial sigma): 5 sigma.
  for (const int b : bins) EXPECT_NEAR(b, kN / 10, 670);
}

TEST(Rng, NextBelowCoversTheRange) {
  Rng r(hash_key({9}));
  std::set<std::uint32_t> seen;
  for (int i = 0; i < 1000; ++i) {
    const std::uint32_t v = r.next_below(7);
    ASSERT_LT(v, 7u);
    seen.insert(v);
  }
  EXPECT_EQ(seen.size(), 7u);
}

TEST(Sampling, FrameIsOrthonormalAndRightHanded) {
  for (const Vec3 n : {Vec3{0, 0, 1}, Vec3{0, 0, -1}, Vec3{1, 0, 0}, normalize(Vec3{0.3f, -0.5f, 0.8f}),
                       normalize(Vec3{-1e-4f, 1e-4f, -1.0f})}) {
    const Frame f = frame_from_normal(n);
    EXPECT_NEAR(length(f.t), 1.0f, 1e-5f);
    EXPECT_NEAR(length(f.b), 1.0f, 1e-5f);
    EXPECT_NEAR(dot(f.t, f.b), 0.0f, 1e-5f);
    EXPECT_NEAR(dot(f.t, n), 0.0f, 1e-5f);
    EXPECT_NEAR(dot(f.b, n), 0.0f, 1e-5f);
    const Vec3 c = cross(f.t, f.b);
    EXPECT_NEAR(dot(c, n), 1.0f, 1e-5f);
  }
}

TEST(Sampling, CosineHemisphereHasTheCosineMoments) {
  Rng r(hash_key({5}));
  constexpr int kN = 100000;
  double mean_z = 0.0, mean_z2 = 0.0, mean_x = 0.0;
  for (int i = 0; i < kN; ++i) {
    const Vec3 d = sample_cosine_hemisphere(r.next_float(), r.next_float());
    ASSERT_NEAR(length(d), 1.0f, 1e-5f);
    ASSERT_GE(d.z, 0.0f);
    mean_z += d.z;
    mean_z2 += static_cast<double>(d.z) * d.z;
    mean_x += d.x;
  }
  // Under pdf cos/pi: E[z] = 2/3, E[z^2] = 1/2, E[x] = 0 (sigmas about 7.5e-4, 8e-4, 1.6e-3).
  EXPECT_NEAR(mean_z / kN, 2.0 / 3.0, 0.004);
  EXPECT_NEAR(mean_z2 / kN, 0.5, 0.004);
  EXPECT_NEAR(mean_x / kN, 0.0, 0.008);
}

TEST(Sampling, TrianglePointsAreUniform) {
  Rng r(hash_key({6}));
  constexpr int kN = 100000;
  double b1 = 0.0, b2 = 0.0;
  for (int i = 0; i < kN; ++i) {
    const Barycentric b = sample_uniform_triangle(r.next_float(), r.next_float());
    ASSERT_GE(b.b1, 0.0f);
    ASSERT_GE(b.b2, 0.0f);
    ASSERT_LE(b.b1 + b.b2, 1.0f + 1e-6f);
    b1 += b.b1;
    b2 += b.b2;
  }
  // The centroid: each barycentric averages 1/3 (sigma 7.5e-4).
  EXPECT_NEAR(b1 / kN, 1.0 / 3.0, 0.004);
  EXPECT_NEAR(b2 / kN, 1.0 / 3.0, 0.004);
}

TEST(Sampling, SphericalRectangleIsUniformInSolidAngle) {
  // Cube-map texels seen from the cube's centre: a large one at a face corner, a small one.
  for (const int n : {4, 64}) {
    const int x = n - 1, y = 0;  // the corner texel, where the plane-to-sphere map is most uneven
    const double u0 = 2.0 * x / n - 1.0, u1 = 2.0 * (x + 1) / n - 1.0;
    const double v0 = 2.0 * y / n - 1.0, v1 = 2.0 * (y + 1) / n - 1.0;
    const SphericalRectangle rect(u0, u1, v0, v1, 1.0);
    EXPECT_NEAR(rect.solid_angle() / cube_texel_solid_angle(x, y, n), 1.0, 1e-9);
    // Split the texel into 2 x 2 quarters: each receives samples in proportion to its own
    // solid angle (the exact corner formula), not its area.
    const double um = 0.5 * (u0 + u1), vm = 0.5 * (v0 + v1);
    const auto patch = [](double a0, double a1, double b0, double b1) {
      return SphericalRectangle(a0, a1, b0, b1, 1.0).solid_angle();
    };
    const double quarter[4] = {patch(u0, um, v0, vm), patch(um, u1, v0, vm), patch(u0, um, vm, v1),
                               patch(um, u1, vm, v1)};
    Rng r(hash_key({static_cast<std::uint64_t>(n)}));
    constexpr int kN = 40000;
    int counts[4] = {};
    for (int i = 0; i < kN; ++i) {
      double px = 0.0, py = 0.0;
      rect.sample(r.next_float(), r.next_float(), px, py);
      ASSERT_GE(px, u0);
      ASSERT_LE(px, u1);
      ASSERT_GE(py, v0);
      ASSERT_LE(py, v1);
      ++counts[(px < um ? 0 : 1) + (py < vm ? 0 : 2)];
    }
    for (int q = 0; q < 4; ++q) {
      const double expected = kN * quarter[q] / rect.solid_angle();
      // Binomial sigma below 87 at 40000 draws: 5 sigma.
      EXPECT_NEAR(counts[q], expected, 435.0) << "n " << n << " quarter " << q;
    }
  }
  // The quarters of the big corner texel differ enough for the test to see area sampling.
  const SphericalRectangle a(0.5, 0.75, -1.0, -0.75, 1.0), b(0.75, 1.0, -1.0, -0.75, 1.0);
  EXPECT_GT(a.solid_angle() / b.solid_angle(), 1.1);
}

TEST(Sampling, PowerHeuristicWeightsSumToOne) {
  EXPECT_FLOAT_EQ(power_heuristic(1.0f, 1.0f), 0.5f);
  EXPECT_FLOAT_EQ(power_heuristic(2.0f, 1.0f) + power_heuristic(1.0f, 2.0f), 1.0f);
  EXPECT_FLOAT_EQ(power_heuristic(3.0f, 0.0f), 1.0f);
  EXPECT_FLOAT_EQ(power_heuristic(0.0f, 0.0f), 0.0f);
}

TEST(Sampling, OffsetOriginLeavesTheSurfaceOnTheNormalSide) {
  for (const Vec3 p : {Vec3{0, 0, 0}, Vec3{1000.0f, -2000.0f, 3.0f}, Vec3{-0.01f, 0.02f, 5e5f}}) {
    for (const Vec3 n : {Vec3{0, 1, 0}, Vec3{0, 0, -1}, normalize(Vec3{1, 1, 1})}) {
      const Vec3 o = offset_ray_origin(p, n);
      EXPECT_GT(dot(o - p, n), 0.0f) << p.x << " " << n.x;
      // A few ULPs, never a visible distance (1e-4 of the coordinate or 1e-4 m near zero).
      EXPECT_LT(length(o - p), 1e-4f * std::max(1.0f, length(p)));
    }
  }
}

}  // namespace
}  // namespace probekit::bake
