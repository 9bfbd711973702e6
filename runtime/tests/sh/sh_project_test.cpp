// Projection: geometry of cube faces and lat-long maps, exactness on constant and pure-L2
// input, accuracy against a double reference on large images, SIMD == portable, half input,
// strides, and the non-finite policy.
#include <cmath>
#include <cstdint>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/core/half.h"
#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/cubemap.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/latlong.h"
#include "probekit/runtime/sh/project.h"
#include "sh/sh_test_util.h"

namespace probekit {
namespace {

using Coeffs = std::array<double, 27>;

// A cube map stored as 6 packed RGB float faces, filled by f(direction, face, x, y).
struct CubeImage {
  int n = 0;
  CubeLayout layout = CubeLayout::gl;
  std::vector<float> pixels;  // 6 * n * n * 3, faces in order
  template <class F>
  CubeImage(int size, CubeLayout l, F&& f) : n(size), layout(l), pixels(static_cast<std::size_t>(6 * size * size * 3)) {
    for (int face = 0; face < 6; ++face) {
      for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
          const Vec3 rgb = f(cube_texel_direction(layout, face, x, y, n), face, x, y);
          float* p = &pixels[static_cast<std::size_t>(((face * n + y) * n + x) * 3)];
          p[0] = rgb.x;
          p[1] = rgb.y;
          p[2] = rgb.z;
        }
      }
    }
  }
  CubeMapView view() const { return cube_from_vertical_strip(EnvImageView::rgb_f32(pixels.data(), n, 6 * n), layout); }
};

struct LatLongImage {
  int w = 0, h = 0;
  std::vector<float> pixels;
  template <class F>
  LatLongImage(int width, int height, F&& f)
      : w(width), h(height), pixels(static_cast<std::size_t>(width * height * 3)) {
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        const Vec3 rgb = f(latlong_pixel_direction(i, j, w, h), i, j);
        float* p = &pixels[static_cast<std::size_t>((j * w + i) * 3)];
        p[0] = rgb.x;
        p[1] = rgb.y;
        p[2] = rgb.z;
      }
    }
  }
  EnvImageView view() const { return EnvImageView::rgb_f32(pixels.data(), w, h); }
};

// Straightforward double-precision reference: basis at the texel centre, exact solid angle.
Coeffs reference_cube(const CubeImage& img) {
  Coeffs c{};
  for (int face = 0; face < 6; ++face) {
    const CubeFaceAxes& ax = cube_face_axes(img.layout, face);
    for (int y = 0; y < img.n; ++y) {
      for (int x = 0; x < img.n; ++x) {
        const double u = cube_texel_coord(x, img.n), v = cube_texel_coord(y, img.n);
        double p[3];
        for (int k = 0; k < 3; ++k)
          p[k] = static_cast<double>(ax.a[k]) * u + static_cast<double>(ax.b[k]) * v + static_cast<double>(ax.c[k]);
        const double len = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        const auto yb = sh_basis_double(p[0] / len, p[1] / len, p[2] / len);
        const double w = cube_texel_solid_angle(x, y, img.n);
        const float* px = &img.pixels[static_cast<std::size_t>(((face * img.n + y) * img.n + x) * 3)];
        for (int ch = 0; ch < 3; ++ch) {
          if (!std::isfinite(px[ch])) continue;
          for (int i = 0; i < 9; ++i)
            c[static_cast<std::size_t>(9 * ch + i)] += w * yb[static_cast<std::size_t>(i)] * px[ch];
        }
      }
    }
  }
  return c;
}

