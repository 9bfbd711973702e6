// The OpenEXR-cube -> D3D/GL-cube permutation against the two direction tables of
// ../shared/oracles/README.md, written out here independently of the library.
#include "probekit/io/cube_layout.h"

#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

namespace probekit::io {
namespace {

struct Dir {
  double x, y, z;
};

Dir normalized(Dir d) {
  const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  return {d.x / len, d.y / len, d.z / len};
}

double coord(int i, int n) { return 2.0 * (i + 0.5) / n - 1.0; }

// OpenEXR envmap cube, OpenEXR frame: +X(1,-v,u) -X(-1,-v,-u) +Y(u,1,-v) -Y(u,-1,v) +Z(-u,-v,1) -Z(u,-v,-1).
Dir exr_direction_in_gltf(int face, int c, int r, int n) {
  const double u = coord(c, n);
  const double v = coord(r, n);
  Dir e{};
  switch (face) {
    case 0: e = {1, -v, u}; break;
    case 1: e = {-1, -v, -u}; break;
    case 2: e = {u, 1, -v}; break;
    case 3: e = {u, -1, v}; break;
    case 4: e = {-u, -v, 1}; break;
    default: e = {u, -v, -1}; break;
  }
  return normalized({e.z, e.y, -e.x});  // d_gltf = (z, y, -x)_exr
}

// D3D/GL cube (DESIGN.md): +X(1,-v,-u) -X(-1,-v,u) +Y(u,1,v) -Y(u,-1,-v) +Z(u,-v,1) -Z(-u,-v,-1).
Dir gl_direction(int face, int x, int y, int n) {
  const double u = coord(x, n);
  const double v = coord(y, n);
  switch (face) {
    case 0: return normalized({1, -v, -u});
    case 1: return normalized({-1, -v, u});
    case 2: return normalized({u, 1, v});
    case 3: return normalized({u, -1, -v});
    case 4: return normalized({u, -v, 1});
    default: return normalized({-u, -v, -1});
  }
}

class CubeLayoutSizes : public ::testing::TestWithParam<int> {};

TEST_P(CubeLayoutSizes, EveryTexelKeepsItsDirection) {
  const int n = GetParam();
  std::set<std::tuple<int, int, int>> targets;
  for (int face = 0; face < 6; ++face) {
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) {
        const CubeTexelIndex ours = openexr_cube_texel_to_ours({face, c, r}, n);
        ASSERT_GE(ours.face, 0);
        ASSERT_LT(ours.face, 6);
        ASSERT_GE(ours.x, 0);
        ASSERT_LT(ours.x, n);
        ASSERT_GE(ours.y, 0);
        ASSERT_LT(ours.y, n);
        const Dir a = exr_direction_in_gltf(face, c, r, n);
        const Dir b = gl_direction(ours.face, ours.x, ours.y, n);
        EXPECT_NEAR(a.x, b.x, 1e-12) << "exr face " << face << " texel " << c << "," << r;
        EXPECT_NEAR(a.y, b.y, 1e-12) << "exr face " << face << " texel " << c << "," << r;
        EXPECT_NEAR(a.z, b.z, 1e-12) << "exr face " << face << " texel " << c << "," << r;
        targets.insert({ours.face, ours.x, ours.y});
      }
    }
  }
  EXPECT_EQ(targets.size(), static_cast<std::size_t>(6 * n * n)) << "the mapping is not a permutation";
}

INSTANTIATE_TEST_SUITE_P(FaceSizes, CubeLayoutSizes, ::testing::Values(1, 2, 3, 4, 7, 16));

TEST(CubeLayout, FaceCorrespondenceInGltfAxes) {
  // The stored OpenEXR faces +X, -X, +Y, -Y, +Z, -Z are our -Z, +Z, +Y, -Y, +X, -X.
  const int expected[6] = {5, 4, 2, 3, 0, 1};
  for (int face = 0; face < 6; ++face) EXPECT_EQ(openexr_cube_texel_to_ours({face, 1, 2}, 5).face, expected[face]);
}

TEST(CubeLayout, ConversionMovesValuesAndRoundTrips) {
  const int n = 5;
  ImageRgb exr(n, 6 * n);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(-4.0f, 100.0f);
  for (float& v : exr.pixels) v = value(rng);

  const ImageRgb ours = cube_from_openexr_layout(exr);
  ASSERT_EQ(ours.width, n);
  ASSERT_EQ(ours.height, 6 * n);
  for (int face = 0; face < 6; ++face) {
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) {
        const CubeTexelIndex t = openexr_cube_texel_to_ours({face, c, r}, n);
        EXPECT_EQ(ours.at(t.x, t.face * n + t.y), exr.at(c, face * n + r));
      }
    }
  }
  EXPECT_EQ(cube_to_openexr_layout(ours).pixels, exr.pixels);
  EXPECT_EQ(cube_from_openexr_layout(cube_to_openexr_layout(ours)).pixels, ours.pixels);
}

}  // namespace
}  // namespace probekit::io
