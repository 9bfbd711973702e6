// GGX split-sum prefilter (ggx_prefilter.h): a constant environment stays constant on every
// level, a small bright source spreads monotonically with roughness, the mean radiance over the
// sphere is kept, importance sampling agrees with brute-force quadrature of the same kernel, and
// the result does not depend on the thread count.
#include "probekit/bake/ggx_prefilter.h"

#include <cmath>
#include <functional>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "probekit/runtime/sh/cubemap.h"

namespace probekit::bake {
namespace {

io::EnvironmentImage cube_of(int n, const std::function<Vec3(const Vec3&)>& f) {
  io::EnvironmentImage cube;
  cube.layout = io::EnvironmentLayout::cube;
  cube.image = io::ImageRgb(n, 6 * n);
  for (int face = 0; face < 6; ++face) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x)
        cube.image.set(x, face * n + y, f(cube_texel_direction(CubeLayout::gl, face, x, y, n)));
    }
  }
  return cube;
}

// Sum of f(texel value, direction) * solid angle over a cube, in double.
double integrate(const io::EnvironmentImage& cube, const std::function<double(const Vec3&, const Vec3&)>& f) {
  const int n = cube.face_size();
  double sum = 0.0;
  for (int face = 0; face < 6; ++face) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        sum += f(cube.image.at(x, face * n + y), cube_texel_direction(CubeLayout::gl, face, x, y, n)) *
               cube_texel_solid_angle(x, y, n);
      }
    }
  }
  return sum;
}

// A smooth environment with structure in every direction.
Vec3 smooth_sky(const Vec3& d) {
  const float up = std::max(0.0f, d.y);
  return {1.0f + 0.8f * d.x + 3.0f * up * up * up * up, 0.6f + 0.5f * d.z * d.z, 0.3f + 0.2f * d.y};
}

const Vec3 kSpot = normalize(Vec3{0.3f, 0.5f, 0.8f});

// Black except a disc of 15 degrees radius around kSpot (a sun-like source several texels wide).
Vec3 disc_sky(const Vec3& d) { return dot(d, kSpot) > std::cos(15.0f * kPi / 180.0f) ? Vec3{100, 100, 100} : Vec3{}; }

// Black except the one texel that kSpot falls in: as close to a delta as the cube can hold.
io::EnvironmentImage spot_cube(int n) {
  auto cube = cube_of(n, [](const Vec3&) { return Vec3{}; });
  const CubeTexel t = cube_direction_to_texel(CubeLayout::gl, kSpot, n);
  cube.image.set(t.x, t.face * n + t.y, {1000, 1000, 1000});
  return cube;
}

TEST(GgxPrefilter, RoughnessMapping) {
  EXPECT_EQ(cube_mip_count(1), 1);
  EXPECT_EQ(cube_mip_count(128), 8);
  EXPECT_EQ(prefilter_roughness(0, 8), 0.0f);
  EXPECT_FLOAT_EQ(prefilter_roughness(7, 8), 1.0f);
  EXPECT_FLOAT_EQ(prefilter_roughness(2, 5), 0.5f);
  EXPECT_EQ(prefilter_roughness(0, 1), 0.0f);
  EXPECT_FLOAT_EQ(ggx_alpha(0.5f), 0.25f);
}

TEST(GgxPrefilter, NdfIsNormalisedOverProjectedHemisphere) {
  // integral D(h) (n.h) dh = 1 over the hemisphere, for any alpha.
  for (const float alpha : {0.05f, 0.3f, 1.0f}) {
    double sum = 0.0;
    const int steps = 20000;
    for (int i = 0; i < steps; ++i) {
      const double theta = (i + 0.5) * (kPiD / 2.0) / steps;
      const double c = std::cos(theta);
      sum += ggx_ndf(static_cast<float>(c), alpha) * c * std::sin(theta) * 2.0 * kPiD * (kPiD / 2.0) / steps;
    }
    EXPECT_NEAR(sum, 1.0, 2e-3) << "alpha " << alpha;
  }
}

TEST(GgxPrefilter, HalfVectorsFollowTheNdf) {
  // The share of half vectors within theta0 of the normal equals the NDF's cumulative share.
  const float alpha = 0.4f;
  const std::uint32_t n = 4096;
  const float cos0 = std::cos(0.3f);
  int inside = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const Hammersley u = hammersley(i, n);
    const Vec3 h = sample_ggx_half_vector(u.u1, u.u2, alpha);
    EXPECT_NEAR(length(h), 1.0f, 1e-5f);
    inside += h.z > cos0 ? 1 : 0;
  }
  // cos^2 = (1 - u) / (1 + (a^2 - 1) u) falls with u, so P(cos > c) = u(c) = (1 - c^2) / (1 + (a^2 - 1) c^2).
  const double c2 = static_cast<double>(cos0) * cos0;
  const double a2 = static_cast<double>(alpha) * alpha;
  const double share = (1.0 - c2) / (1.0 + (a2 - 1.0) * c2);
  EXPECT_NEAR(static_cast<double>(inside) / n, share, 2.0 / n + 1e-3);
}

