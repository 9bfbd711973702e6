// The bake log JSON (bake_log.h), through nlohmann-json.
#include "probekit/bake/bake_log.h"

#include <cctype>
#include <cmath>
#include <map>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"

namespace probekit::bake {

namespace {

using nlohmann::ordered_json;

const char* global_source_name(GlobalProbeSource s) {
  switch (s) {
    case GlobalProbeSource::sky: return "sky";
    case GlobalProbeSource::light_rig: return "light_rig";
    case GlobalProbeSource::point: return "point";
  }
  return "sky";
}

const char* global_envmap_name(GlobalEnvMapSource s) {
  switch (s) {
    case GlobalEnvMapSource::none: return "none";
    case GlobalEnvMapSource::sky: return "sky";
    case GlobalEnvMapSource::point: return "point";
  }
  return "none";
}

ordered_json settings_json(const BakeReport& r, const BakeSettings& s) {
  ordered_json settings;
  settings["face_size"] = s.capture.face_size;
  settings["samples_per_texel"] = s.capture.samples_per_texel;
  settings["bounces"] = s.path.max_bounces;
  settings["russian_roulette_bounces"] = s.path.russian_roulette_bounces;
  settings["sample_emitters"] = s.path.sample_emitters;
  settings["include_direct"] = s.capture.include_direct;
  settings["seed"] = s.seed;
  settings["threads"] = s.threads;
  settings["back_face_threshold"] = s.validity.back_face_threshold;
  settings["detect_solids"] = s.validity.detect_solids;
  settings["solid_threshold"] = s.validity.solid_threshold;
  settings["enclosure_cells"] = s.validity.enclosure_cells;
  settings["enclosed_share"] = s.validity.enclosed_share;
  settings["reach"] = s.validity.reach;
  settings["max_relocation"] = s.validity.max_relocation;
  settings["survey_face_size"] = s.validity.survey_face_size;
  settings["relocate"] = s.validity.relocate;
  settings["fill"] = s.validity.fill;
  settings["visibility"] = s.visibility;
  settings["memory_limit_bytes"] = s.memory_limit_bytes;
  ordered_json global;
  global["source"] = global_source_name(s.global.source);
  if (s.global.source == GlobalProbeSource::point)
    global["point"] = {s.global.point.x, s.global.point.y, s.global.point.z};
  settings["global_probe"] = global;
  settings["sky"] = r.sky;
  return settings;
}

// Timings, rays, probe totals, lights, saturation and memory, after the settings.
void add_totals(ordered_json& j, const BakeReport& r, const BakeLogContext& c) {
  j["timings"] = {{"setup_seconds", r.setup_seconds},
                  {"capture_seconds", r.capture_seconds},
                  {"repair_seconds", r.repair_seconds},
                  {"visibility_seconds", r.visibility_seconds},
                  {"bake_seconds", r.total_seconds},
                  {"write_seconds", c.write_seconds}};
  j["rays"] = {{"closest_hit", r.rays.intersect},
               {"occlusion", r.rays.occlusion},
               {"total", r.rays.total()},
               {"per_second", r.rays_per_second()}};
  std::uint64_t found = 0, relocated = 0, filled = 0, unfilled = 0;
  for (const VolumeReport& v : r.volumes) {
    found += v.invalid_found();
    relocated += v.relocated;
    filled += v.filled;
    unfilled += v.unfilled;
  }
  j["probes"] = {{"total", r.probes},      {"per_second", r.probes_per_second()},
                 {"captures", r.captures}, {"relocation_surveys", r.surveys},
                 {"invalid_found", found}, {"relocated", relocated},
                 {"filled", filled},       {"unfilled", unfilled}};
  j["lights"] = {{"punctual_baked", r.punctual_lights},
                 {"realtime_skipped", r.realtime_lights_skipped},
                 {"emissive_triangles", r.emissive_triangles}};
  j["saturated_values"] = r.saturated_values;
  j["closed_solids"] = r.closed_solids;
  j["memory"] = {{"estimate_bytes",
                  {{"world", r.memory.world_bytes},
                   {"cubemaps", r.memory.cubemap_bytes},
                   {"embree", r.memory.embree_bytes},
                   {"workspaces", r.memory.workspace_bytes},
                   {"total", r.memory.total()}}},
                 {"embree_bytes", r.embree_bytes}};
}

ordered_json volumes_json(const BakeReport& r, const BakeLogContext& c) {
  ordered_json volumes = ordered_json::array();
  for (std::size_t k = 0; k < r.volumes.size(); ++k) {
    const VolumeReport& v = r.volumes[k];
    ordered_json o;
    if (!c.volume_indices.empty()) o["index"] = k < c.volume_indices.size() ? c.volume_indices[k] : 0;
    o["name"] = v.name;
    o["source"] = v.source;
    o["density"] = {v.density.x, v.density.y, v.density.z};
    o["probes"] = v.probes;
    o["reach"] = v.reach;
    o["valid"] = v.valid;
    o["invalid"] = {{"inside_geometry", v.inside_geometry},
                    {"outside_world", v.outside_world},
                    {"inside_solid", v.inside_solid},
                    {"enclosed", v.enclosed},
                    {"total", v.invalid_found()}};
    o["relocated"] = v.relocated;
    o["filled"] = v.filled;
    o["unfilled"] = v.unfilled;
    volumes.push_back(o);
  }
  return volumes;
}

ordered_json envmap_settings_json(const EnvMapBakeSettings& es) {
  ordered_json msettings;
  msettings["face_size"] = es.map.face_size;
  msettings["samples_per_texel"] = es.map.samples_per_texel;
  msettings["prefilter_samples"] = es.map.prefilter.samples;
  msettings["pixels"] = es.map.pixel_type == io::ExrPixelType::float32 ? "float32" : "half";
  msettings["global"] = global_envmap_name(es.global);
  if (es.global == GlobalEnvMapSource::point)
    msettings["global_point"] = {es.global_point.x, es.global_point.y, es.global_point.z};
  return msettings;
}

// The name of the volume a map belongs to ("global" for the global map); the report's volumes
// are named by world index when the bake was a shard's.
std::string map_volume_name(const EnvMapRecord& m, const BakeReport& r, const BakeLogContext& c) {
  if (m.volume < 0) return "global";
  const auto world_index = static_cast<std::uint64_t>(m.volume);
  std::string name;
  for (std::size_t k = 0; k < r.volumes.size(); ++k) {
    const std::uint64_t index =
        c.volume_indices.empty() ? k : (k < c.volume_indices.size() ? c.volume_indices[k] : ~0ull);
    if (index == world_index) name = r.volumes[k].name;
  }
  return name;
}

ordered_json envmaps_json(const BakeReport& r, const BakeLogContext& c) {
  const EnvMapBakeReport& e = *c.environment_maps;
  ordered_json maps;
  maps["settings"] = envmap_settings_json(c.environment_map_settings);
  maps["count"] = e.maps.size();
  maps["rays"] = e.rays.total();
  maps["seconds"] = e.seconds;
  ordered_json list = ordered_json::array();
  for (const EnvMapRecord& m : e.maps) {
    ordered_json o;
    o["index"] = m.index;
    o["volume"] = m.volume < 0 ? ordered_json(nullptr) : ordered_json(m.volume);
    o["name"] = map_volume_name(m, r, c);
    o["reference"] = m.reference;
    o["file"] = m.file.string();
    o["capture_position"] = {m.capture_position.x, m.capture_position.y, m.capture_position.z};
    o["rays"] = m.rays.total();
    o["seconds"] = m.seconds;
    o["bytes"] = m.write.bytes;
    o["saturated_values"] = m.write.saturated_values;
    list.push_back(o);
  }
  maps["maps"] = list;
  return maps;
}

ordered_json lighting_json(const BakeLighting& l, const BakeSettings& s) {
  ordered_json o;
  o["sky"] = l.sky;
  if (l.sky == "file") o["sky_file"] = l.sky_file;
  o["sky_intensity"] = l.sky_intensity;
  o["sky_rotation_degrees"] = l.sky_rotation_degrees;
  o["sun_elevation_degrees"] = l.analytic.sun_elevation_degrees;
  o["sun_azimuth_degrees"] = l.analytic.sun_azimuth_degrees;
  o["turbidity"] = l.analytic.turbidity;
  o["sun_illuminance"] = l.analytic.sun_illuminance;
  o["include_direct"] = s.capture.include_direct;
  o["bounces"] = s.path.max_bounces;
  o["russian_roulette_bounces"] = s.path.russian_roulette_bounces;
  o["sample_emitters"] = s.path.sample_emitters;
  return o;
}

ordered_json import_json(const scene::Scene& scene) {
  const scene::ImportReport& r = scene.report;
  ordered_json o;
  o["warnings"] = r.warning_count();
  ordered_json kinds = ordered_json::array();
  for (const ImportWarningKind& k : import_warning_kinds(r))
    kinds.push_back({{"kind", k.kind}, {"warnings", k.warnings}, {"total", k.total}});
  o["kinds"] = kinds;
  ordered_json list = ordered_json::array();
  for (const scene::ImportWarning& w : r.warnings) {
    ordered_json entry{{"element", w.element}, {"message", w.message}};
    if (const std::string mesh = mesh_of_warning(scene, w); !mesh.empty()) entry["mesh"] = mesh;
    list.push_back(entry);
  }
  o["list"] = list;
  o["repairs"] = {{"degenerate_triangles_dropped", r.degenerate_triangles_dropped},
                  {"nonfinite_triangles_dropped", r.nonfinite_triangles_dropped},
                  {"out_of_range_triangles_dropped", r.out_of_range_triangles_dropped},
                  {"normals_repaired", r.normals_repaired},
                  {"primitives_skipped", r.primitives_skipped},
                  {"instances_expanded", r.instances_expanded}};
  return o;
}

// The message with every run of digits written as #, and the value of the first run.
std::string warning_kind(const std::string& message, std::uint64_t& first_number) {
  std::string kind;
  bool seen = false;
  for (std::size_t i = 0; i < message.size();) {
    if (std::isdigit(static_cast<unsigned char>(message[i])) == 0) {
      kind += message[i++];
      continue;
    }
    std::uint64_t value = 0;
    while (i < message.size() && std::isdigit(static_cast<unsigned char>(message[i])) != 0) {
      if (value < (~0ull - 9) / 10) value = value * 10 + static_cast<std::uint64_t>(message[i] - '0');
      ++i;
    }
    if (!seen) first_number = value;
    seen = true;
    kind += '#';
  }
  if (!seen) first_number = 1;  // a warning without a number counts once
  return kind;
}

template <class T>
bool read_number(const ordered_json& j, const char* key, T& out) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return false;
  const double v = it->get<double>();
  if (!std::isfinite(v)) return false;
  if constexpr (std::is_unsigned_v<T>) {
    if (v < 0.0 || v > 1e6 || v != std::floor(v)) return false;
  }
  out = static_cast<T>(v);
  return true;
}

bool read_flag(const ordered_json& j, const char* key, bool& out) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_boolean()) return false;
  out = it->get<bool>();
  return true;
}

