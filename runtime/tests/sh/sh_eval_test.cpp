// Basis and evaluation: known values, the white furnace, the unit directional light's L2
// irradiance, batched == scalar on both the SIMD and the portable path.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/eval.h"
#include "sh/sh_test_util.h"

namespace probekit {
namespace {

TEST(ShBasis, MatchesTheConventionTable) {
  const Vec3 d = normalize(Vec3{1.0f, -2.0f, 3.0f});
  const Sh9 y = sh_basis(d);
  const double x = d.x, yy = d.y, z = d.z;
  const double expected[9] = {0.28209479177387814,
                              -0.48860251190291992 * yy,
                              0.48860251190291992 * z,
                              -0.48860251190291992 * x,
                              1.0925484305920792 * x * yy,
                              -1.0925484305920792 * yy * z,
                              0.31539156525252005 * (3 * z * z - 1),
                              -1.0925484305920792 * x * z,
                              0.54627421529603959 * (x * x - yy * yy)};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(y[i], expected[i], 2e-7) << i;
  const auto yd = sh_basis_double(x, yy, z);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(yd[static_cast<std::size_t>(i)], expected[i], 1e-15) << i;
}

TEST(ShBasis, AxisValues) {
  // +Y: only Y0, Y1 = -0.4886, Y6 = -Y20, Y8 = -Y22 are non-zero.
  const Sh9 y = sh_basis({0, 1, 0});
  EXPECT_FLOAT_EQ(y[1], -0.48860251f);
  EXPECT_FLOAT_EQ(y[6], -0.31539157f);
  EXPECT_FLOAT_EQ(y[8], -0.54627422f);
  EXPECT_EQ(y[2], 0.0f);
  EXPECT_EQ(y[3], 0.0f);
  const Sh9 z = sh_basis({0, 0, 1});
  EXPECT_FLOAT_EQ(z[2], 0.48860251f);
  EXPECT_FLOAT_EQ(z[6], 2.0f * 0.31539157f);
}

TEST(ShEval, WhiteFurnaceGivesPi) {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) sh.at(c, 0) = 3.5449077018110318f;  // L = 1: c0 = 2 sqrt(pi)
  std::mt19937 rng(1);
  for (int k = 0; k < 100; ++k) {
    const Vec3 n = sh_test::random_direction(rng);
    const Vec3 e = eval_irradiance(sh, n);
    EXPECT_NEAR(e.x, kPi, 2e-6f);
    EXPECT_NEAR(eval_radiance(sh, n).y, 1.0f, 1e-6f);
  }
}

TEST(ShEval, UnitDirectionalLightL2Irradiance) {
  std::mt19937 rng(2);
  for (int k = 0; k < 200; ++k) {
    const Vec3 d = sh_test::random_direction(rng);
    RadianceSh sh;
    for (int c = 0; c < 3; ++c) sh.ch[static_cast<std::size_t>(c)] = sh_basis(d);
    const IrradianceSh irr = convolve_cosine(sh);
    EXPECT_NEAR(eval_irradiance(irr, d).x, 1.0625f, 2e-6f);
    EXPECT_NEAR(eval_irradiance(irr, -d).y, 0.0625f, 2e-6f);
    const Vec3 t = normalize(cross(d, std::fabs(d.y) < 0.9f ? Vec3{0, 1, 0} : Vec3{1, 0, 0}));
    EXPECT_NEAR(eval_irradiance(irr, t).z, 0.09375f, 2e-6f);
    for (double a : {0.3, 1.0, 2.0, 2.7}) {
      const Vec3 n = normalize(d * static_cast<float>(std::cos(a)) + t * static_cast<float>(std::sin(a)));
      const double ca = std::cos(a);
      const double closed = 0.25 + 0.5 * ca + (5.0 / 16.0) * (3 * ca * ca - 1) / 2;
      EXPECT_NEAR(eval_irradiance(irr, n).x, closed, 3e-6);
    }
  }
}

TEST(ShEval, ConvolveCosineFactors) {
  RadianceSh sh;
  for (int i = 0; i < 9; ++i) sh.at(1, i) = 1.0f;
  const IrradianceSh irr = convolve_cosine(sh);
  EXPECT_FLOAT_EQ(irr.at(1, 0), kPi);
  for (int i = 1; i < 4; ++i) EXPECT_FLOAT_EQ(irr.at(1, i), 2.0f * kPi / 3.0f);
  for (int i = 4; i < 9; ++i) EXPECT_FLOAT_EQ(irr.at(1, i), kPi / 4.0f);
  EXPECT_EQ(irr.at(0, 4), 0.0f);
}

TEST(ShEval, BatchedEqualsScalarOnBothPaths) {
  std::mt19937 rng(5);
  const IrradianceSh irr = convolve_cosine(sh_test::random_environment(rng));
  const RadianceSh rad = sh_test::random_environment(rng);
  for (std::size_t count : {0u, 1u, 7u, 8u, 9u, 31u, 1000u}) {
    std::vector<Vec3> normals(count);
    for (auto& n : normals) n = sh_test::random_direction(rng);
    std::vector<float> nx(count), ny(count), nz(count);
    for (std::size_t k = 0; k < count; ++k) {
      nx[k] = normals[k].x;
      ny[k] = normals[k].y;
      nz[k] = normals[k].z;
    }
    std::vector<Vec3> simd_out;
    sh_test::with_and_without_simd([&](KernelChoice kernels) {
      std::vector<Vec3> out(count), rad_out(count);
      std::vector<float> r(count), g(count), b(count), basis(9 * (count + 3));
      eval_irradiance_batch(irr, normals, out, kernels);
      eval_radiance_batch(rad, normals, rad_out, kernels);
      eval_irradiance_batch_soa(irr, nx.data(), ny.data(), nz.data(), count, r.data(), g.data(), b.data(), kernels);
      sh_basis_batch_soa(nx.data(), ny.data(), nz.data(), count, basis.data(), count + 3, kernels);
      for (std::size_t k = 0; k < count; ++k) {
        const Vec3 e = eval_irradiance(irr, normals[k]);
        const Vec3 l = eval_radiance(rad, normals[k]);
        const float tol = 2e-6f * (1.0f + std::fabs(irr.at(0, 0)) + std::fabs(rad.at(0, 0)));
        ASSERT_NEAR(out[k].x, e.x, tol) << "k " << k;
        ASSERT_NEAR(out[k].y, e.y, tol);
        ASSERT_NEAR(out[k].z, e.z, tol);
        ASSERT_NEAR(r[k], e.x, tol);
        ASSERT_NEAR(g[k], e.y, tol);
        ASSERT_NEAR(b[k], e.z, tol);
        ASSERT_NEAR(rad_out[k].x, l.x, tol);
        ASSERT_NEAR(rad_out[k].z, l.z, tol);
        const Sh9 y = sh_basis(normals[k]);
        for (int i = 0; i < 9; ++i) ASSERT_NEAR(basis[static_cast<std::size_t>(i) * (count + 3) + k], y[i], 1e-6f);
      }
      std::vector<Sh9> sb(count);
      sh_basis_batch(normals, sb);
      for (std::size_t k = 0; k < count; ++k) ASSERT_EQ(sb[k], sh_basis(normals[k]));
      if (kernels == KernelChoice::automatic) {
        simd_out = out;
      } else {
        for (std::size_t k = 0; k < count; ++k) ASSERT_NEAR(simd_out[k].x, out[k].x, 1e-5f);
      }
    });
  }
}

}  // namespace
}  // namespace probekit
