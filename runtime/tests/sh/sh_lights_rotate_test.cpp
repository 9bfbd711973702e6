// Analytic lights, rotation, windowing and deringing.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/lights.h"
#include "probekit/runtime/sh/rotate.h"
#include "probekit/runtime/sh/window.h"
#include "sh/sh_test_util.h"

namespace probekit {
namespace {

Mat3 random_rotation(std::mt19937& rng) {
  std::normal_distribution<float> g(0.0f, 1.0f);
  return to_mat3(normalize(Quat{g(rng), g(rng), g(rng), g(rng)}));
}

float band_energy(const Sh9& s, int band) {
  float e = 0.0f;
  for (int i = 0; i < 9; ++i) {
    if (sh_band(i) == band) e += s[i] * s[i];
  }
  return e;
}

// Numerical projection of a function by a fine lat-long quadrature (Gauss-like in cos theta).
template <class F>
Sh9 project_numerically(F&& f, int rows = 600) {
  std::array<double, 9> c{};
  const int cols = 2 * rows;
  for (int j = 0; j < rows; ++j) {
    const double t0 = kPiD * j / rows, t1 = kPiD * (j + 1) / rows, tm = 0.5 * (t0 + t1);
    const double w = (std::cos(t0) - std::cos(t1)) * 2.0 * kPiD / cols;
    for (int i = 0; i < cols; ++i) {
      const double ph = 2.0 * kPiD * (i + 0.5) / cols;
      const double x = std::sin(tm) * std::cos(ph), y = std::cos(tm), z = std::sin(tm) * std::sin(ph);
      const double v = f(x, y, z);
      const auto b = sh_basis_double(x, y, z);
      for (std::size_t k = 0; k < 9; ++k) c[k] += w * v * b[k];
    }
  }
  Sh9 out;
  for (int k = 0; k < 9; ++k) out[k] = static_cast<float>(c[static_cast<std::size_t>(k)]);
  return out;
}

TEST(ShLights, DirectionalIsTheBasisTimesIrradiance) {
  const Vec3 d = normalize(Vec3{1, -2, 3});
  const RadianceSh sh = sh_directional_light(d, {2.0f, 1.0f, 0.5f});
  const Sh9 y = sh_basis(d);
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(sh.at(0, i), 2.0f * y[i], 1e-6f);
    EXPECT_NEAR(sh.at(2, i), 0.5f * y[i], 1e-6f);
  }
  EXPECT_NEAR(eval_irradiance(sh, d).y, 1.0625f, 1e-6f);
  // Non-unit directions are normalised.
  const RadianceSh far = sh_directional_light(d * 5.0f, {1, 1, 1});
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(far.at(1, i), y[i], 1e-6f);
}

TEST(ShLights, AmbientAndHemisphere) {
  const RadianceSh amb = sh_ambient_light({1.0f, 2.0f, 0.0f});
  EXPECT_NEAR(amb.at(0, 0), 3.5449077f, 1e-6f);
  EXPECT_NEAR(eval_irradiance(amb, normalize(Vec3{1, 1, 0})).y, 2.0f * kPi, 1e-5f);
  // Hemisphere: sky 1 above +Y, ground 0.2 below.
  const RadianceSh hemi = sh_hemisphere_light({0, 1, 0}, {1, 1, 1}, {0.2f, 0.2f, 0.2f});
  const Sh9 ref = project_numerically([](double, double y, double) { return y > 0 ? 1.0 : 0.2; });
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(hemi.at(0, i), ref[i], 2e-5f) << i;
  // Irradiance facing the sky: band 0 gives 0.6 pi, band 1 0.4 pi, band 2 nothing; the exact
  // value is pi as well (the sky fills the facing hemisphere).
  EXPECT_NEAR(eval_irradiance(hemi, {0, 1, 0}).x, kPi, 1e-5f);
  EXPECT_NEAR(eval_irradiance(hemi, {0, -1, 0}).x, 0.2f * kPi, 1e-5f);
  // Tilted up axis: rotating the +Y version gives the same as asking for the tilted axis.
  const Vec3 up = normalize(Vec3{0.3f, 1.0f, -0.2f});
  const RadianceSh tilted = sh_hemisphere_light(up, {1, 1, 1}, {0.2f, 0.2f, 0.2f});
  const Sh9 ref2 =
      project_numerically([&](double x, double y, double z) { return x * up.x + y * up.y + z * up.z > 0 ? 1.0 : 0.2; });
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(tilted.at(1, i), ref2[i], 2e-4f) << i;
}

TEST(ShLights, SphericalLightMatchesNumericalCap) {
  const Vec3 d = normalize(Vec3{-0.4f, 0.7f, 0.5f});
  for (float omega : {0.05f, 0.5f, 2.0f, 6.0f}) {
    const double cos_a = 1.0 - omega / (2.0 * kPiD);
    const RadianceSh sh = sh_spherical_light(d, omega, {3.0f, 3.0f, 3.0f});
    const Sh9 ref = project_numerically(
        [&](double x, double y, double z) { return x * d.x + y * d.y + z * d.z >= cos_a ? 3.0 : 0.0; }, 1200);
    for (int i = 0; i < 9; ++i)
      EXPECT_NEAR(sh.at(0, i), ref[i], 2e-3f * std::max(1.0f, std::fabs(ref[0]))) << omega << " " << i;
    // c0 = L Omega Y00 exactly.
    EXPECT_NEAR(sh.at(1, 0), 3.0f * omega * 0.28209479f, 1e-5f);
  }
}

TEST(ShLights, SmallSphereTendsToDirectional) {
  const Vec3 d = normalize(Vec3{0.2f, -0.9f, 0.3f});
  const RadianceSh dir = sh_directional_light(d, {1, 1, 1});
  const RadianceSh tiny = sh_spherical_light_from_irradiance(d, 1e-5f, {1, 1, 1});
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(tiny.at(0, i), dir.at(0, i), 1e-5f) << i;
  // A sun-sized disc (0.53 degrees): irradiance along d is the directional one's to 1e-4.
  const RadianceSh sun = sh_spherical_light_from_irradiance(d, 6.8e-5f, {1, 1, 1});
  EXPECT_NEAR(eval_irradiance(sun, d).x, 1.0625f, 1e-4f);
  // The irradiance form: radiance * pi sin^2 a is the requested irradiance.
  const float omega = 0.3f;
  const double cos_a = 1.0 - omega / (2.0 * kPiD);
  const float radiance = static_cast<float>(1.0 / (kPiD * (1.0 - cos_a * cos_a)));
  const RadianceSh a = sh_spherical_light_from_irradiance(d, omega, {1, 1, 1});
  const RadianceSh b = sh_spherical_light(d, omega, {radiance, radiance, radiance});
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(a.at(2, i), b.at(2, i), 1e-6f);
  EXPECT_EQ(sh_spherical_light(d, 0.0f, {1, 1, 1}), RadianceSh{});
}

TEST(ShRotate, MovesADirectionalLight) {
  std::mt19937 rng(21);
  for (int k = 0; k < 200; ++k) {
    const Mat3 r = random_rotation(rng);
    const Vec3 d = sh_test::random_direction(rng);
    const RadianceSh rotated = rotate_sh(sh_directional_light(d, {1, 2, 3}), r);
    const RadianceSh expected = sh_directional_light(r * d, {1, 2, 3});
    for (int c = 0; c < 3; ++c) {
      for (int i = 0; i < 9; ++i) ASSERT_NEAR(rotated.at(c, i), expected.at(c, i), 3e-6f * (1 + c)) << k << " " << i;
    }
  }
}

TEST(ShRotate, PreservesBandEnergyAndComposes) {
  std::mt19937 rng(22);
  for (int k = 0; k < 500; ++k) {
    const Mat3 a = random_rotation(rng), b = random_rotation(rng);
    const Sh9 s = sh_test::random_environment(rng).ch[0];
    const Sh9 ra = rotate_sh(s, a);
    for (int band = 0; band < 3; ++band) {
      ASSERT_NEAR(band_energy(ra, band), band_energy(s, band), 2e-6f * (1.0f + band_energy(s, band)));
    }
    const Sh9 composed = rotate_sh(rotate_sh(s, a), b);
    const Sh9 direct = rotate_sh(s, b * a);
    for (int i = 0; i < 9; ++i) ASSERT_NEAR(composed[i], direct[i], 5e-6f * (1.0f + std::fabs(s[0])));
    // Inverse.
    const Sh9 back = rotate_sh(ra, transpose(a));
    for (int i = 0; i < 9; ++i) ASSERT_NEAR(back[i], s[i], 5e-6f * (1.0f + std::fabs(s[0])));
    // The prepared form equals the direct form.
    const ShRotation prepared = ShRotation::from_matrix(a);
    const Sh9 pa = prepared.apply(s);
    for (int i = 0; i < 9; ++i) ASSERT_NEAR(pa[i], ra[i], 3e-6f * (1.0f + std::fabs(s[0])));
  }
  // Identity and a known quarter turn about +Y: x -> -z... check against evaluation.
  const Sh9 s = sh_test::random_environment(rng).ch[1];
  const Sh9 same = rotate_sh(s, Mat3::identity());
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(same[i], s[i], 1e-6f);
  const Mat3 quarter = to_mat3(quat_from_axis_angle({0, 1, 0}, 0.5f * kPi));
  const Sh9 q = rotate_sh(s, quarter);
  for (int k = 0; k < 50; ++k) {
    const Vec3 d = sh_test::random_direction(rng);
    ASSERT_NEAR(eval_sh(q, quarter * d), eval_sh(s, d), 1e-5f);  // f'(R d) = f(d)
  }
}

TEST(ShWindow, HannAndLanczosWeights) {
  const ShWindow h = sh_window_hann();
  EXPECT_FLOAT_EQ(h[0], 1.0f);
  EXPECT_FLOAT_EQ(h[1], 0.75f);
  EXPECT_FLOAT_EQ(h[2], 0.25f);
  const ShWindow l = sh_window_lanczos();
  EXPECT_NEAR(l[1], 0.8269933f, 1e-6f);
  EXPECT_NEAR(l[2], 0.4134967f, 1e-6f);
  const ShWindow l6 = sh_window_lanczos(6.0f);
  EXPECT_NEAR(l6[1], 3.0f / kPi, 1e-6f);  // sinc(pi/6) = 3/pi
  EXPECT_EQ(sh_window_hann(1.0f), (ShWindow{1, 0, 0}));
  std::mt19937 rng(3);
  const RadianceSh sh = sh_test::random_environment(rng);
  const RadianceSh w = apply_window(sh, h);
  EXPECT_EQ(w.at(1, 0), sh.at(1, 0));
  EXPECT_FLOAT_EQ(w.at(1, 2), 0.75f * sh.at(1, 2));
  EXPECT_FLOAT_EQ(w.at(2, 7), 0.25f * sh.at(2, 7));
}

// Dense check of the irradiance minimum: a fine grid of directions.
float sampled_min(const RadianceSh& sh, int channel, const std::vector<Vec3>& dirs) {
  const IrradianceSh irr = convolve_cosine(sh);
  float m = INFINITY;
  for (const Vec3& n : dirs) m = std::min(m, eval_irradiance(irr, n)[channel]);
  return m;
}

std::vector<Vec3> fibonacci_sphere(int count) {
  std::vector<Vec3> d(static_cast<std::size_t>(count));
  const double golden = kPiD * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < count; ++k) {
    const double y = 1.0 - 2.0 * (k + 0.5) / count, r = std::sqrt(1.0 - y * y);
    d[static_cast<std::size_t>(k)] = {static_cast<float>(r * std::cos(golden * k)), static_cast<float>(y),
                                      static_cast<float>(r * std::sin(golden * k))};
  }
  return d;
}