Coeffs reference_latlong(const LatLongImage& img) {
  Coeffs c{};
  for (int j = 0; j < img.h; ++j) {
    const double w = latlong_pixel_solid_angle(j, img.w, img.h);
    const double theta = kPiD * (j + 0.5) / img.h;
    for (int i = 0; i < img.w; ++i) {
      const double phi = 2.0 * kPiD * (i + 0.5) / img.w - kPiD;
      const auto yb =
          sh_basis_double(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
      const float* px = &img.pixels[static_cast<std::size_t>((j * img.w + i) * 3)];
      for (int ch = 0; ch < 3; ++ch) {
        if (!std::isfinite(px[ch])) continue;
        for (int i2 = 0; i2 < 9; ++i2)
          c[static_cast<std::size_t>(9 * ch + i2)] += w * yb[static_cast<std::size_t>(i2)] * px[ch];
      }
    }
  }
  return c;
}

double max_abs_diff(const Coeffs& a, const Coeffs& b) {
  double m = 0.0;
  for (std::size_t k = 0; k < 27; ++k) m = std::max(m, std::fabs(a[k] - b[k]));
  return m;
}
double max_abs_c0(const Coeffs& a) { return std::max({std::fabs(a[0]), std::fabs(a[9]), std::fabs(a[18])}); }

TEST(CubeMap, FaceTableMatchesDesign) {
  // DESIGN.md: +X(1,-v,-u) -X(-1,-v,u) +Y(u,1,v) -Y(u,-1,-v) +Z(u,-v,1) -Z(-u,-v,-1).
  const float u = 0.25f, v = -0.5f;
  const Vec3 expected[6] = {{1, -v, -u}, {-1, -v, u}, {u, 1, v}, {u, -1, -v}, {u, -v, 1}, {-u, -v, -1}};
  for (int f = 0; f < 6; ++f) EXPECT_EQ(cube_face_point(CubeLayout::gl, f, u, v), expected[f]) << f;
  // OpenEXR: +X_exr(1,-v,u) -> glTF (z, y, -x) = (u, -v, -1), and so on.
  const Vec3 exr[6] = {{u, -v, -1}, {-u, -v, 1}, {-v, 1, -u}, {v, -1, -u}, {1, -v, u}, {-1, -v, -u}};
  for (int f = 0; f < 6; ++f) EXPECT_EQ(cube_face_point(CubeLayout::openexr, f, u, v), exr[f]) << f;
  // Texel (0, 0) of +X is the top-left seen from inside: towards +Z (u = -1 gives -u = +1) and up.
  const Vec3 d = cube_texel_direction(CubeLayout::gl, 0, 0, 0, 4);
  EXPECT_GT(d.z, 0.0f);
  EXPECT_GT(d.y, 0.0f);
}

TEST(CubeMap, SolidAnglesSumTo4Pi) {
  for (int n : {1, 2, 3, 16, 64, 255}) {
    double sum = 0.0;
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) sum += cube_texel_solid_angle(x, y, n);
    }
    EXPECT_NEAR(6.0 * sum, 4.0 * kPiD, 1e-11) << n;
  }
  EXPECT_NEAR(cube_texel_solid_angle(0, 0, 1), 4.0 * kPiD / 6.0, 1e-14);
  // Corner texels are smaller than centre ones, by about (1/3)^(3/2) for large N.
  EXPECT_LT(cube_texel_solid_angle(0, 0, 64), cube_texel_solid_angle(31, 31, 64));
}

TEST(CubeMap, DirectionToTexelInvertsTexelDirection) {
  for (CubeLayout layout : {CubeLayout::gl, CubeLayout::openexr}) {
    const int n = 17;
    for (int f = 0; f < 6; ++f) {
      for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
          const CubeTexel t = cube_direction_to_texel(layout, cube_texel_direction(layout, f, x, y, n) * 3.0f, n);
          ASSERT_EQ(t.face, f);
          ASSERT_EQ(t.x, x);
          ASSERT_EQ(t.y, y);
        }
      }
    }
  }
  const CubeTexel z = cube_direction_to_texel(CubeLayout::gl, {0, 0, 0}, 8);
  EXPECT_EQ(z.face, 0);
  const CubeTexel nan = cube_direction_to_texel(CubeLayout::gl, {std::nanf(""), 0, 0}, 8);
  EXPECT_GE(nan.x, 0);
  EXPECT_LT(nan.x, 8);
}

