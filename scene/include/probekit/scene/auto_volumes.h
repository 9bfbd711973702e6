// Automatic probe-volume placement for any scene: oriented boxes of probes over the places where
// dynamic objects go, written as the same VolumeDescription a user authors (and can edit in the
// sidecar, gltf_export.h volumes_sidecar_json). docs/auto-volumes.md explains the method and
// gives the figures on the test scenes.
//
// Method (from the scene's triangles alone, no ray tracer):
//  1. A heightfield: the scene's x-z extent (or the region's) cut into square cells of cell_m;
//     every triangle that is not a wall is sampled at the cell centres it covers (a triangle
//     smaller than a cell at its centroid). Per cell the samples are sorted by height and
//     samples within kLayerMerge of each other merged (a double-sided slab is one surface).
//  2. Floors: a merged sample is a floor when one of its triangles faces up within max_slope_deg
//     (double-sided materials: either side up) and the next surface above it is at least
//     agent_height_m higher (or there is none). The next surface is its ceiling; a floor whose
//     ceiling lies within roof_reach_m is roofed (interiors, tunnels, under bridges). Floors of
//     neighbouring cells connect when their heights differ by at most step_height_m; connected
//     pieces smaller than min_island_m2 (table tops, window sills) are dropped.
//  3. Boxes. Without hints (ground): a quadtree of square tiles from 8 tile_m down to tile_m;
//     a tile stays whole when it is open, flat (height range <= 1 m) and fully floored, else it
//     is split. The floors of a leaf are grouped by height (gaps larger than agent_height_m:
//     ground and a deck above it) and by roofed/open; each group gets an axis-aligned box over
//     its cells from band_low_m under its lowest floor to band_high_m above its highest (roofed:
//     capped ceiling_margin_m under the ceilings). With hints (follow): the followed floors are
//     cut into equal pieces of about segment_length_m of walking distance from one end (a
//     Dijkstra distance over connected floors of 8-neighbour cells; pieces at the same distance
//     but apart are kept apart), and each piece gets a box rotated to it: local z along the
//     piece's principal direction (for short, wide pieces the direction the distance grows
//     in), tilted to its mean slope, x across, y the normal of that. Along a path:
//     pieces of the polyline of segment_length_m, each box path_half_width_m to either side and
//     the height band above the surface under the path.
//  4. Probe density: open flat ground tiles kept whole use spacing_m times open_spacing_factor
//     times sqrt(tile size / tile_m) (x2 at tile_m, x5.7 at 8 tile_m: light varies slowly far
//     from geometry); a group whose layer reaches higher than near_height_m above its highest
//     floor is split into a fine layer near the surface (spacing_m across, spacing_up_m up)
//     and a coarser one above it (twice both); roofed groups use clearance / 3 (at least 0.5 m,
//     at most spacing_m). A probe budget grows every spacing (by the square root of the excess,
//     5 % to 2x a step) until the count fits.
//  5. Fades: each box as fitted is the INNER box (full weight); the volume adds fade_m on the
//     horizontal faces and fade_up_m on the top and bottom, so neighbours cross-fade where they
//     meet (as the track's chain does, volume_placement.h).
// Volumes are named by kind and number ("auto-ground-0017", "auto-interior-0002", "auto-road-
// 0003", "auto-tunnel-0001" for roofed road pieces, "auto-path-0004"); roofed kinds get
// interior_priority, so that they lie on top of open ones.
//
// Coverage: the target surface (the floors' triangles: followed ones with follow hints, all
// walkable ones without) is sampled about every cell_m (at most ~2 million points); a point
// counts when its cell holds an accepted floor at its height, and is covered when it lies inside
// the inner box of some volume. Path hints report the covered share of the path instead.
//
// Deterministic: a pure function of the scene and the settings. Not for untrusted settings
// without validate_auto_volume_settings (auto_place_volumes calls it).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/core/math.h"
#include "probekit/runtime/world/volume.h"
#include "probekit/scene/scene.h"
#include "probekit/scene/volume_description.h"

