// probekit volumes auto: places probe volumes over a glTF scene automatically
// (probekit/scene/auto_volumes.h), writes them as a sidecar a user can edit and bake
// (`probekit bake SCENE --volumes FILE.json`), reports coverage, probes and bytes, and draws
// the top-down volume picture (io/world_picture.h) beside the sidecar. Thin glue; the placement
// summary is shared with `probekit bake --volumes auto` (auto_volumes_cli.h).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "auto_volumes_cli.h"
#include "cli_args.h"
#include "command_registry.h"
#include "probekit/io/png.h"
#include "probekit/io/world_picture.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/scene/gltf_export.h"
#include "probekit/scene/gltf_import.h"

namespace probekit::cli {

namespace {

constexpr double kBytesPerProbe = 108.0;  // float32 L2 SH, RGB

void print_summary(const scene::AutoVolumePlacement& p, const scene::AutoVolumeSettings& st, double seconds) {
  const scene::AutoVolumeReport& r = p.report;
  const std::uint64_t probes = p.probe_count();
  std::printf(
      "auto volumes: %zu (ground %zu, interior %zu, road %zu, tunnel %zu, path %zu), %llu probes, %.1f MiB at "
      "108 B a probe\n",
      p.volumes.size(), p.count(scene::AutoVolumeKind::ground), p.count(scene::AutoVolumeKind::interior),
      p.count(scene::AutoVolumeKind::road), p.count(scene::AutoVolumeKind::tunnel),
      p.count(scene::AutoVolumeKind::path), static_cast<unsigned long long>(probes),
      static_cast<double>(probes) * kBytesPerProbe / (1024.0 * 1024.0));
  const char* target = !st.path.empty()     ? "m of the path"
                       : !st.follow.empty() ? "m^2 of the followed surface"
                                            : "m^2 of walkable up-facing surface";
  std::printf("  coverage: %.2f %% of %.1f %s inside full-weight (inner) regions\n", 100.0 * r.coverage(),
              r.target_area_m2, target);
  if (st.path.empty()) {
    std::printf("  left out: %.1f m^2 of up-facing surface (no room above, islands under %.0f m^2%s)\n",
                r.dropped_area_m2, static_cast<double>(st.min_island_m2), st.region ? ", outside the region" : "");
  }
  std::printf("  heightfield cell %.2f m, %zu floors%s; spacing x%.2f%s; %.2f s\n", static_cast<double>(r.cell_m),
              r.floors,
              st.follow.empty() ? "" : (", " + std::to_string(r.followed_meshes) + " meshes followed").c_str(),
              static_cast<double>(r.spacing_scale), st.probe_budget > 0 ? " (to fit the budget)" : "", seconds);
}

}  // namespace

scene::AutoVolumePlacement run_auto_placement(const scene::Scene& scene, const scene::AutoVolumeSettings& settings) {
  const auto t0 = std::chrono::steady_clock::now();
  Result<scene::AutoVolumePlacement> placed = scene::auto_place_volumes(scene, settings);
  if (!placed.ok()) {
    if (placed.error().kind == ErrorKind::invalid_argument) throw UsageError(placed.error().to_string());
    throw ToolError(placed.error());
  }
  print_summary(*placed, settings, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return std::move(*placed);
}

namespace {

struct AutoOptions {
  std::string scene;
  std::string output;
  std::string picture;
  bool no_picture = false;
  bool lenient = false;
  std::string region, follow, path, band;
  std::uint64_t budget = 0;
  float spacing = 0.0f;
  int picture_size = 1024;
  scene::AutoVolumeSettings settings;
};

// Numbers separated by commas, exactly `count` of them, finite; a UsageError naming the option.
std::vector<float> parse_numbers(const std::string& text, std::size_t count, const std::string& option,
                                 const char* shape) {
  std::vector<float> out;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    try {
      std::size_t used = 0;
      out.push_back(std::stof(part, &used));
      if (used != part.size() || !std::isfinite(out.back())) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw UsageError(option + ": '" + part + "' is not a finite number (expected " + shape + ")");
    }
  }
  if (out.size() != count) throw UsageError(option + ": expected " + shape);
  return out;
}

std::vector<std::string> parse_names(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    if (part.empty()) throw UsageError("--follow: an empty name (expected NAME,NAME,...)");
    out.push_back(part);
  }
  return out;
}

void apply_hints(AutoOptions& o, const scene::Scene& scene) {
  scene::AutoVolumeSettings& st = o.settings;
  if (!o.region.empty()) {
    const std::vector<float> r = parse_numbers(o.region, 6, "--region", "X0,Y0,Z0,X1,Y1,Z1");
    st.region = Aabb{{r[0], r[1], r[2]}, {r[3], r[4], r[5]}};
  }
  if (!o.band.empty()) {
    const std::vector<float> b = parse_numbers(o.band, 2, "--height-band", "LO,HI");
    st.band_low_m = b[0];
    st.band_high_m = b[1];
  }
  if (!o.follow.empty()) st.follow = parse_names(o.follow);
  if (o.path == "cameras") {
    st.path = value_or_throw(scene::camera_path(scene));
  } else if (!o.path.empty()) {
    st.path = value_or_throw(scene::read_path_json(o.path));
  }
  st.probe_budget = o.budget;
  if (o.spacing > 0.0f) st.spacing_m = o.spacing;
}

std::string picture_path(const AutoOptions& o) {
  if (o.no_picture) return {};
  if (!o.picture.empty()) return o.picture;
  return std::filesystem::path(o.output).replace_extension(".png").string();
}

// The placement's world (zero-valued probes) drawn top-down.
void write_picture(const std::string& path, const scene::AutoVolumePlacement& p, int size) {
  ProbeWorld world;
  for (const scene::VolumeDescription& v : p.volumes) world.volumes.push_back(scene::to_probe_volume(v));
  io::WorldPictureSettings settings;
  settings.max_size = size;
  const io::WorldPicture pic = io::render_world_top_down(world, settings);
  value_or_throw(io::write_png(path, io::to_rgb8(pic.image)));
  std::printf("wrote %s (%d x %d, top-down: +X right, +Z down, %.3g m per pixel, grid every %g m)\n", path.c_str(),
              pic.image.width, pic.image.height, static_cast<double>(pic.metres_per_pixel),
              static_cast<double>(pic.grid_spacing));
}

int run_auto(AutoOptions& o) {
  if (lower_extension(o.output) != ".json")
    throw UsageError(o.output + ": the volumes are written as JSON (use a .json name)");
  const std::string picture = picture_path(o);
  if (!picture.empty() && lower_extension(picture) != ".png")
    throw UsageError(picture + ": the picture is written as PNG (use a .png name)");
  const std::string path_file = o.path == "cameras" ? std::string() : o.path;
  check_outputs({{"-o", o.output}, {"--picture", picture}}, {{"the scene", o.scene}, {"--path", path_file}});
  scene::ImportOptions import;
  import.strict = !o.lenient;
  const scene::Scene scene = value_or_throw(scene::import_gltf(o.scene, import));
  apply_hints(o, scene);
  const scene::AutoVolumePlacement placed = run_auto_placement(scene, o.settings);
  value_or_throw(write_file_atomic(o.output, scene::volumes_sidecar_json(placed.volumes)));
  std::printf("wrote %s (%zu volumes: probekit bake %s --volumes %s)\n", o.output.c_str(), placed.volumes.size(),
              o.scene.c_str(), o.output.c_str());
  if (!picture.empty()) write_picture(picture, placed, o.picture_size);
  return 0;
}

const CommandRegistration kVolumesCommands(41, [](CLI::App& app, int& exit_code) {
  // `probekit volumes` is declared by cmd_world.cpp (volumes render), registered before this.
  const std::vector<CLI::App*> found = app.get_subcommands([](CLI::App* sub) { return sub->get_name() == "volumes"; });
  CLI::App* volumes = found.empty() ? nullptr : found.front();
  if (volumes == nullptr) volumes = app.add_subcommand("volumes", "Probe-world volumes")->require_subcommand(1);
  auto o = std::make_shared<AutoOptions>();
  CLI::App* cmd = volumes->add_subcommand(
      "auto",
      "Place probe volumes over a glTF scene automatically: a layer over its walkable surfaces, or along followed "
      "meshes or a path; write them as an editable sidecar (docs/auto-volumes.md)");
  cmd->add_option("scene", o->scene, "glTF 2.0 scene (.gltf or .glb)")->required();
  cmd->add_option("-o,--output", o->output, "sidecar to write (.json): probekit bake SCENE --volumes FILE")->required();
  cmd->add_option("--region", o->region, "X0,Y0,Z0,X1,Y1,Z1: only surfaces inside this box (world metres)");
  cmd->add_option("--follow", o->follow,
                  "NAME,...: cover only meshes or materials whose names contain one of these (the road), with boxes "
                  "oriented along them");
  cmd->add_option(
      "--path", o->path,
      "FILE.json ({\"points\": [[x,y,z],...]}) or 'cameras' (the scene's cameras in order): boxes along it");
  cmd->add_option("--height-band", o->band, "LO,HI: the layer from LO to HI metres above the surface (default -0.5,4)");
  cmd->add_option("--budget", o->budget, "most probes to place: the spacing grows until they fit (default: none)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 28));
  cmd->add_option("--spacing", o->spacing, "probe spacing near geometry, metres (default 2; open ground twice that)")
      ->check(finite_range(0.25, 100.0));
  cmd->add_option("--tile", o->settings.tile_m, "smallest ground tile, metres (default 16)")
      ->check(finite_range(2, 1000));
  cmd->add_option("--segment", o->settings.segment_length_m, "length of a road or path box, metres (default 24)")
      ->check(finite_range(2, 1000));
  cmd->add_option("--max-slope", o->settings.max_slope_deg, "walkable up to this slope, degrees (default 40)")
      ->check(finite_range(0, 89));
  cmd->add_option("--agent-height", o->settings.agent_height_m, "free height a floor needs, metres (default 1.8)")
      ->check(finite_range(0.1, 50));
  cmd->add_option("--picture", o->picture, "the picture to write (.png; default: the sidecar's name with .png)");
  cmd->add_flag("--no-picture", o->no_picture, "write no picture");
  cmd->add_option("--picture-size", o->picture_size, "pixels along the picture's longer side (default 1024)")
      ->check(CLI::Range(16, 8192));
  cmd->add_flag("--lenient", o->lenient, "repair glTF specification violations with warnings instead of failing");
  cmd->callback([o, &exit_code]() { exit_code = run_auto(*o); });
});

}  // namespace
}  // namespace probekit::cli
