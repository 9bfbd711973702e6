// probekit convert | inspect | sample | volumes render: the probe world's file forms, a summary of
// a world, the lighting at a point, and a picture of the volumes. Thin glue over
// probekit/runtime (probes_file, world_lookup) and probekit/io (world_json, world_picture, png).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_args.h"
#include "command_registry.h"
#include "probekit/io/png.h"
#include "probekit/io/world_json.h"
#include "probekit/io/world_picture.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/world/lookup.h"
#include "probekit/scene/volume_description.h"

namespace probekit::cli {
namespace {

using ojson = nlohmann::ordered_json;

enum class WorldFormat { json, probes };

WorldFormat format_of(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".json") return WorldFormat::json;
  if (ext == ".probes") return WorldFormat::probes;
  throw UsageError(path + ": unknown world file extension '" + ext + "' (use .json or .probes)");
}

// A world and what its file said about itself.
struct LoadedWorld {
  ProbeWorld world;
  WorldFormat format = WorldFormat::json;
  std::optional<ProbesFileInfo> info;  // .probes only
  std::uintmax_t file_bytes = 0;
};

LoadedWorld load(const std::string& path) {
  LoadedWorld out;
  out.format = format_of(path);
  if (out.format == WorldFormat::json) {
    out.world = value_or_throw(io::read_world_json(path));
  } else {
    ProbesFileInfo info;
    out.world = value_or_throw(read_probes_file(path, &info));
    out.info = std::move(info);
  }
  std::error_code ec;
  out.file_bytes = std::filesystem::file_size(path, ec);
  return out;
}

std::string vec_text(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", static_cast<double>(v.x), static_cast<double>(v.y),
                static_cast<double>(v.z));
  return buf;
}
ojson vec_json(const Vec3& v) { return ojson::array({v.x, v.y, v.z}); }

// ---------------------------------------------------------------------------------------------
// convert

struct ConvertOptions {
  std::string input, output, encoding;
};

void run_convert(const ConvertOptions& o) {
  const WorldFormat out_format = format_of(o.output);
  std::optional<ShEncoding> encoding;
  if (!o.encoding.empty()) {
    encoding = sh_encoding_from_string(o.encoding);
    if (!encoding) throw UsageError("--encoding must be float32, half or compact32");
    if (out_format != WorldFormat::probes) throw UsageError("--encoding applies to .probes output only");
  }
  const LoadedWorld in = load(o.input);
  if (in.format == WorldFormat::probes && out_format == WorldFormat::probes &&
      (!encoding || std::all_of(in.info->volume_encodings.begin(), in.info->volume_encodings.end(),
                                [&](ShEncoding e) { return e == *encoding; }))) {
    // Same encodings: copy the (just verified) bytes. Decoding and re-encoding a lossy encoding
    // is not guaranteed to give the same bytes back, and repeated conversions must not drift.
    const std::vector<std::uint8_t> bytes = value_or_throw(read_file(o.input));
    value_or_throw(write_file_atomic(o.output, bytes));
    std::printf("wrote %s (%zu bytes, %zu volumes, %zu probes, encodings kept, probe data copied)\n", o.output.c_str(),
                bytes.size(), in.world.volumes.size(), in.world.probe_count());
    return;
  }
  if (out_format == WorldFormat::json) {
    value_or_throw(io::write_world_json(o.output, in.world));
    std::printf("wrote %s (JSON, %zu volumes, %zu probes)\n", o.output.c_str(), in.world.volumes.size(),
                in.world.probe_count());
    return;
  }
  ProbesWriteOptions options;
  if (encoding) options.encoding = *encoding;
  const std::vector<std::uint8_t> bytes = value_or_throw(write_probes(in.world, options));
  value_or_throw(write_file_atomic(o.output, bytes));
  const std::string what = to_string(options.encoding);
  std::printf("wrote %s (%zu bytes, %zu volumes, %zu probes, %s)\n", o.output.c_str(), bytes.size(),
              in.world.volumes.size(), in.world.probe_count(), what.c_str());
}

// ---------------------------------------------------------------------------------------------
// inspect

struct InspectOptions {
  std::string input;
  bool json = false;
};

// The world's totals, over all volumes.
struct WorldSummary {
  std::size_t probes = 0, invalid = 0, lights = 0, probe_bytes = 0;
  std::map<std::string, std::size_t> volumes_per_encoding;
  Aabb bounds{};
};