bool read_lighting_record(const ordered_json& o, BakeLighting& l) {
  if (!o.is_object()) return false;
  const auto sky = o.find("sky");
  if (sky == o.end() || !sky->is_string()) return false;
  l.sky = sky->get<std::string>();
  if (l.sky != "auto" && l.sky != "none" && l.sky != "analytic" && l.sky != "file") return false;
  if (l.sky == "file") {
    const auto file = o.find("sky_file");
    if (file == o.end() || !file->is_string() || file->get<std::string>().empty()) return false;
    l.sky_file = file->get<std::string>();
  }
  return read_number(o, "sky_intensity", l.sky_intensity) &&
         read_number(o, "sky_rotation_degrees", l.sky_rotation_degrees) &&
         read_number(o, "sun_elevation_degrees", l.analytic.sun_elevation_degrees) &&
         read_number(o, "sun_azimuth_degrees", l.analytic.sun_azimuth_degrees) &&
         read_number(o, "turbidity", l.analytic.turbidity) &&
         read_number(o, "sun_illuminance", l.analytic.sun_illuminance) &&
         read_flag(o, "include_direct", l.include_direct) && read_number(o, "bounces", l.bounces) &&
         read_number(o, "russian_roulette_bounces", l.russian_roulette_bounces) &&
         read_flag(o, "sample_emitters", l.sample_emitters);
}

}  // namespace

