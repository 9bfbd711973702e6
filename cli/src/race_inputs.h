// What `probekit render` and `probekit play` share: their race options, and the scene, world
// and cars they load from them.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "probekit/render/race.h"
#include "probekit/runtime/world/probe_world.h"
#include "probekit/scene/scene.h"

namespace probekit::cli {

struct RaceOptions {
  std::string scene;
  std::string world;
  std::string car;
  int players = 4;
  std::string size = "1280x720";
  double fps = 30.0;
  double start = 3.0;
  std::string lighting = "object";
  std::string static_lighting = "pixel";
  std::string target = "rgba16f";
  std::string tonemap = "aces-hill";
  double exposure = 0.0;  // 0: automatic
};

// The positional scene and world, --car, --players, --size, --fps, --start, --lighting,
// --tonemap, --exposure.
void add_race_options(CLI::App* cmd, RaceOptions& o);

// The settings the options give (UsageError for a bad size, mode or operator).
render::RaceSettings race_settings(const RaceOptions& o);

struct RaceInputs {
  scene::Scene scene;
  std::optional<ProbeWorld> world;
  std::vector<scene::Scene> cars;  // --car, or four built-in cars in the palette's colours
};
// Loads them (ToolError naming the file), and checks that the world belongs to the scene.
RaceInputs load_race_inputs(const RaceOptions& o);

// The next of object, vertex, pixel.
render::LightingMode next_lighting_mode(render::LightingMode mode);

}  // namespace probekit::cli