TEST(ShDering, ExtremaAreExact) {
  std::mt19937 rng(31);
  const std::vector<Vec3> dirs = fibonacci_sphere(20000);
  for (int k = 0; k < 100; ++k) {
    RadianceSh sh = sh_test::random_environment(rng, 1 + k % 5);
    sh.at(2, 4) -= 0.5f;  // make some channels indefinite
    const ShIrradianceExtrema e = sh_irradiance_extrema(sh);
    const IrradianceSh irr = convolve_cosine(sh);
    for (int c = 0; c < 3; ++c) {
      const float sampled = sampled_min(sh, c, dirs);
      const float scale = 1e-5f * (std::fabs(e.max[c]) + std::fabs(e.min[c]));
      ASSERT_LE(e.min[c], sampled + scale);                                  // a lower bound ...
      ASSERT_GE(e.min[c], sampled - 2e-3f * (e.max[c] - e.min[c]) - scale);  // ... and tight
      ASSERT_NEAR(eval_irradiance(irr, e.argmin[c])[c], e.min[c], 1e-4f * (e.max[c] - e.min[c]) + scale);
      ASSERT_NEAR(eval_irradiance(irr, e.argmax[c])[c], e.max[c], 1e-4f * (e.max[c] - e.min[c]) + scale);
      ASSERT_NEAR(length(e.argmin[c]), 1.0f, 1e-5f);
    }
  }
  // A single unit directional light: min -0.0396 at cos a = -8/15, max 1.0625 along d.
  const Vec3 d = normalize(Vec3{1, 2, 3});
  const ShIrradianceExtrema e = sh_irradiance_extrema(sh_directional_light(d, {1, 1, 1}));
  const double c = -8.0 / 15.0;
  EXPECT_NEAR(e.min.x, 0.25 + 0.5 * c + 5.0 / 32.0 * (3 * c * c - 1), 1e-6);
  EXPECT_NEAR(e.max.y, 1.0625, 1e-6);
  EXPECT_NEAR(dot(e.argmax[1], d), 1.0f, 1e-5f);
  EXPECT_NEAR(dot(e.argmin[0], d), static_cast<float>(c), 1e-4f);
}

