// The track's two-colour hemisphere as a lat-long environment (track_sky.h).
#include "probekit/bake/track_sky.h"

#include <cassert>
#include <utility>

#include "probekit/runtime/latlong.h"

namespace probekit::bake {
namespace {
// 32 rows: the horizon lies between rows 15 and 16, and a 64 x 32 image is 24 KiB.
constexpr int kWidth = 64;
constexpr int kHeight = 32;
}  // namespace

Sky track_sky(const scene::TrackSky& sky) {
  io::EnvironmentImage env;
  env.layout = io::EnvironmentLayout::latlong;
  env.image = io::ImageRgb(kWidth, kHeight);
  for (int j = 0; j < kHeight; ++j) {
    for (int i = 0; i < kWidth; ++i) {
      const bool above = latlong_pixel_direction(i, j, kWidth, kHeight).y > 0.0f;
      env.image.set(i, j, above ? sky.sky_radiance : sky.ground_radiance);
    }
  }
  auto result = Sky::environment(std::move(env), 1.0f, 0.0f, "track sky (two-colour hemisphere)");
  assert(result.ok());  // a valid image with intensity 1 cannot fail
  return std::move(result).value();
}

}  // namespace probekit::bake