TEST(LatLong, LandmarksAndInverse) {
  const auto near = [](Vec3 a, Vec3 b) { return length(a - b) < 1e-6f; };
  EXPECT_TRUE(near(latlong_direction(0.0, 0.5), {-1, 0, 0}));
  EXPECT_TRUE(near(latlong_direction(0.25, 0.5), {0, 0, -1}));
  EXPECT_TRUE(near(latlong_direction(0.5, 0.5), {1, 0, 0}));
  EXPECT_TRUE(near(latlong_direction(0.75, 0.5), {0, 0, 1}));
  EXPECT_TRUE(near(latlong_direction(0.3, 0.0), {0, 1, 0}));
  std::mt19937 rng(9);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 d = sh_test::random_direction(rng);
    const LatLongUv uv = latlong_uv(d * 2.0f);
    ASSERT_TRUE(near(latlong_direction(uv.u, uv.v), d));
    ASSERT_GE(uv.u, 0.0);
    ASSERT_LT(uv.u, 1.0);
  }
  double sum = 0.0;
  for (int j = 0; j < 512; ++j) sum += 1024 * latlong_pixel_solid_angle(j, 1024, 512);
  EXPECT_NEAR(sum, 4.0 * kPiD, 1e-11);
}

TEST(ShProject, ConstantIsExact) {
  const CubeImage cube(64, CubeLayout::gl, [](Vec3, int, int, int) { return Vec3{1, 1, 1}; });
  const Coeffs c = project_cubemap_double(cube.view());
  EXPECT_NEAR(c[0], 3.5449077018110318, 3.5449077018110318 * 2e-7);
  for (int i = 1; i < 9; ++i) EXPECT_NEAR(c[static_cast<std::size_t>(i)], 0.0, 1e-6) << i;
  const LatLongImage ll(1024, 512, [](Vec3, int, int) { return Vec3{1, 1, 1}; });
  const Coeffs l = project_latlong_double(ll.view());
  EXPECT_NEAR(l[0], 3.5449077018110318, 1e-12);  // every factor is exact in double here
  EXPECT_NEAR(l[6], 0.0, 2e-5);                  // the point-sampling of z^2 over rows (oracles README: ~1e-5)
}

TEST(ShProject, PureL2FunctionIsReturned) {
  std::mt19937 rng(4);
  RadianceSh sh = sh_test::random_environment(rng, 3);
  // L(d) = sum c_i Y_i(d): the projection returns c up to the point-sampling error of the grid,
  // which falls as 1/N^2 (2.3e-6 at 6 x 512^2, 6e-7 at 6 x 1024^2).
  const CubeImage cube(1024, CubeLayout::gl, [&](Vec3 d, int, int, int) { return eval_radiance(sh, d); });
  const Coeffs c = project_cubemap_double(cube.view());
  for (int ch = 0; ch < 3; ++ch) {
    for (int i = 0; i < 9; ++i)
      EXPECT_NEAR(c[static_cast<std::size_t>(9 * ch + i)], sh.at(ch, i), 1e-6) << ch << " " << i;
  }
  const LatLongImage ll(2048, 1024, [&](Vec3 d, int, int) { return eval_radiance(sh, d); });
  const Coeffs l = project_latlong_double(ll.view());
  for (int ch = 0; ch < 3; ++ch) {
    for (int i = 0; i < 9; ++i)
      EXPECT_NEAR(l[static_cast<std::size_t>(9 * ch + i)], sh.at(ch, i), 1e-6) << ch << " " << i;
  }
}

// Noise with a bright spot: exercises every coefficient and the accumulation accuracy.
Vec3 noisy(std::mt19937& rng, Vec3 d) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float spot = 200.0f * std::pow(std::max(0.0f, dot(d, normalize(Vec3{0.3f, 0.8f, -0.5f}))), 64.0f);
  return {u(rng) + spot, 0.5f * u(rng) + spot * 0.8f, 2.0f * u(rng) - 0.2f};  // blue has negatives
}

TEST(ShProject, MatchesDoubleReferenceOnLargeImages) {
  std::mt19937 rng(12);
  const CubeImage cube(256, CubeLayout::gl, [&](Vec3 d, int, int, int) { return noisy(rng, d); });
  const Coeffs ref = reference_cube(cube);
  sh_test::with_and_without_simd([&](KernelChoice kernels) {
    const Coeffs c = project_cubemap_double(cube.view(), kernels);
    EXPECT_LT(max_abs_diff(c, ref) / max_abs_c0(ref), 2e-7);
  });
  const LatLongImage ll(1024, 512, [&](Vec3 d, int, int) { return noisy(rng, d); });
  const Coeffs lref = reference_latlong(ll);
  sh_test::with_and_without_simd([&](KernelChoice kernels) {
    const Coeffs c = project_latlong_double(ll.view(), kernels);
    EXPECT_LT(max_abs_diff(c, lref) / max_abs_c0(lref), 2e-7);
  });
}