TEST(ShDering, NonNegativeForSingleLightsFromRandomDirections) {
  std::mt19937 rng(32);
  const std::vector<Vec3> dirs = fibonacci_sphere(4000);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 d = sh_test::random_direction(rng);
    const RadianceSh light = sh_directional_light(d, {1.0f, 0.5f, 2.0f});
    Vec3 t;
    const RadianceSh fixed = dering_sh(light, 1e-4f, &t);
    const ShIrradianceExtrema e = sh_irradiance_extrema(fixed);
    for (int c = 0; c < 3; ++c) {
      ASSERT_GE(e.min[c], 0.0f) << k;
      ASSERT_GE(sampled_min(fixed, c, dirs), 0.0f) << k;
      ASSERT_GE(eval_irradiance(fixed, -d)[c], 0.0f);
      ASSERT_LT(t[c], 1.0f);  // a lone delta always rings
      ASSERT_GT(t[c], 0.8f);  // and needs only a mild correction
    }
  }
}

TEST(ShDering, CostsLessThanAWindowOnADirectionalLight) {
  // The figures of docs/spherical-harmonics.md.
  const RadianceSh light = sh_directional_light({0, 1, 0}, {1, 1, 1});
  Vec3 t;
  const ShIrradianceExtrema d = sh_irradiance_extrema(dering_sh(light, 1e-4f, &t));
  EXPECT_NEAR(t.x, 0.8632f, 1e-4f);
  EXPECT_NEAR(d.max.x, 0.9514f, 1e-4f);
  EXPECT_GE(d.min.x, 0.0f);
  // A Hann window of width 3 still rings below zero, with a much lower peak.
  const ShIrradianceExtrema h = sh_irradiance_extrema(apply_window(light, sh_window_hann(3.0f)));
  EXPECT_NEAR(h.min.x, -0.046875f, 1e-5f);  // 1/4 - 3/8 + 5/128 at the antipode
  EXPECT_NEAR(h.max.x, 0.703125f, 1e-5f);
}

