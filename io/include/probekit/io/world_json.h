// A probe world as JSON: for debugging, diffs and hand-made test worlds. The binary .probes
// file (probekit/runtime/format/probes_file.h) is what a game loads; the two carry the same data and
// `probekit convert` turns one into the other.
//
//   {
//     "format": "probekit.world", "version": 1,
//     "settings": {"time_averaging_half_life": 0.1, "validity_fade": 0.1, "global_environment_map": -1},
//     "global_probe": PROBE,
//     "environment_maps": [{"path": "env/tunnel.exr", "capture_position": [x, y, z]}, ...],
//     "volumes": [{
//       "name": "pit lane",                                  (optional, default "")
//       "centre": [x, y, z], "rotation": [x, y, z, w],       (rotation optional, default identity)
//       "half_extents": [x, y, z], "density": [nx, ny, nz], "fade_distance": [x, y, z],
//       "priority": 0, "environment_map": -1,                (optional, defaults shown)
//       "probes": [PROBE, ...]  or  {"fill": PROBE},         (x fastest, then y, then z)
//       "validity": [1, 0, ...],                             (optional, default all valid)
//       "overrides": {                                       (optional; each list optional)
//         "directional": [{"direction": [x, y, z], "illuminance": [r, g, b]}],
//         "ambient":     [{"radiance": [r, g, b]}],
//         "spheres":     [{"centre": [x, y, z], "radius": r, "radiance": [r, g, b]}],
//         "rectangles":  [{"centre": .., "half_u": .., "half_v": .., "radiance": .., "two_sided": false}]}
//     }, ...]
//   }
//
// PROBE is radiance SH as 9 [R, G, B] triples in index order i = l(l+1)+m: the layout of
// probekit/io/sh_json.h and of the oracle files, so a coefficients file's "sh_radiance_rgb" can
// be pasted in. Numbers are written with the shortest text that reads back to the same float,
// so JSON -> world -> JSON and world -> JSON -> world are exact.
//
// Reading is safe on untrusted text: malformed JSON, missing or unknown fields, wrong shapes,
// non-numbers, non-integers where integers are due, values out of float range, and every
// violation of validate_world are Errors naming the file and the field ("volumes[2].density").
// Sizes are checked before anything is allocated ({"fill": ...} is limited by max_probes).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/world/probe_world.h"

namespace probekit::io {

inline constexpr const char* kWorldJsonFormat = "probekit.world";
inline constexpr int kWorldJsonVersion = 1;

struct WorldJsonReadOptions {
  // The most probes the whole world may have (a small JSON with "fill" could otherwise ask
  // for gigabytes). 4M probes are 432 MiB in memory.
  std::size_t max_probes = std::size_t{1} << 22;
  // Files larger than this are refused before reading.
  std::size_t max_file_bytes = std::size_t{1} << 30;
};

// The document, keys in the order shown above.
nlohmann::ordered_json world_to_json(const ProbeWorld& world);

// The text of world_to_json: two-space indentation, but each probe, vector and validity list on
// one line so that diffs stay readable. Ends with a newline.
std::string world_to_json_text(const ProbeWorld& world);

// A parsed document (nlohmann::json; to read an ordered_json, parse its dump()).
Result<ProbeWorld> world_from_json(const nlohmann::json& json, std::string_view file = {},
                                   const WorldJsonReadOptions& options = {});
Result<ProbeWorld> parse_world_json(std::string_view text, std::string_view file = {},
                                    const WorldJsonReadOptions& options = {});
Result<ProbeWorld> read_world_json(const std::filesystem::path& path, const WorldJsonReadOptions& options = {});

// Writes world_to_json_text through a temporary file and a rename. Fails (writing nothing) if
// the world does not pass validate_world.
Status write_world_json(const std::filesystem::path& path, const ProbeWorld& world);

}  // namespace probekit::io
