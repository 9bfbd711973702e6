// Two-colour hemisphere skies as lat-long environments (hemisphere_sky.h).
#include "probekit/bake/hemisphere_sky.h"

#include <utility>

#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/sh/latlong.h"

namespace probekit::bake {
namespace {
// 32 rows: the horizon lies between rows 15 and 16, and a 64 x 32 image is 24 KiB.
constexpr int kWidth = 64;
constexpr int kHeight = 32;
}  // namespace

Sky hemisphere_sky(const Vec3& sky, const Vec3& ground, const std::string& name) {
  PROBEKIT_ASSERT(is_finite(sky) && is_finite(ground), "sky and ground must be finite");
  io::EnvironmentImage env;
  env.layout = io::EnvironmentLayout::latlong;
  env.image = io::ImageRgb(kWidth, kHeight);
  for (int j = 0; j < kHeight; ++j) {
    for (int i = 0; i < kWidth; ++i) {
      env.image.set(i, j, latlong_pixel_direction(i, j, kWidth, kHeight).y > 0.0f ? sky : ground);
    }
  }
  auto result = Sky::environment(std::move(env), 1.0f, 0.0f, name);
  PROBEKIT_ASSERT(result.ok(),
                  "a valid image with intensity 1 cannot fail");  // a valid image with intensity 1 cannot fail
  return std::move(result).value();
}

Sky track_sky(const scene::TrackSky& sky) {
  return hemisphere_sky(sky.sky_radiance, sky.ground_radiance, "track sky (two-colour hemisphere)");
}

Sky scene_sky(const scene::SceneSky& sky) {
  return hemisphere_sky(sky.sky_radiance, sky.ground_radiance, "the scene's probekit_sky (two-colour hemisphere)");
}

}  // namespace probekit::bake
