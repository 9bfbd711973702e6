// The shared --sky option (sky_option.h).
#include "sky_option.h"

#include <utility>

#include "command_registry.h"
#include "probekit/bake/hemisphere_sky.h"
#include "probekit/io/environment_io.h"

namespace probekit::cli {

bake::Sky load_sky_option(const std::string& sky, float intensity, float rotation_degrees,
                          const bake::AnalyticSkyParams& analytic, const scene::Scene& scene) {
  if (sky == "auto") {
    if (!scene.sky) return bake::Sky{};
    return bake::hemisphere_sky(scene.sky->sky_radiance * intensity, scene.sky->ground_radiance * intensity,
                                "the scene's probekit_sky (two-colour hemisphere)");
  }
  if (sky == "none") return bake::Sky{};
  if (sky == "analytic") {
    bake::AnalyticSkyParams p = analytic;
    p.sky_intensity = intensity;
    return value_or_throw(bake::Sky::analytic(p));
  }
  io::EnvironmentFile file = value_or_throw(io::read_environment(sky));
  return value_or_throw(bake::Sky::environment(std::move(file.environment), intensity, rotation_degrees, sky));
}

}  // namespace probekit::cli
