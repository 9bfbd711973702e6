// The bake log: a JSON record of one bake, for people, CI and dashboards.
//
//   {
//     "format": "probekit.bake_log", "version": 1,
//     "scene": "...", "volumes_file": "..." | null, "world": "...", "encoding": "float32",
//     "atlases": ["..."],
//     "settings": {"face_size", "samples_per_texel", "bounces", "russian_roulette_bounces",
//                  "sample_emitters", "include_direct", "seed", "threads", "back_face_threshold",
//                  "detect_solids", "solid_threshold", "enclosure_cells", "enclosed_share",
//                  "reach" (0 = automatic), "max_relocation", "survey_face_size", "relocate",
//                  "fill", "memory_limit_bytes", "global_probe": {"source", "point"?}, "sky"},
//     "threads_used": n,
//     "timings": {"setup_seconds", "capture_seconds", "repair_seconds", "bake_seconds",
//                 "write_seconds"},
//     "rays": {"closest_hit", "occlusion", "total", "per_second"},
//     "probes": {"total", "per_second", "captures", "relocation_surveys", "invalid_found",
//                "relocated", "filled", "unfilled"},
//     "lights": {"punctual_baked", "realtime_skipped", "emissive_triangles"},
//     "saturated_values": n,
//     "closed_solids": n (closed solids the inside-solid test looked for, validity.h),
//     "memory": {"estimate_bytes": {"world", "cubemaps", "embree", "workspaces", "total"},
//                "embree_bytes": n},
//     "volumes": [{"index"? (shards only), "name", "source", "density": [nx, ny, nz], "probes", "reach", "valid",
//                  "invalid": {"inside_geometry", "outside_world", "inside_solid", "enclosed",
//                              "total"}, "relocated",
//                  "filled", "unfilled"}],
//     "environment_maps": null (none were made: --no-envmaps) |
//       {"settings": {"face_size", "samples_per_texel", "prefilter_samples", "pixels": "half" |
//                     "float32", "global": "none" | "sky" | "point", "global_point"?},
//        "count", "rays", "seconds",
//        "maps": [{"index", "volume" (index, or null for the global map), "name" (the volume's,
//                  or "global"), "reference" (as stored in the world), "file" (as written),
//                  "capture_position": [x, y, z], "rays", "seconds", "bytes",
//                  "saturated_values"}]},
//     "lighting": {"sky" (auto | none | analytic | file), "sky_file" (absolute path, a file sky),
//                  "sky_intensity", "sky_rotation_degrees", "sun_elevation_degrees",
//                  "sun_azimuth_degrees", "turbidity", "sun_illuminance", "include_direct",
//                  "bounces", "russian_roulette_bounces", "sample_emitters"} (when the caller gave it),
//     "import": {"warnings" (count, those left unstored included), "kinds": [{"kind", "warnings",
//                "total"}], "list": [{"element", "message", "mesh"? (the imported mesh the element became)}],
//                "repairs": {"degenerate_triangles_dropped", "nonfinite_triangles_dropped",
//                "out_of_range_triangles_dropped", "normals_repaired", "primitives_skipped", "instances_expanded"}}
//                (when the caller gave the import report)
//   }
// "timings" then also holds "environment_map_seconds".
//
// The "lighting" record is what probekit verify, preview and the renderers read back
// (read_bake_lighting) so that they see the light the probes saw without being told again.
// Rays per second count every ray (closest hit and shadow) over the capture and repair time.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "probekit/bake/bake.h"
#include "probekit/bake/env_map.h"
#include "probekit/bake/sky.h"
#include "probekit/runtime/core/error.h"
#include "probekit/scene/scene.h"

namespace probekit::bake {

inline constexpr const char* kBakeLogFormat = "probekit.bake_log";
inline constexpr int kBakeLogVersion = 1;

// The light a bake saw, as the command line described it: the sky option and its parameters,
// and how light was transported (the bake's path settings and direct light).
struct BakeLighting {
  std::string sky = "auto";  // auto | none | analytic | file (then sky_file)
  std::string sky_file;      // the environment image, absolute
  float sky_intensity = 1.0f;
  float sky_rotation_degrees = 0.0f;
  AnalyticSkyParams analytic;  // its sky_intensity is sky_intensity
  bool include_direct = true;
  unsigned bounces = PathSettings{}.max_bounces;
  unsigned russian_roulette_bounces = PathSettings{}.russian_roulette_bounces;
  bool sample_emitters = true;
};

// The bake log beside a world: the world's path with the extension .bake.json (what probekit
// bake writes by default).
std::filesystem::path bake_log_path(const std::filesystem::path& world);

// The "lighting" record of the bake log at path. Errors: the file cannot be read, is not a bake
// log, or has no (or a malformed) lighting record (a log written before it was kept); safe on
// any bytes.
Result<BakeLighting> read_bake_lighting(const std::filesystem::path& path);

// One kind of import warning: warnings whose messages differ only in their numbers ("3
// degenerate triangles dropped ..." and "12 degenerate ..." are one kind), with how many there
// are and the sum of the first number of each (the triangles dropped over all meshes).
struct ImportWarningKind {
  std::string kind;  // the message with each number written as #
  std::size_t warnings = 0;
  std::uint64_t total = 0;
};

// The stored warnings of report grouped by kind, in order of first appearance.
std::vector<ImportWarningKind> import_warning_kinds(const scene::ImportReport& report);

// The name of the first mesh of scene imported from a warning's element (a mesh's source starts
// with it); empty when none is (the element is not a mesh's, or nothing of it was left).
std::string mesh_of_warning(const scene::Scene& scene, const scene::ImportWarning& warning);

// What the caller did around bake(): the files involved and the time spent writing.
struct BakeLogContext {
  std::string scene;
  std::optional<std::string> volumes_file;
  std::string world;
  std::string encoding = "float32";
  std::vector<std::string> atlases;
  double write_seconds = 0.0;
  // Empty, or the world index of each volume of the report (a shard bakes some of the world's
  // volumes, shard.h); each volume's record then carries "index", and map records name volumes
  // by world index.
  std::vector<std::uint64_t> volume_indices;
  // The environment maps made after the bake (env_map.h), or null when none were asked for.
  const EnvMapBakeReport* environment_maps = nullptr;
  EnvMapBakeSettings environment_map_settings;
  // The light the bake saw (the "lighting" record, whose path settings the writer takes from the
  // bake's settings), and the imported scene whose report is logged ("import"); each left out
  // when null.
  const BakeLighting* lighting = nullptr;
  const scene::Scene* imported = nullptr;
};

// The log text (pretty-printed, newline at the end).
std::string bake_log_json(const BakeReport& report, const BakeSettings& settings, const BakeLogContext& context);

// Writes the log through a temporary file and a rename.
Status write_bake_log(const std::filesystem::path& path, const BakeReport& report, const BakeSettings& settings,
                      const BakeLogContext& context);

}  // namespace probekit::bake
