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
//                  "saturated_values"}]}
//   }
// "timings" then also holds "environment_map_seconds".
// Rays per second count every ray (closest hit and shadow) over the capture and repair time.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "probekit/bake/bake.h"
#include "probekit/bake/env_map.h"
#include "probekit/runtime/core/error.h"

namespace probekit::bake {

inline constexpr const char* kBakeLogFormat = "probekit.bake_log";
inline constexpr int kBakeLogVersion = 1;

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
};

// The log text (pretty-printed, newline at the end).
std::string bake_log_json(const BakeReport& report, const BakeSettings& settings, const BakeLogContext& context);

// Writes the log through a temporary file and a rename.
Status write_bake_log(const std::filesystem::path& path, const BakeReport& report, const BakeSettings& settings,
                      const BakeLogContext& context);

}  // namespace probekit::bake
