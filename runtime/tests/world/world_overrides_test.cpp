// Lighting overrides: the exact rectangle projection against brute-force quadrature, the sphere
// light's limits, and area lights through the world lookup.
#include <array>
#include <cmath>

#include <gtest/gtest.h>

#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/lights.h"
#include "probekit/runtime/world/lookup.h"
#include "probekit/runtime/world/overrides.h"
#include "world/world_test_util.h"

namespace probekit {
namespace {

using test::max_abs;
using test::max_abs_diff;

// int L Y_i dw over the rectangle by the midpoint rule on an n x n grid of patches (each patch
// subtends about area * cos / d^2).
RadianceSh rect_quadrature(const RectLightOverride& r, const Vec3& p, int n) {
  std::array<double, 9> acc{};
  const Vec3 normal = normalize(cross(r.half_u, r.half_v));
  const double patch_area =
      4.0 * static_cast<double>(length(r.half_u)) * static_cast<double>(length(r.half_v)) / (n * n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      const float su = -1.0f + (2.0f * static_cast<float>(a) + 1.0f) / static_cast<float>(n);
      const float sv = -1.0f + (2.0f * static_cast<float>(b) + 1.0f) / static_cast<float>(n);
      const Vec3 q = r.centre + r.half_u * su + r.half_v * sv;
      const Vec3 d = q - p;
      const double dist = static_cast<double>(length(d));
      const Vec3 w = d * (1.0f / static_cast<float>(dist));
      const double cos_light = -static_cast<double>(dot(w, normal));  // > 0: p sees the front
      if (!(cos_light > 0) && !r.two_sided) continue;
      const double omega = patch_area * std::fabs(cos_light) / (dist * dist);
      const auto y = sh_basis_double(w.x, w.y, w.z);
      for (std::size_t i = 0; i < 9; ++i) acc[i] += omega * y[i];
    }
  }
  RadianceSh out;
  for (int i = 0; i < 9; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    out.ch[0][i] = static_cast<float>(acc[iu] * r.radiance.x);
    out.ch[1][i] = static_cast<float>(acc[iu] * r.radiance.y);
    out.ch[2][i] = static_cast<float>(acc[iu] * r.radiance.z);
  }
  return out;
}

TEST(WorldOverrides, RectangleProjectionMatchesQuadrature) {
  test::Rng rng(1);
  for (int trial = 0; trial < 30; ++trial) {
    const Vec3 u = normalize(rng.vec(-1, 1));
    Vec3 v = normalize(cross(u, normalize(rng.vec(-1, 1))));
    RectLightOverride r;
    r.centre = rng.vec(-2, 2);
    r.half_u = u * rng.uniform(0.2f, 1.5f);
    r.half_v = v * rng.uniform(0.2f, 1.5f);
    r.radiance = {1.0f, 0.5f, 2.0f};
    r.two_sided = trial % 3 == 0;
    // A point in front of the light, 0.5 to 4 m away, possibly far off its axis.
    const Vec3 normal = normalize(cross(r.half_u, r.half_v));
    Vec3 p = r.centre + normal * rng.uniform(0.5f, 4.0f) + rng.vec(-2, 2);
    if (dot(p - r.centre, normal) < 0.2f) p = p + normal * (0.2f - dot(p - r.centre, normal));
    if (trial % 3 == 0 && trial % 2 == 0) p = r.centre - (p - r.centre);  // behind a two-sided light
    const RadianceSh exact = rect_light_sh(r, p);
    const RadianceSh quad = rect_quadrature(r, p, 400);
    EXPECT_LT(max_abs_diff(exact, quad), 2e-4f * std::max(1.0f, max_abs(quad))) << "trial " << trial;
    EXPECT_GT(max_abs(exact), 1e-4f);
  }
}

TEST(WorldOverrides, RectangleLimits) {
  RectLightOverride r;
  r.centre = {0, 3, 0};
  r.half_u = {1, 0, 0};  // normal = half_u x half_v = -y: faces down
  r.half_v = {0, 0, 1};
  r.radiance = {2, 2, 2};
  // Behind a one-sided light, and exactly on its plane: nothing.
  EXPECT_EQ(max_abs(rect_light_sh(r, {0, 4, 0})), 0.0f);
  EXPECT_EQ(max_abs(rect_light_sh(r, {5, 3, 0})), 0.0f);
  // Very close under a (relatively) huge panel: the whole upper hemisphere.
  RectLightOverride big = r;
  big.half_u = {1e4f, 0, 0};
  big.half_v = {0, 0, 1e4f};
  const RadianceSh hemi = sh_hemisphere_light({0, 1, 0}, {2, 2, 2}, {0, 0, 0});
  EXPECT_LT(max_abs_diff(rect_light_sh(big, {0.1f, 2.5f, -0.2f}), hemi), 1e-3f * max_abs(hemi));
  // Two-sided: the mirror point sees the mirrored light.
  RectLightOverride two = r;
  two.two_sided = true;
  const RadianceSh below = rect_light_sh(two, {0.3f, 1.0f, 0.2f});
  const RadianceSh above = rect_light_sh(two, {0.3f, 5.0f, 0.2f});
  EXPECT_NEAR(below.at(0, 0), above.at(0, 0), 1e-5f);
  EXPECT_NEAR(below.at(0, 1), -above.at(0, 1), 1e-5f);  // Y1 ~ -y flips
}

TEST(WorldOverrides, SphereLightLimits) {
  const SphereLightOverride s{{0, 0, 10}, 0.5f, {3, 2, 1}};
  // Far away it is the directional light of the same irradiance pi L sin^2 a.
  const Vec3 p{0, 0, -990};
  const float sin_a = 0.5f / 1000.0f;
  const Vec3 e = s.radiance * (kPi * sin_a * sin_a);
  const RadianceSh dir = sh_directional_light({0, 0, 1}, e);
  EXPECT_LT(max_abs_diff(sphere_light_sh(s, p), dir), 1e-3f * max_abs(dir));
  // Continuous across the surface (the cap widens to a hemisphere as the point reaches it).
  const SphereLightOverride o{{0, 0, 0}, 0.5f, {3, 2, 1}};
  const RadianceSh out = sphere_light_sh(o, {0, 0, -0.500001f});
  const RadianceSh in = sphere_light_sh(o, {0, 0, -0.499999f});
  EXPECT_LT(max_abs_diff(out, in), 1e-2f * max_abs(out));
  EXPECT_LT(max_abs_diff(in, sh_hemisphere_light({0, 0, 1}, o.radiance, {0, 0, 0})), 1e-4f * max_abs(in));
}

TEST(WorldOverrides, AreaLightsAreAddedInsideTheirVolumeOnly) {
  ProbeWorld w;
  w.global_probe = test::constant_probe(0.1f);
  ProbeVolume v =
      make_probe_volume(test::axis_box({0, 0, 0}, {5, 5, 5}), {2, 2, 2}, {1, 1, 1}, test::constant_probe(1));
  v.overrides.spheres.push_back({{0, 8, 0}, 1.0f, {4, 4, 4}});
  RectLightOverride r;
  r.centre = {7, 0, 0};
  r.half_u = {0, 1, 0};
  r.half_v = {0, 0, 1};  // normal +x: faces away from the volume
  r.radiance = {1, 1, 1};
  r.two_sided = true;
  v.overrides.rectangles.push_back(r);
  w.volumes.push_back(v);
  ASSERT_TRUE(validate_world(w).ok());
  const WorldLookup lk(w);
  const Vec3 p{1, 2, -1};
  const RadianceSh lights = sphere_light_sh(v.overrides.spheres[0], p) + rect_light_sh(r, p);
  EXPECT_GT(max_abs(lights), 0.05f);
  EXPECT_LT(max_abs_diff(lk.sample(p).sh, test::constant_probe(1) + lights), 1e-5f);
  // Outside the volume the lights do not reach.
  EXPECT_EQ(lk.sample({0, 6, 0}).sh, w.global_probe);
  // In the fade region they are weighted by the fade.
  const Vec3 q{4.5f, 0, 0};
  const float f = fade_curve(0.5f);
  const RadianceSh expect =
      (test::constant_probe(1) + sphere_light_sh(v.overrides.spheres[0], q) + rect_light_sh(r, q)) * f +
      w.global_probe * (1 - f);
  EXPECT_LT(max_abs_diff(lk.sample(q).sh, expect), 1e-5f);
}

}  // namespace
}  // namespace probekit