std::filesystem::path bake_log_path(const std::filesystem::path& world) {
  return std::filesystem::path(world).replace_extension(".bake.json");
}

Result<BakeLighting> read_bake_lighting(const std::filesystem::path& path) {
  auto bytes = read_file(path, std::size_t{64} << 20);  // a log is kilobytes; a huge file is not one
  if (!bytes.ok()) return bytes.error();
  const std::string_view text(reinterpret_cast<const char*>(bytes->data()), bytes->size());
  const ordered_json j = ordered_json::parse(text, nullptr, false);
  const bool is_log = !j.is_discarded() && j.is_object() && j.contains("format") && j["format"].is_string() &&
                      j["format"].get<std::string>() == kBakeLogFormat;
  if (!is_log) return Error{path.string(), "format", "is not a probekit bake log"};
  const auto record = j.find("lighting");
  if (record == j.end()) return Error{path.string(), "lighting", "records no lighting (an older bake log)"};
  BakeLighting lighting;
  if (!read_lighting_record(*record, lighting))
    return Error{path.string(), "lighting", "the lighting record is malformed"};
  lighting.analytic.sky_intensity = lighting.sky_intensity;
  return lighting;
}

std::vector<ImportWarningKind> import_warning_kinds(const scene::ImportReport& report) {
  std::vector<ImportWarningKind> kinds;
  std::map<std::string, std::size_t> index;
  for (const scene::ImportWarning& w : report.warnings) {
    std::uint64_t number = 0;
    std::string kind = warning_kind(w.message, number);
    auto [it, added] = index.emplace(kind, kinds.size());
    if (added) kinds.push_back({std::move(kind), 0, 0});
    ImportWarningKind& k = kinds[it->second];
    ++k.warnings;
    k.total += number;
  }
  return kinds;
}

