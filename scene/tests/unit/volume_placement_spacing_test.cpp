// The evidence for the default probe spacings of the road chain (docs/track.md): on a test
// field with the sharpest change a car meets on this track, the entry into a tunnel, the
// linearly interpolated sky irradiance between probes must stay within a few percent.
//
// Test field: the irradiance from a uniform sky of radiance 1 on an upward-facing surface,
// E(p) = pi * (visible fraction of the cosine-weighted hemisphere), near the mouth of a tunnel
// of the track's cross-section (walls at +-7.5 m, roof at 6.5 m; the tunnel occupies z >= 0 and
// the earth face above its mouth rises to 8.5 m). Directions come from a 96 x 96 stratified
// grid on the unit disc mapped to the cosine-weighted hemisphere (Malley's method), so E is a
// deterministic, smooth function. Probes sit every `spacing` metres (at every phase relative
// to the mouth); the error is |interpolated - exact| relative to the open-road irradiance pi
// (inside a tunnel the light tends to zero, so an error relative to the local value would
// measure nothing useful). Sun shadows are not in the field: a hard shadow edge has no spacing
// at which linear interpolation is exact, and the renderer draws the sun's shadow itself.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/scene/volume_placement.h"

namespace probekit::scene {
namespace {

constexpr float kHalfWidth = 7.5f, kRoof = 6.5f, kFace = 8.5f;

bool visible(const Vec3& p, const Vec3& d) {
  if (p.z >= 0.0f) {
    // Inside: the ray sees the sky only if it reaches the mouth (z = 0) before a wall or the roof.
    if (!(d.z < 0.0f)) return false;
    const float t_mouth = -p.z / d.z;
    float t_exit = d.y > 0.0f ? (kRoof - p.y) / d.y : 1e30f;
    if (d.x > 0.0f) t_exit = std::min(t_exit, (kHalfWidth - p.x) / d.x);
    if (d.x < 0.0f) t_exit = std::min(t_exit, (-kHalfWidth - p.x) / d.x);
    return t_mouth < t_exit;
  }
  // Outside: blocked by the earth face over the mouth (everything with z >= 0 below kFace; the
  // mouth itself leads into the dark tunnel).
  if (!(d.z > 0.0f)) return true;
  const float t = -p.z / d.z;
  return p.y + t * d.y >= kFace;
}

float sky_irradiance(const Vec3& p) {
  constexpr int kN = 96;
  int seen = 0;
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j < kN; ++j) {
      // Concentric map (Shirley and Chiu 1997) of the cell centre to the unit disc.
      const float a = 2.0f * (static_cast<float>(i) + 0.5f) / kN - 1.0f,
                  b = 2.0f * (static_cast<float>(j) + 0.5f) / kN - 1.0f;
      float r, phi;
      if (std::fabs(a) > std::fabs(b)) {
        r = a;
        phi = (kPi / 4.0f) * (b / a);
      } else {
        r = b;
        phi = kPi / 2.0f - (kPi / 4.0f) * (a / b);
      }
      const float x = r * std::cos(phi), z = r * std::sin(phi);
      const Vec3 d{x, std::sqrt(std::max(0.0f, 1.0f - x * x - z * z)), z};
      seen += visible(p, d) ? 1 : 0;
    }
  }
  return kPi * static_cast<float>(seen) / static_cast<float>(kN * kN);
}

// Largest error (relative to pi) of linear interpolation along `axis` from p0 over [lo, hi],
// over probe phases in steps of spacing / 4.
float max_error(const Vec3& p0, int axis, float lo, float hi, float spacing) {
  float worst = 0.0f;
  auto at = [&](float u) {
    Vec3 p = p0;
    p[axis] = u;
    return sky_irradiance(p);
  };
  for (int phase = 0; phase < 4; ++phase) {
    const float first = lo - spacing + spacing * static_cast<float>(phase) / 4.0f;
    for (float u0 = first; u0 < hi; u0 += spacing) {
      const float e0 = at(u0), e1 = at(u0 + spacing);
      for (int k = 1; k < 4; ++k) {
        const float t = static_cast<float>(k) / 4.0f;
        const float u = u0 + t * spacing;
        if (u < lo || u > hi) continue;
        worst = std::max(worst, std::fabs(e0 + (e1 - e0) * t - at(u)) / kPi);
      }
    }
  }
  return worst;
}

// The table in docs/track.md (a few seconds; run with --gtest_also_run_disabled_tests).
TEST(VolumePlacementSpacing, DISABLED_Table) {
  // Along the road at car height through the tunnel mouth, across the road just inside it, and
  // upwards just inside it.
  std::printf("spacing  along(z)  across(x)  up(y)   [max |error| / open-road irradiance]\n");
  for (const float s : {1.0f, 2.0f, 3.0f, 4.0f, 6.0f, 8.0f}) {
    const float ez = max_error({0.0f, 1.0f, 0.0f}, 2, -20.0f, 20.0f, s);
    const float ex = max_error({0.0f, 1.0f, 2.0f}, 0, -7.0f, 7.0f, s);
    const float ey = max_error({0.0f, 1.0f, 2.0f}, 1, 0.2f, 5.0f, s);
    std::printf("%5.1f m  %7.2f%%  %8.2f%%  %6.2f%%\n", static_cast<double>(s), 100.0 * static_cast<double>(ez),
                100.0 * static_cast<double>(ex), 100.0 * static_cast<double>(ey));
  }
}

TEST(VolumePlacementSpacing, DefaultsKeepTheInterpolationErrorWithinAFewPercent) {
  const VolumePlacementSettings defaults;
  EXPECT_LT(max_error({0.0f, 1.0f, 0.0f}, 2, -20.0f, 20.0f, defaults.spacing_along_m), 0.05f);
  EXPECT_LT(max_error({0.0f, 1.0f, 2.0f}, 0, -7.0f, 7.0f, defaults.spacing_across_m), 0.05f);
  EXPECT_LT(max_error({0.0f, 1.0f, 2.0f}, 1, 0.2f, 5.0f, defaults.spacing_up_m), 0.05f);
  // The check can fail: at 4x the default spacing along the road the error is far larger.
  EXPECT_GT(max_error({0.0f, 1.0f, 0.0f}, 2, -20.0f, 20.0f, 4.0f * defaults.spacing_along_m), 0.05f);
}

}  // namespace
}  // namespace probekit::scene