TEST(GgxPrefilter, ConstantEnvironmentStaysConstantOnEveryLevel) {
  const Vec3 c{0.7f, 2.5f, 11.0f};
  const auto cube = cube_of(16, [&](const Vec3&) { return c; });
  for (const bool filtered : {true, false}) {
    GgxPrefilterSettings settings;
    settings.samples = 32;
    settings.filtered_sampling = filtered;
    auto chain = prefilter_ggx(cube, settings);
    ASSERT_TRUE(chain.ok()) << chain.error().to_string();
    ASSERT_EQ(chain->size(), 5u);
    for (std::size_t k = 0; k < chain->size(); ++k) {
      const io::EnvironmentImage& level = (*chain)[k];
      EXPECT_EQ(level.face_size(), 16 >> k);
      for (std::size_t i = 0; i < level.image.pixels.size(); ++i) {
        ASSERT_NEAR(level.image.pixels[i], c[static_cast<int>(i % 3)], 1e-5f * c[static_cast<int>(i % 3)])
            << "level " << k << " value " << i;
      }
    }
  }
}

TEST(GgxPrefilter, LevelZeroIsTheMirror) {
  const auto cube = cube_of(8, smooth_sky);
  auto chain = prefilter_ggx(cube, {});
  ASSERT_TRUE(chain.ok());
  EXPECT_EQ((*chain)[0].image.pixels, cube.image.pixels);
}

TEST(GgxPrefilter, ADeltaLikeSourceSpreadsMonotonicallyWithRoughness) {
  const auto cube = spot_cube(32);
  const auto mips = build_radiance_mips(cube);
  GgxPrefilterSettings settings;
  settings.samples = 512;
  // The lobe, evaluated on a fixed set of directions (the texel centres of an 8 x 8 cube), for
  // rising roughness: its energy-weighted mean angle from the source grows, its peak falls.
  const int n = 8;
  double previous_angle = -1.0;
  float previous_peak = 1e30f;
  for (const float roughness : {0.1f, 0.2f, 0.3f, 0.45f, 0.6f, 0.8f, 1.0f}) {
    double energy = 0.0, moment = 0.0;
    float peak = 0.0f;
    for (int face = 0; face < 6; ++face) {
      for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
          const Vec3 d = cube_texel_direction(CubeLayout::gl, face, x, y, n);
          const float v = prefilter_ggx_direction(mips, d, roughness, settings).y;
          const double w = static_cast<double>(v) * cube_texel_solid_angle(x, y, n);
          energy += w;
          moment += w * std::acos(std::clamp(dot(d, kSpot), -1.0f, 1.0f));
          peak = std::max(peak, v);
        }
      }
    }
    const double angle = moment / energy;
    EXPECT_GT(angle, previous_angle) << "roughness " << roughness;
    EXPECT_LT(peak, previous_peak) << "roughness " << roughness;
    previous_angle = angle;
    previous_peak = peak;
  }
  // Roughness 1 spreads the light over a good part of the sphere (mean angle above 45 degrees).
  EXPECT_GT(previous_angle, kPiD / 4.0);

  // The stored chain: the peak falls level by level.
  auto chain = prefilter_ggx(cube, settings);
  ASSERT_TRUE(chain.ok());
  float peak_above = 1e30f;
  for (std::size_t k = 0; k < chain->size(); ++k) {
    float peak = 0.0f;
    for (std::size_t i = 1; i < (*chain)[k].image.pixels.size(); i += 3)
      peak = std::max(peak, (*chain)[k].image.pixels[i]);
    EXPECT_LT(peak, peak_above) << "level " << k;
    peak_above = peak;
  }
}

TEST(GgxPrefilter, MeanRadianceOverTheSphereIsKept) {
  for (const auto& f : {std::function<Vec3(const Vec3&)>(smooth_sky), std::function<Vec3(const Vec3&)>(disc_sky)}) {
    const auto cube = cube_of(32, f);
    GgxPrefilterSettings settings;
    settings.samples = 256;
    auto chain = prefilter_ggx(cube, settings);
    ASSERT_TRUE(chain.ok());
    const double source = integrate(cube, [](const Vec3& v, const Vec3&) { return v.x; });
    // The coarsest levels (4 and 2 texels a face, 1 x 1) sample a broad kernel on a few
    // texels: their tolerance is wider.
    for (std::size_t k = 1; k < chain->size(); ++k) {
      const double level = integrate((*chain)[k], [](const Vec3& v, const Vec3&) { return v.x; });
      const double tolerance = k + 3 <= chain->size() ? 0.03 : 0.08;
      EXPECT_NEAR(level / source, 1.0, tolerance) << "level " << k;
    }
  }
}