TEST(ShProject, OpenExrLayoutMatchesItsDirections) {
  std::mt19937 rng(13);
  const CubeImage cube(32, CubeLayout::openexr, [&](Vec3 d, int, int, int) { return noisy(rng, d); });
  const Coeffs ref = reference_cube(cube);
  EXPECT_LT(max_abs_diff(project_cubemap_double(cube.view()), ref) / max_abs_c0(ref), 2e-7);
  // The same environment in both layouts gives the same SH up to sampling.
  const auto smooth = [](Vec3 d, int, int, int) { return Vec3{1.0f + d.x, 2.0f + d.y * d.z, 1.0f + d.z}; };
  const CubeImage gl(64, CubeLayout::gl, smooth), exr(64, CubeLayout::openexr, smooth);
  EXPECT_LT(max_abs_diff(project_cubemap_double(gl.view()), project_cubemap_double(exr.view())), 1e-5);
}

TEST(ShProject, OddSizesAndTailsAgreeOnBothPaths) {
  for (int n : {1, 2, 5, 9, 13, 300}) {
    std::mt19937 rng(static_cast<unsigned>(n));
    const CubeImage cube(n, CubeLayout::gl, [&](Vec3 d, int, int, int) { return noisy(rng, d); });
    const Coeffs ref = reference_cube(cube);
    sh_test::with_and_without_simd([&](KernelChoice kernels) {
      EXPECT_LT(max_abs_diff(project_cubemap_double(cube.view(), kernels), ref) / max_abs_c0(ref), 2e-7) << n;
    });
    const LatLongImage ll(2 * n + 3, n, [&](Vec3 d, int, int) { return noisy(rng, d); });
    const Coeffs lref = reference_latlong(ll);
    sh_test::with_and_without_simd([&](KernelChoice kernels) {
      EXPECT_LT(max_abs_diff(project_latlong_double(ll.view(), kernels), lref) / max_abs_c0(lref), 2e-7) << n;
    });
  }
}

TEST(ShProject, HalfInputEqualsFloatInputWithinHalfPrecision) {
  std::mt19937 rng(14);
  const CubeImage cube(128, CubeLayout::gl, [&](Vec3 d, int, int, int) { return noisy(rng, d); });
  std::vector<std::uint16_t> halves(cube.pixels.size());
  std::vector<float> rounded(cube.pixels.size());
  for (std::size_t k = 0; k < halves.size(); ++k) {
    halves[k] = float_to_half(cube.pixels[k]);
    rounded[k] = half_to_float(halves[k]);
  }
  const CubeMapView hview = cube_from_vertical_strip(EnvImageView::rgb_f16(halves.data(), 128, 768), CubeLayout::gl);
  const CubeMapView rview = cube_from_vertical_strip(EnvImageView::rgb_f32(rounded.data(), 128, 768), CubeLayout::gl);
  const Coeffs full = project_cubemap_double(cube.view());
  sh_test::with_and_without_simd([&](KernelChoice kernels) {
    const Coeffs h = project_cubemap_double(hview, kernels);
    // Same values as the float projection of the half-rounded image ...
    EXPECT_LT(max_abs_diff(h, project_cubemap_double(rview, kernels)) / max_abs_c0(h), 1e-7);
    // ... and within half precision (2^-11 relative per texel) of the float image.
    EXPECT_LT(max_abs_diff(h, full) / max_abs_c0(full), 4.9e-4);
  });
  const LatLongImage ll(512, 256, [&](Vec3 d, int, int) { return noisy(rng, d); });
  std::vector<std::uint16_t> lh(ll.pixels.size());
  for (std::size_t k = 0; k < lh.size(); ++k) lh[k] = float_to_half(ll.pixels[k]);
  const Coeffs lf = project_latlong_double(ll.view());
  sh_test::with_and_without_simd([&](KernelChoice kernels) {
    const Coeffs h = project_latlong_double(EnvImageView::rgb_f16(lh.data(), 512, 256), kernels);
    EXPECT_LT(max_abs_diff(h, lf) / max_abs_c0(lf), 4.9e-4);
  });
}

