// The options and inputs of the race commands.
#include "race_inputs.h"

#include "cli_args.h"
#include "command_registry.h"
#include "probekit/render/hdr_target.h"
#include "probekit/render/render_report.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/scene/car.h"
#include "probekit/scene/gltf_import.h"

namespace probekit::cli {
namespace {

render::LightingMode parse_lighting(const std::string& option, const std::string& text, bool object_allowed) {
  for (const auto mode : {render::LightingMode::object, render::LightingMode::vertex, render::LightingMode::pixel}) {
    if (text == render::to_string(mode) && (object_allowed || mode != render::LightingMode::object)) return mode;
  }
  throw UsageError(option + " " + text + (object_allowed ? ": one of object, vertex, pixel" : ": pixel or vertex"));
}

}  // namespace

void add_race_options(CLI::App* cmd, RaceOptions& o) {
  cmd->add_option("scene", o.scene, "the scene (.glb/.gltf); a track from `probekit track` is raced")->required();
  cmd->add_option("world", o.world, "the baked world (.probes); without it, the scene's own sky and lights");
  cmd->add_option("--car", o.car,
                  "a car .glb (local frame: +Y up, facing -Z, origin on the ground) instead of the built-in car");
  cmd->add_option("--players", o.players, "split-screen players: 1, 2 or 4 (default 4)")->check(CLI::IsMember({1, 2, 4}));
  cmd->add_option("--size", o.size, "the whole frame, WIDTHxHEIGHT (default 1280x720)");
  cmd->add_option("--fps", o.fps, "frames per second of race time (default 30)")->check(finite_range(1, 240));
  cmd->add_option("--start", o.start, "race time of the first frame, seconds (default 3)")->check(finite_range(0, 1e6));
  cmd->add_option("--lighting", o.lighting, "how the cars are lit: object, vertex or pixel (default object)");
  cmd->add_option("--static-lighting", o.static_lighting,
                  "how the track is lit from the probes: pixel (the atlas per pixel) or vertex (looked up once "
                  "per vertex at load) (default pixel)");
  cmd->add_option("--target", o.target,
                  "the HDR target's encoding: rgba16f, r11g11b10f, 7e3, rgbm, rgbm-gamma, logluv, ps3luv, srgb8 "
                  "(default rgba16f)");
  cmd->add_option("--tonemap", o.tonemap, "tone-mapping operator (default aces-hill)");
  cmd->add_option("--exposure", o.exposure, "fixed display exposure (default: automatic from each view's average)")
      ->check(finite_range(1e-6, 1e6));
}

render::RaceSettings race_settings(const RaceOptions& o) {
  render::RaceSettings s;
  const PixelSize size = parse_pixel_size(o.size, "--size");
  s.size = {size.width, size.height};
  s.players = o.players;
  s.lighting = parse_lighting("--lighting", o.lighting, true);
  s.static_lighting = parse_lighting("--static-lighting", o.static_lighting, false);
  Result<render::HdrTarget> target = render::parse_hdr_target(o.target);
  if (!target) throw UsageError("--target " + target.error().message);
  s.target = target->format;
  s.frame_seconds = static_cast<float>(1.0 / o.fps);
  s.start_time = static_cast<float>(o.start);
  if (o.exposure > 0.0) s.exposure = static_cast<float>(o.exposure);
  const std::optional<ToneOperator> op = tone_operator_from_string(o.tonemap);
  if (!op) {
    throw UsageError("--tonemap " + o.tonemap + ": one of clamp, reinhard, reinhard-white, hable, aces-narkowicz, aces-hill");
  }
  s.tonemap.op = *op;
  return s;
}

RaceInputs load_race_inputs(const RaceOptions& o) {
  RaceInputs in;
  in.scene = value_or_throw(scene::import_gltf(o.scene));
  if (!o.world.empty()) {
    in.world = value_or_throw(read_probes_file(o.world));
    if (Status s = render::check_world_matches_scene(*in.world, in.scene, o.world); !s) throw ToolError(s.error());
  }
  if (!o.car.empty()) {
    in.cars.push_back(value_or_throw(scene::import_gltf(o.car)));
    return in;
  }
  in.cars = scene::make_palette_cars(4);
  return in;
}

render::LightingMode next_lighting_mode(render::LightingMode mode) {
  switch (mode) {
    case render::LightingMode::object: return render::LightingMode::vertex;
    case render::LightingMode::vertex: return render::LightingMode::pixel;
    default: return render::LightingMode::object;
  }
}

}  // namespace probekit::cli