std::string mesh_of_warning(const scene::Scene& scene, const scene::ImportWarning& warning) {
  if (warning.element.empty()) return {};
  for (const scene::Mesh& m : scene.meshes) {
    const std::string& source = m.source;
    if (source.rfind(warning.element, 0) == 0 &&
        (source.size() == warning.element.size() || source[warning.element.size()] == ' '))
      return m.name;
  }
  return {};
}

std::string bake_log_json(const BakeReport& r, const BakeSettings& s, const BakeLogContext& c) {
  ordered_json j;
  j["format"] = kBakeLogFormat;
  j["version"] = kBakeLogVersion;
  j["scene"] = c.scene;
  j["volumes_file"] = c.volumes_file ? ordered_json(*c.volumes_file) : ordered_json(nullptr);
  j["world"] = c.world;
  j["encoding"] = c.encoding;
  j["atlases"] = c.atlases;
  j["settings"] = settings_json(r, s);
  j["threads_used"] = r.threads;
  add_totals(j, r, c);
  j["volumes"] = volumes_json(r, c);
  if (c.environment_maps == nullptr) {
    j["environment_maps"] = nullptr;
  } else {
    j["environment_maps"] = envmaps_json(r, c);
    j["timings"]["environment_map_seconds"] = c.environment_maps->seconds;
  }
  if (c.lighting != nullptr) j["lighting"] = lighting_json(*c.lighting, s);
  if (c.imported != nullptr) j["import"] = import_json(*c.imported);
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

Status write_bake_log(const std::filesystem::path& path, const BakeReport& report, const BakeSettings& settings,
                      const BakeLogContext& context) {
  return write_file_atomic(path, bake_log_json(report, settings, context));
}

}  // namespace probekit::bake
