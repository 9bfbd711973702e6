// The --sky option shared by probekit bake, verify, preview and envmap, so that the tools that
// work after a bake see the light the bake saw with the same arguments.
#pragma once

#include <string>

#include "probekit/bake/sky.h"
#include "probekit/scene/scene.h"

namespace probekit::cli {

// sky: "auto" (the scene's extras.probekit_sky when it has one, else none), "none" (black),
// "analytic" (Preetham sky and sun from `analytic`), or the path of an environment image
// (.exr/.hdr, lat-long or cube), scaled by intensity and turned by rotation_degrees about +Y.
// intensity also scales the auto sky. Throws ToolError for an unreadable image.
bake::Sky load_sky_option(const std::string& sky, float intensity, float rotation_degrees,
                          const bake::AnalyticSkyParams& analytic, const scene::Scene& scene);

}  // namespace probekit::cli