TEST(GgxPrefilter, ImportanceSamplingMatchesBruteForceQuadrature) {
  // The prefilter's expectation is sum L(l) (N.l) D(h) / sum (N.l) D(h) with h = (N + l) / |N + l|:
  // evaluate that directly over every texel of the source and compare.
  const auto cube = cube_of(32, smooth_sky);
  const auto mips = build_radiance_mips(cube);
  for (const float roughness : {0.35f, 0.6f, 1.0f}) {
    const float alpha = ggx_alpha(roughness);
    for (const Vec3 r : {normalize(Vec3{0.2f, 0.9f, -0.1f}), normalize(Vec3{-0.7f, -0.2f, 0.6f})}) {
      double num = 0.0, den = 0.0;
      const int n = 32;
      for (int face = 0; face < 6; ++face) {
        for (int y = 0; y < n; ++y) {
          for (int x = 0; x < n; ++x) {
            const Vec3 l = cube_texel_direction(CubeLayout::gl, face, x, y, n);
            const float n_dot_l = dot(r, l);
            if (n_dot_l <= 0.0f) continue;
            const Vec3 h = normalize(r + l);
            const double w = static_cast<double>(n_dot_l) * ggx_ndf(dot(r, h), alpha) * cube_texel_solid_angle(x, y, n);
            num += w * cube.image.at(x, face * n + y).x;
            den += w;
          }
        }
      }
      const double reference = num / den;
      for (const bool filtered : {false, true}) {
        GgxPrefilterSettings settings;
        settings.samples = 4096;
        settings.filtered_sampling = filtered;
        const Vec3 v = prefilter_ggx_direction(mips, r, roughness, settings);
        EXPECT_NEAR(v.x / reference, 1.0, filtered ? 0.03 : 0.015)
            << "roughness " << roughness << " filtered " << filtered;
      }
    }
  }
}

TEST(GgxPrefilter, RadianceMipsKeepTheIntegral) {
  const auto cube = cube_of(16, smooth_sky);
  const auto mips = build_radiance_mips(cube);
  ASSERT_EQ(mips.size(), 5u);
  const double source = integrate(cube, [](const Vec3& v, const Vec3&) { return v.z; });
  for (const auto& m : mips)
    EXPECT_NEAR(integrate(m, [](const Vec3& v, const Vec3&) { return v.z; }) / source, 1.0, 1e-5);
}

TEST(GgxPrefilter, BilinearLookupReproducesTexelCentres) {
  const auto cube = cube_of(4, smooth_sky);
  for (int face = 0; face < 6; ++face) {
    for (int y = 0; y < 4; ++y) {
      for (int x = 0; x < 4; ++x) {
        const Vec3 got = sample_cube_bilinear(cube, cube_texel_direction(CubeLayout::gl, face, x, y, 4));
        const Vec3 want = cube.image.at(x, face * 4 + y);
        EXPECT_NEAR(got.x, want.x, 1e-4f);
        EXPECT_NEAR(got.y, want.y, 1e-4f);
        EXPECT_NEAR(got.z, want.z, 1e-4f);
      }
    }
  }
}

TEST(GgxPrefilter, SameResultWithOneOrTwoThreads) {
  const auto cube = spot_cube(16);
  std::vector<float> one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    auto chain = prefilter_ggx(cube, {});
    ASSERT_TRUE(chain.ok());
    for (const auto& l : *chain) one.insert(one.end(), l.image.pixels.begin(), l.image.pixels.end());
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    auto chain = prefilter_ggx(cube, {});
    ASSERT_TRUE(chain.ok());
    for (const auto& l : *chain) two.insert(two.end(), l.image.pixels.begin(), l.image.pixels.end());
  }
  EXPECT_EQ(one, two);
}

TEST(GgxPrefilter, RefusesWhatItCannotFilter) {
  EXPECT_FALSE(prefilter_ggx(cube_of(12, smooth_sky), {}).ok());  // not a power of two
  io::EnvironmentImage latlong;
  latlong.image = io::ImageRgb(8, 4);
  EXPECT_FALSE(prefilter_ggx(latlong, {}).ok());
  GgxPrefilterSettings bad;
  bad.samples = 0;
  EXPECT_FALSE(prefilter_ggx(cube_of(4, smooth_sky), bad).ok());
}

}  // namespace
}  // namespace probekit::bake
