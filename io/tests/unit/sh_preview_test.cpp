// The irradiance preview: panel layout, the E/pi scale (white furnace), and orientation.
#include "probekit/io/sh_preview.h"

#include <cmath>

#include <gtest/gtest.h>

#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/latlong.h"

namespace probekit::io {
namespace {

RadianceSh constant_radiance(float value) {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) sh.at(c, 0) = value * 2.0f * std::sqrt(kPi);  // c0 = L * 2 sqrt(pi)
  return sh;
}

// A unit directional light towards d: coefficients Y_i(d), per channel scaled by colour.
RadianceSh directional(const Vec3& d, const Vec3& colour) {
  const Sh9 y = sh_basis(d);
  RadianceSh sh;
  sh.ch[0] = y * colour.x;
  sh.ch[1] = y * colour.y;
  sh.ch[2] = y * colour.z;
  return sh;
}

TEST(ShPreview, WhiteFurnaceShowsOneEverywhereOnBothPanels) {
  const int n = 16;
  const ImageRgb image = render_sh_preview(constant_radiance(1.0f), n);
  ASSERT_EQ(image.width, 3 * n);
  ASSERT_EQ(image.height, n);
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < 2 * n; ++x) {
      const Vec3 c = image.at(x, y);
      ASSERT_NEAR(c.x, 1.0f, 1e-5f) << x << "," << y;
      ASSERT_NEAR(c.z, 1.0f, 1e-5f);
    }
  }
  EXPECT_NEAR(image.at(2 * n + n / 2, n / 2).y, 1.0f, 1e-5f);  // sphere centre
  EXPECT_EQ(image.at(2 * n, 0), (Vec3{}));                     // sphere-panel corner: background
  EXPECT_NEAR(sh_preview_mean_luminance(constant_radiance(1.0f)), 1.0f, 1e-6f);
}

TEST(ShPreview, LatLongPanelIsIrradianceOverPiAtEachPixelNormal) {
  const int n = 12;
  const RadianceSh sh = directional(normalize(Vec3{1, 2, -3}), {1.0f, 0.5f, 0.25f});
  const ImageRgb image = render_sh_preview(sh, n);
  for (int j = 0; j < n; j += 3) {
    for (int i = 0; i < 2 * n; i += 5) {
      const Vec3 expected = eval_irradiance(sh, latlong_pixel_direction(i, j, 2 * n, n)) * (1.0f / kPi);
      const Vec3 got = image.at(i, j);
      EXPECT_NEAR(got.x, expected.x, 1e-5f);
      EXPECT_NEAR(got.y, expected.y, 1e-5f);
      EXPECT_NEAR(got.z, expected.z, 1e-5f);
    }
  }
}

TEST(ShPreview, LightFromAboveLightsTheTopAndTheSphereFacesTheCamera) {
  const int n = 32;
  const ImageRgb up = render_sh_preview(directional({0, 1, 0}, {1, 1, 1}), n);
  // Lat-long: the top row (normal +Y) is brightest, the bottom row darkest.
  EXPECT_GT(up.at(n, 0).x, up.at(n, n / 2).x);
  EXPECT_GT(up.at(n, n / 2).x, up.at(n, n - 1).x);
  // Sphere: the top of the disc faces +Y.
  EXPECT_GT(up.at(2 * n + n / 2, 2).x, up.at(2 * n + n / 2, n - 3).x);
  // A light along +X lights the right side of the sphere (seen from +Z) and the lat-long centre.
  const ImageRgb right = render_sh_preview(directional({1, 0, 0}, {1, 1, 1}), n);
  EXPECT_GT(right.at(2 * n + n - 3, n / 2).x, right.at(2 * n + 2, n / 2).x);
  EXPECT_GT(right.at(n, n / 2).x, right.at(0, n / 2).x);
  // A light along +Z faces the camera: the disc centre is the brightest point.
  const ImageRgb front = render_sh_preview(directional({0, 0, 1}, {1, 1, 1}), n);
  EXPECT_GT(front.at(2 * n + n / 2, n / 2).x, front.at(2 * n + n / 2, 3).x);
}

}  // namespace
}  // namespace probekit::io