ShEncoding volume_encoding(const LoadedWorld& in, std::size_t v) {
  return in.info ? in.info->volume_encodings[v] : ShEncoding::float32;
}

std::size_t invalid_probes(const ProbeVolume& vol) {
  return static_cast<std::size_t>(std::count(vol.validity.begin(), vol.validity.end(), std::uint8_t{0}));
}

WorldSummary summarise(const LoadedWorld& in) {
  const ProbeWorld& w = in.world;
  WorldSummary s;
  for (std::size_t v = 0; v < w.volumes.size(); ++v) {
    const ProbeVolume& vol = w.volumes[v];
    s.probes += vol.probes.size();
    s.invalid += invalid_probes(vol);
    s.lights += vol.overrides.size();
    const ShEncoding enc = volume_encoding(in, v);
    s.probe_bytes += vol.probes.size() * sh_encoded_size(enc);
    ++s.volumes_per_encoding[to_string(enc)];
    const Aabb a = world_aabb(vol.box);
    s.bounds = v == 0 ? a : Aabb{min(s.bounds.min, a.min), max(s.bounds.max, a.max)};
  }
  return s;
}

ojson volume_list_json(const LoadedWorld& in) {
  ojson vols = ojson::array();
  for (std::size_t v = 0; v < in.world.volumes.size(); ++v) {
    const ProbeVolume& vol = in.world.volumes[v];
    vols.push_back(
        {{"index", v},
         {"name", vol.name},
         {"centre", vec_json(vol.box.centre)},
         {"rotation", ojson::array({vol.box.rotation.x, vol.box.rotation.y, vol.box.rotation.z, vol.box.rotation.w})},
         {"half_extents", vec_json(vol.box.half_extents)},
         {"fade_distance", vec_json(vol.fade_distance)},
         {"density", ojson::array({vol.density.x, vol.density.y, vol.density.z})},
         {"probes", vol.probes.size()},
         {"invalid_probes", std::count(vol.validity.begin(), vol.validity.end(), std::uint8_t{0})},
         {"encoding", to_string(volume_encoding(in, v))},
         {"priority", vol.priority},
         {"environment_map", vol.environment_map},
         {"override_lights", vol.overrides.size()}});
  }
  return vols;
}