namespace probekit::scene {

struct AutoVolumeSettings {
  // What counts as a surface to cover.
  float max_slope_deg = 40.0f;  // walkable when the normal is within this of +Y, 0..89
  float agent_height_m = 1.8f;  // free height a floor needs above it, 0.1..50
  float step_height_m = 0.5f;   // neighbouring floors this close in height connect, 0.01..10
  float min_island_m2 = 4.0f;   // connected floor pieces smaller than this are dropped, >= 0
  float roof_reach_m = 12.0f;   // a surface this close above a floor roofs it, 0..1000
  float cell_m = 0.0f;          // heightfield cell; 0: 0.5 m, or coarser for big scenes (<= 4M cells)
  // The layer of probes above the surface: from band_low_m (negative: under it) to band_high_m.
  float band_low_m = -0.5f;       // -50..50
  float band_high_m = 4.0f;       // band_low_m + 0.2 .. 200
  float ceiling_margin_m = 0.1f;  // roofed boxes stop this far under the ceiling, 0..5
  float near_height_m = 2.0f;     // height of the fine layer above the surface, 0.2..200
  // Spacing, metres between probes.
  float spacing_m = 2.0f;            // across and along near geometry, 0.25..100
  float spacing_up_m = 1.25f;        // upwards in the fine layer, 0.25..100
  float open_spacing_factor = 2.0f;  // open flat ground tiles: spacing times this (and more, see 4.), 1..16
  // Box sizes and fades.
  float tile_m = 16.0f;            // smallest ground tile, 2..1000 (largest: 8 times this)
  float segment_length_m = 24.0f;  // length of a road or path piece, 2..1000
  float path_half_width_m = 4.0f;  // half width of path boxes, 0.1..1000
  float fade_m = 1.0f;             // fade width on the side faces, 0.05..50
  float fade_up_m = 0.5f;          // fade width on the top and bottom faces, 0.05..50
  std::int32_t interior_priority = 1;
  // Hints, each optional.
  std::optional<Aabb> region;       // only surfaces (and path points) inside it are placed
  std::vector<std::string> follow;  // mesh or material names (case-insensitive substrings)
  std::vector<Vec3> path;           // a polyline to place boxes along (at least 2 points)
  std::uint64_t probe_budget = 0;   // 0: none; else spacing grows until the count fits
};

// Checks every field; the Error's element names it ("spacing_m").
Status validate_auto_volume_settings(const AutoVolumeSettings& settings);

enum class AutoVolumeKind { ground, interior, road, tunnel, path };
const char* to_string(AutoVolumeKind kind);  // "ground", "interior", ...

struct AutoVolumeReport {
  double target_area_m2 = 0.0;   // the surface to cover (see above); path: metres of path
  double covered_area_m2 = 0.0;  // of it inside some inner box
  double dropped_area_m2 = 0.0;  // up-facing surface left out: no clearance, islands, outside the region
  std::size_t floors = 0;        // accepted heightfield floors
  std::size_t followed_meshes = 0;
  float cell_m = 0.0f;         // the heightfield cell used
  float spacing_scale = 1.0f;  // what the budget multiplied the spacings by
  double coverage() const { return target_area_m2 > 0.0 ? covered_area_m2 / target_area_m2 : 0.0; }
};

struct AutoVolumePlacement {
  std::vector<VolumeDescription> volumes;
  std::vector<AutoVolumeKind> kinds;  // one per volume
  AutoVolumeReport report;

  std::uint64_t probe_count() const;
  std::size_t count(AutoVolumeKind kind) const;
};

// Places the volumes. Errors: invalid settings (kind invalid_argument, file "auto volume
// settings"), a scene that breaks its invariants (validate_scene), follow names that match no mesh or material (the
// Error lists some names), a scene without a surface to cover, more than kMaxVolumes volumes, or a budget that even 50
// m spacing cannot meet. The Error's file is scene.source.
Result<AutoVolumePlacement> auto_place_volumes(const Scene& scene, const AutoVolumeSettings& settings = {});

// A path file: {"points": [[x, y, z], ...]} or a bare array of points, at least 2, each within
// the world limit (within_world_limit). Errors name the file and the element ("points[3]").
Result<std::vector<Vec3>> read_path_json(const std::filesystem::path& path);
Result<std::vector<Vec3>> read_path_json_from_memory(std::span<const std::uint8_t> bytes, const std::string& name);

// The scene's cameras' positions in file order (a camera path); fewer than 2 is an Error.
Result<std::vector<Vec3>> camera_path(const Scene& scene);

}  // namespace probekit::scene
