// The sky options shared by probekit bake, verify, preview and envmap (one set of names,
// defaults, ranges and help texts), so that the tools that work after a bake see the light the
// bake saw when given the same arguments.
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "probekit/bake/bake_log.h"
#include "probekit/bake/sky.h"
#include "probekit/scene/scene.h"

namespace probekit::cli {

struct SkyOptions {
  // "auto" (the scene's extras.probekit_sky when it has one, else none), "none" (black),
  // "analytic" (Preetham sky and sun from `analytic`), or the path of an environment image
  // (.exr/.hdr, lat-long or cube).
  std::string sky = "auto";
  float intensity = 1.0f;            // scales the sky's radiance (also the auto sky)
  float rotation_degrees = 0.0f;     // turns an environment image about +Y
  bake::AnalyticSkyParams analytic;  // its sky_intensity is taken from `intensity`
};

// Adds --sky, --sky-intensity, --sky-rotation, --sun-elevation, --sun-azimuth, --turbidity and
// --sun-illuminance to cmd, bound to o.
void add_sky_options(CLI::App& cmd, SkyOptions& o);

// The image file --sky names; empty for auto, none and analytic.
std::string sky_file(const SkyOptions& o);

// The sky part of a bake log's lighting record (bake_log.h) for these options; an image's path
// is made absolute, so that the tools find it from any folder.
bake::BakeLighting sky_lighting(const SkyOptions& o);

// What --sky and its parameters say, for messages: "analytic (intensity 1, sun 45 deg elevation,
// 0 deg azimuth, turbidity 3, sun 100000 lux)", "sky.exr (intensity 2, rotation 90 deg)", "auto", "none".
std::string describe_sky(const SkyOptions& o);

// The Sky the options describe for scene. Throws ToolError for an unreadable image, and for one
// larger (as float RGB, from its header) than memory_limit_bytes when that is not 0.
bake::Sky load_sky(const SkyOptions& o, const scene::Scene& scene, std::uint64_t memory_limit_bytes = 0);

}  // namespace probekit::cli