TEST(ShProject, StridesAndAlphaAreHonoured) {
  std::mt19937 rng(15);
  const LatLongImage ll(67, 33, [&](Vec3 d, int, int) { return noisy(rng, d); });
  // RGBA with padded rows: alpha garbage must be ignored.
  const std::size_t row = 67 * 4 + 5;
  std::vector<float> rgba(row * 33, 1e30f);
  std::vector<std::uint16_t> rgba_h(row * 33, 0x7c00);
  for (int j = 0; j < 33; ++j) {
    for (int i = 0; i < 67; ++i) {
      for (int c = 0; c < 3; ++c) {
        const float v = ll.pixels[static_cast<std::size_t>((j * 67 + i) * 3 + c)];
        rgba[static_cast<std::size_t>(j) * row + static_cast<std::size_t>(i) * 4 + static_cast<std::size_t>(c)] = v;
        rgba_h[static_cast<std::size_t>(j) * row + static_cast<std::size_t>(i) * 4 + static_cast<std::size_t>(c)] =
            float_to_half(v);
      }
    }
  }
  const Coeffs packed = project_latlong_double(ll.view());
  const EnvImageView v{rgba.data(), PixelFormat::rgb_f32, 67, 33, 4, row};
  const EnvImageView vh{rgba_h.data(), PixelFormat::rgb_f16, 67, 33, 4, row};
  EXPECT_LT(max_abs_diff(project_latlong_double(v), packed), 1e-9);
  EXPECT_LT(max_abs_diff(project_latlong_double(vh), packed) / max_abs_c0(packed), 4.9e-4);
}

TEST(ShProject, NonFiniteChannelsAreSkipped) {
  std::mt19937 rng(16);
  LatLongImage ll(64, 32, [&](Vec3 d, int, int) { return noisy(rng, d); });
  LatLongImage zeroed = ll;
  const std::size_t spots[] = {3, 100, 101, 777, 2000, 64 * 32 * 3 - 1};
  const float bad[] = {std::nanf(""), std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()};
  for (std::size_t k = 0; k < std::size(spots); ++k) {
    ll.pixels[spots[k]] = bad[k % 3];
    zeroed.pixels[spots[k]] = 0.0f;
  }
  std::vector<std::uint16_t> halves(ll.pixels.size());
  for (std::size_t k = 0; k < halves.size(); ++k) halves[k] = float_to_half(ll.pixels[k]);
  const Coeffs expected = project_latlong_double(zeroed.view());
  sh_test::with_and_without_simd([&](KernelChoice kernels) {
    const Coeffs c = project_latlong_double(ll.view(), kernels);
    for (std::size_t k = 0; k < 27; ++k) ASSERT_TRUE(std::isfinite(c[k]));
    EXPECT_LT(max_abs_diff(c, expected) / max_abs_c0(expected), 2e-7);
    const Coeffs h = project_latlong_double(EnvImageView::rgb_f16(halves.data(), 64, 32), kernels);
    EXPECT_LT(max_abs_diff(h, expected) / max_abs_c0(expected), 4.9e-4);
  });
  // The float result is the double result rounded.
  const RadianceSh f = project_latlong(zeroed.view());
  EXPECT_EQ(f.at(2, 5), static_cast<float>(expected[23]));
}

TEST(ShProject, ConcurrentCallsAndTableCacheEvictionGiveTheSameResults) {
  // Seven face sizes (more than the cache keeps) projected from four threads at once, twice.
  std::vector<CubeImage> cubes;
  std::vector<Coeffs> expected;
  for (int n : {3, 8, 16, 17, 24, 31, 40}) {
    std::mt19937 rng(static_cast<unsigned>(100 + n));
    cubes.emplace_back(n, CubeLayout::gl, [&](Vec3 d, int, int, int) { return noisy(rng, d); });
    expected.push_back(reference_cube(cubes.back()));
  }
  std::vector<int> failures(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int round = 0; round < 2; ++round) {
        for (std::size_t k = 0; k < cubes.size(); ++k) {
          const std::size_t i = (k + static_cast<std::size_t>(t)) % cubes.size();
          const Coeffs c = project_cubemap_double(cubes[i].view());
          if (max_abs_diff(c, expected[i]) / max_abs_c0(expected[i]) > 2e-7) ++failures[static_cast<std::size_t>(t)];
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int f : failures) EXPECT_EQ(f, 0);
}

}  // namespace
}  // namespace probekit