void print_inspect_json(const InspectOptions& o, const LoadedWorld& in, const WorldSummary& s,
                        const VolumeIndex& index) {
  const ProbeWorld& w = in.world;
  ojson j;
  j["file"] = o.input;
  j["file_bytes"] = in.file_bytes;
  j["format"] = in.format == WorldFormat::json ? "json" : "probes";
  if (in.info) j["version"] = in.info->version;
  j["volumes"] = w.volumes.size();
  j["probes"] = s.probes;
  j["valid_probes"] = s.probes - s.invalid;
  j["invalid_probes"] = s.invalid;
  j["probe_bytes"] = s.probe_bytes;
  j["volumes_per_encoding"] = s.volumes_per_encoding;
  j["environment_maps"] = w.environment_maps.size();
  j["override_lights"] = s.lights;
  if (!w.volumes.empty()) j["bounds"] = {{"min", vec_json(s.bounds.min)}, {"max", vec_json(s.bounds.max)}};
  j["settings"] = {{"time_averaging_half_life", w.settings.time_averaging_half_life},
                   {"validity_fade", w.settings.validity_fade},
                   {"global_environment_map", w.settings.global_environment_map}};
  j["index"] = {{"cell_size", index.cell_size()},
                {"cells", {index.cell_counts()[0], index.cell_counts()[1], index.cell_counts()[2]}},
                {"max_volumes_per_cell", index.max_candidates()},
                {"bytes", index.memory_bytes()}};
  if (in.info) {
    ojson sections = ojson::array();
    for (const auto& x : in.info->sections)
      sections.push_back({{"tag", x.tag}, {"offset", x.offset}, {"size", x.size}, {"crc32", x.crc}});
    j["sections"] = std::move(sections);
  }
  j["volume_list"] = volume_list_json(in);
  std::printf("%s\n", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
}

// The file, the totals, the settings, the index, the sections and the maps, one line each.
void print_inspect_header(const InspectOptions& o, const LoadedWorld& in, const WorldSummary& s,
                          const VolumeIndex& index) {
  const ProbeWorld& w = in.world;
  const auto env_name = [&](std::int32_t m) {
    return m == kNoEnvironmentMap
               ? std::string("none")
               : std::to_string(m) + " (" + w.environment_maps[static_cast<std::size_t>(m)].path + ")";
  };
  std::printf(
      "file:     %s (%ju bytes, %s)\n", o.input.c_str(), in.file_bytes,
      in.format == WorldFormat::json ? "JSON world" : (".probes version " + std::to_string(in.info->version)).c_str());
  std::printf("volumes:  %zu\n", w.volumes.size());
  std::printf("probes:   %zu (%zu valid, %zu invalid)\n", s.probes, s.probes - s.invalid, s.invalid);
  std::string encodings;
  for (const auto& [name, count] : s.volumes_per_encoding) {
    encodings += (encodings.empty() ? "" : ", ") + name + " x " + std::to_string(count);
  }
  std::printf("probe data: %zu bytes%s%s%s\n", s.probe_bytes, encodings.empty() ? "" : " (", encodings.c_str(),
              encodings.empty() ? "" : ")");
  std::printf("environment maps: %zu, override lights: %zu\n", w.environment_maps.size(), s.lights);
  if (!w.volumes.empty()) {
    std::printf("bounds:   min %s, max %s, size %s m\n", vec_text(s.bounds.min).c_str(), vec_text(s.bounds.max).c_str(),
                vec_text(s.bounds.size()).c_str());
  }
  std::printf("settings: time-averaging half-life %g s, validity fade %g, global environment map %s\n",
              static_cast<double>(w.settings.time_averaging_half_life), static_cast<double>(w.settings.validity_fade),
              env_name(w.settings.global_environment_map).c_str());
  std::printf("index:    %zu x %zu x %zu cells of %g m, at most %zu volumes per cell, %zu bytes\n",
              index.cell_counts()[0], index.cell_counts()[1], index.cell_counts()[2],
              static_cast<double>(index.cell_size()), index.max_candidates(), index.memory_bytes());
  if (in.info) {
    std::printf("sections:");
    for (const auto& x : in.info->sections)
      std::printf(" %s@%ju+%ju", x.tag.c_str(), static_cast<std::uintmax_t>(x.offset),
                  static_cast<std::uintmax_t>(x.size));
    std::printf("\n");
  }
  for (std::size_t k = 0; k < w.environment_maps.size(); ++k) {
    std::printf("env %zu:    %s, captured at %s\n", k, w.environment_maps[k].path.c_str(),
                vec_text(w.environment_maps[k].capture_position).c_str());
  }
}

void print_volume_table(const LoadedWorld& in) {
  const ProbeWorld& w = in.world;
  if (!w.volumes.empty()) {
    std::printf("\n%4s  %-20s %8s %-16s %8s %8s %-9s %4s %6s  %s\n", "#", "name", "priority", "density", "probes",
                "invalid", "encoding", "env", "lights", "centre / half extents");
  }
  for (std::size_t v = 0; v < w.volumes.size(); ++v) {
    const ProbeVolume& vol = w.volumes[v];
    const std::string density =
        std::to_string(vol.density.x) + "x" + std::to_string(vol.density.y) + "x" + std::to_string(vol.density.z);
    std::printf("%4zu  %-20s %8d %-16s %8zu %8zu %-9s %4d %6zu  %s / %s\n", v,
                vol.name.empty() ? "-" : vol.name.c_str(), vol.priority, density.c_str(), vol.probes.size(),
                invalid_probes(vol), to_string(volume_encoding(in, v)), vol.environment_map, vol.overrides.size(),
                vec_text(vol.box.centre).c_str(), vec_text(vol.box.half_extents).c_str());
  }
}

void run_inspect(const InspectOptions& o) {
  const LoadedWorld in = load(o.input);
  const WorldLookup lookup(in.world);
  const WorldSummary summary = summarise(in);
  if (o.json) {
    print_inspect_json(o, in, summary, lookup.index());
    return;
  }
  print_inspect_header(o, in, summary, lookup.index());
  print_volume_table(in);
}

// ---------------------------------------------------------------------------------------------
// sample

struct SampleOptions {
  std::string input;
  std::vector<float> point;   // 3
  std::vector<float> normal;  // 0 or 3
  bool json = false;
};

void run_sample(const SampleOptions& o) {
  const Vec3 p{o.point[0], o.point[1], o.point[2]};
  if (!is_finite(p)) throw UsageError("the point must be three finite numbers");
  if (!scene::within_world_limit(p)) throw UsageError(std::string("the point: ") + kOutsideWorld);
  std::optional<Vec3> n;
  if (!o.normal.empty()) {
    const Vec3 raw{o.normal[0], o.normal[1], o.normal[2]};
    if (!is_finite(raw) || !(length(raw) > 0.0f)) throw UsageError("--normal must be a non-zero direction");
    n = normalize(raw);
  }
  const LoadedWorld in = load(o.input);
  const ProbeWorld& w = in.world;
  const WorldLookup lookup(w);
  const SampleBreakdown b = lookup.explain(p);
  const RadianceSh& sh = b.sample.sh;
  const IrradianceSh irr = convolve_cosine(sh);
  auto name_of = [&](std::uint32_t v) { return w.volumes[v].name; };
  auto env_path = [&](std::int32_t m) {
    return m == kNoEnvironmentMap ? std::string() : w.environment_maps[static_cast<std::size_t>(m)].path;
  };

  if (o.json) {
    ojson j;
    j["point"] = vec_json(p);
    ojson vols = ojson::array();
    for (const auto& c : b.volumes) {
      vols.push_back({{"volume", c.volume},
                      {"name", name_of(c.volume)},
                      {"fade", c.fade},
                      {"validity", c.validity},
                      {"weight", c.weight},
                      {"share", c.effective},
                      {"environment_share", c.environment}});
    }
    j["volumes"] = std::move(vols);
    j["global_share"] = b.global_weight;
    ojson env = ojson::array();
    for (const auto& e : b.sample.environment.entries())
      env.push_back({{"map", e.map}, {"path", env_path(e.map)}, {"weight", e.weight}});
    j["environment"] = std::move(env);
    ojson coeffs = ojson::array();
    for (int i = 0; i < kShCoeffCount; ++i) coeffs.push_back(ojson::array({sh.at(0, i), sh.at(1, i), sh.at(2, i)}));
    j["sh_radiance_rgb"] = std::move(coeffs);
    if (n) {
      const Vec3 e = eval_irradiance(irr, *n);
      j["normal"] = vec_json(*n);
      j["irradiance"] = vec_json(e);
    }
    std::printf("%s\n", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    return;
  }
  std::printf("point %s\n", vec_text(p).c_str());
  if (b.volumes.empty()) std::printf("outside every volume\n");
  for (const auto& c : b.volumes) {
    std::printf("  volume %u%s%s%s: fade %.4f, validity %.4f, weight %.4f, share %.4f, environment share %.4f\n",
                c.volume, name_of(c.volume).empty() ? "" : " '", name_of(c.volume).c_str(),
                name_of(c.volume).empty() ? "" : "'", static_cast<double>(c.fade), static_cast<double>(c.validity),
                static_cast<double>(c.weight), static_cast<double>(c.effective), static_cast<double>(c.environment));
  }
  std::printf("  global probe: share %.4f\n", static_cast<double>(b.global_weight));
  std::printf("environment maps:");
  for (const auto& e : b.sample.environment.entries()) {
    std::printf(" %s %.4f",
                e.map == kNoEnvironmentMap ? "none" : (std::to_string(e.map) + " (" + env_path(e.map) + ")").c_str(),
                static_cast<double>(e.weight));
  }
  std::printf("\nradiance SH (R, G, B per coefficient):\n");
  for (int i = 0; i < kShCoeffCount; ++i) {
    std::printf("  %d: %12.6g %12.6g %12.6g\n", i, static_cast<double>(sh.at(0, i)), static_cast<double>(sh.at(1, i)),
                static_cast<double>(sh.at(2, i)));
  }
  if (n) {
    const Vec3 e = eval_irradiance(irr, *n);
    std::printf("irradiance at normal %s: %s\n", vec_text(*n).c_str(), vec_text(e).c_str());
  }
}

// ---------------------------------------------------------------------------------------------
// volumes render

struct RenderOptions {
  std::string input, output;
  int size = 1024;
  bool no_probes = false;
};

void run_render(const RenderOptions& o) {
  const std::string ext = lower_extension(o.output);
  if (ext != ".png") throw UsageError(o.output + ": the picture is written as PNG (use a .png name)");
  const LoadedWorld in = load(o.input);
  io::WorldPictureSettings settings;
  settings.max_size = o.size;
  settings.draw_probes = !o.no_probes;
  const io::WorldPicture pic = io::render_world_top_down(in.world, settings);
  value_or_throw(io::write_png(o.output, io::to_rgb8(pic.image)));
  std::printf("wrote %s (%d x %d, top-down: +X right, +Z down, %.3g m per pixel, grid every %g m%s)\n",
              o.output.c_str(), pic.image.width, pic.image.height, static_cast<double>(pic.metres_per_pixel),
              static_cast<double>(pic.grid_spacing),
              pic.probes_drawn ? ", probes: green valid, red invalid" : ", probes too dense to draw");
  if (pic.reduced) {
    std::printf("  (drawn smaller than --size %d: the volumes overlap too much to draw at that size quickly)\n",
                o.size);
  }
  for (std::size_t v = 0; v < in.world.volumes.size(); ++v) {
    const Vec3 c = pic.volume_colours[v];
    std::printf("  volume %zu%s%s%s: #%02x%02x%02x\n", v, in.world.volumes[v].name.empty() ? "" : " '",
                in.world.volumes[v].name.c_str(), in.world.volumes[v].name.empty() ? "" : "'",
                static_cast<unsigned>(std::lround(c.x * 255)), static_cast<unsigned>(std::lround(c.y * 255)),
                static_cast<unsigned>(std::lround(c.z * 255)));
  }
}

const CommandRegistration kWorldCommands(40, [](CLI::App& app, int& exit_code) {
  auto convert = std::make_shared<ConvertOptions>();
  CLI::App* convert_cmd = app.add_subcommand(
      "convert", "Convert a probe world between JSON (.json) and binary (.probes), or between .probes encodings");
  convert_cmd->add_option("input", convert->input, "world file: .json or .probes")->required();
  convert_cmd
      ->add_option("output", convert->output, "world file to write: .json or .probes (format from the extension)")
      ->required();
  convert_cmd->add_option(
      "--encoding", convert->encoding,
      "probe encoding of a .probes output: float32 (108 bytes), half (54) or compact32 (32); default: "
      "float32, or the input's (bytes copied) when converting .probes to .probes");
  convert_cmd->callback([convert, &exit_code]() {
    run_convert(*convert);
    exit_code = 0;
  });

  auto inspect = std::make_shared<InspectOptions>();
  CLI::App* inspect_cmd =
      app.add_subcommand("inspect", "Summarise a probe world: volumes, probes, bytes, encodings, validity, bounds");
  inspect_cmd->add_option("world", inspect->input, "world file: .probes or .json")->required();
  inspect_cmd->add_flag("--json", inspect->json, "print the summary as JSON");
  inspect_cmd->callback([inspect, &exit_code]() {
    run_inspect(*inspect);
    exit_code = 0;
  });

  auto sample = std::make_shared<SampleOptions>();
  CLI::App* sample_cmd = app.add_subcommand(
      "sample", "The lighting at a point of a probe world, and which volumes contributed with what weights");
  sample_cmd->add_option("world", sample->input, "world file: .probes or .json")->required();
  sample_cmd->add_option("point", sample->point, "X Y Z in metres (world frame)")->required()->expected(3);
  sample_cmd
      ->add_option("--normal", sample->normal, "NX NY NZ: also print the irradiance on a surface with this normal")
      ->expected(3);
  sample_cmd->add_flag("--json", sample->json, "print the result as JSON");
  sample_cmd->callback([sample, &exit_code]() {
    run_sample(*sample);
    exit_code = 0;
  });

  CLI::App* volumes_cmd = app.add_subcommand("volumes", "Probe-world volumes: pictures of the layout");
  volumes_cmd->require_subcommand(1);
  auto render = std::make_shared<RenderOptions>();
  CLI::App* render_cmd = volumes_cmd->add_subcommand(
      "render", "Draw a top-down picture of the volumes, their fade regions and probe validity");
  render_cmd->add_option("world", render->input, "world file: .probes or .json")->required();
  render_cmd->add_option("-o,--output", render->output, "picture to write (.png)")->required();
  render_cmd->add_option("--size", render->size, "pixels along the longer side (default 1024)")
      ->check(CLI::Range(16, 8192));
  render_cmd->add_flag("--no-probes", render->no_probes, "leave out the probe dots");
  render_cmd->callback([render, &exit_code]() {
    run_render(*render);
    exit_code = 0;
  });
});

}  // namespace
}  // namespace probekit::cli