TEST(ShDering, LeavesRingFreeSHAloneAndFixesMixtures) {
  const RadianceSh amb = sh_ambient_light({1, 1, 1}) + sh_directional_light({0, 1, 0}, {0.5f, 0.5f, 0.5f});
  Vec3 t;
  EXPECT_EQ(dering_sh(amb, 1e-4f, &t), amb);
  EXPECT_EQ(t, (Vec3{1, 1, 1}));
  std::mt19937 rng(33);
  const std::vector<Vec3> dirs = fibonacci_sphere(4000);
  for (int k = 0; k < 300; ++k) {
    // Bright small lights over a dim ambient: the ringing case.
    RadianceSh sh = sh_ambient_light({0.01f, 0.02f, 0.0f});
    for (int l = 0; l < 1 + k % 3; ++l) sh += sh_spherical_light(sh_test::random_direction(rng), 0.01f, {50, 20, 80});
    const RadianceSh fixed = dering_sh(sh);
    const ShIrradianceExtrema e = sh_irradiance_extrema(fixed);
    for (int c = 0; c < 3; ++c) {
      ASSERT_GE(e.min[c], 0.0f);
      ASSERT_GE(sampled_min(fixed, c, dirs), 0.0f);
      ASSERT_EQ(fixed.at(c, 0), sh.at(c, 0));  // the mean is kept
    }
  }
  // A black channel stays black; a negative mean loses its directional part.
  RadianceSh neg;
  neg.at(0, 0) = -1.0f;
  neg.at(0, 2) = 0.5f;
  EXPECT_EQ(dering_sh(neg).at(0, 2), 0.0f);
}

}  // namespace
}  // namespace probekit
