// Automatic probe-volume placement along the procedural track (track.h): the volumes an artist
// would otherwise place by hand, written as glTF node extras (gltf_export.h) so that they can
// be adjusted in Blender and baked again. docs/track.md explains the defaults.
//
// What is placed
//  - The road chain: the lap is cut into segments of about segment_length_m (cut also at every
//    tunnel mouth, so a volume is either in a tunnel or outside). Each segment gets an oriented
//    box rotated to the road at the segment's middle (local x across the road, y the road's
//    normal, z along it). Its INNER box is the tightest box, in that frame, around the road
//    surface of the segment from barrier to barrier plus side_margin_m, from below_m under the
//    surface to height_m above it (sampled every 0.5 m along the road, plus 5 cm): so every
//    drivable point, and the space a car occupies above it, is at full weight in some volume.
//    The OUTER box (the volume) adds the fade widths on every face, so each volume reaches
//    fade_along_m into its neighbours and the pair cross-fades there (volume fade weights,
//    world/volume.h). Probes per axis come from the spacings over the outer box (n =
//    round(2 h / s) + 1, volume_description.h).
//  - Tunnel segments are the same boxes with priority tunnel_priority (on top of what reaches
//    in from outside) and an environment map captured at the box centre: reflections inside a
//    tunnel must not show the sky.
//  - The overpass road: three 1D volumes (density 1 x 1 x n), one on the deck and one along
//    each ramp (tilted to its slope): a narrow road needs probes along it, not across it.
//  - The paddock: one 2D volume (n x 1 x n, a sheet at car height), a flat area where height
//    does not matter.
//  - The garage: one point volume (1 x 1 x 1) filling its inside, priority on top of the sheet.
//  - The global probe: the sky (sky_global_probe in track.h: a two-colour hemisphere and the
//    sun, no occlusion). The baker may capture its own from the sky; this is the analytic one
//    the placement records.
// Deterministic: a pure function of the world and the settings.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/sh/types.h"
#include "probekit/scene/track.h"
#include "probekit/scene/volume_description.h"

namespace probekit::scene {

struct VolumePlacementSettings {
  float segment_length_m = 40.0f;  // target inner length of a road volume, 5..500
  // Probe spacing of the road chain (docs/track.md: the interpolated irradiance error along the
  // road stays below a few percent at these), metres, each 0.25..50.
  float spacing_across_m = 4.0f;
  float spacing_up_m = 3.0f;
  float spacing_along_m = 4.0f;
  float height_m = 5.0f;       // above the road surface (a car and its reflections)
  float below_m = 0.5f;        // under the road surface
  float side_margin_m = 0.5f;  // beyond the barriers
  float fade_along_m = 4.0f;   // fade widths of the road chain, each 0.05..50
  float fade_across_m = 1.0f;
  float fade_up_m = 1.0f;
  std::int32_t tunnel_priority = 1;
  bool tunnel_environment_maps = true;
  bool overpass_lines = true;  // 1D volumes on the overpass road
  bool paddock_sheet = true;   // 2D volume over the paddock
  bool garage_point = true;    // point volume in the garage
};

// Checks every field; the Error names it ("spacing_along_m").
Status validate_volume_placement_settings(const VolumePlacementSettings& settings);

enum class PlacedVolumeKind { road, tunnel, overpass_line, paddock_sheet, garage_point };
const char* to_string(PlacedVolumeKind kind);  // "road", "tunnel", ...

struct VolumePlacement {
  std::vector<VolumeDescription> volumes;
  std::vector<PlacedVolumeKind> kinds;  // one per volume
  std::vector<float> segment_starts;    // arc length where each road/tunnel volume's segment begins
  RadianceSh global_probe{};            // the sky (see above)

  std::uint64_t probe_count() const;
  std::size_t count(PlacedVolumeKind kind) const;
};

// Places the volumes. Errors only for invalid settings.
Result<VolumePlacement> place_volumes(const TrackWorld& world, const VolumePlacementSettings& settings = {});

// True when p lies in the volume's inner box (the box shrunk by its fade widths), with
// `tolerance` metres of slack on every face.
bool inside_inner_box(const VolumeDescription& volume, const Vec3& p, float tolerance = 0.0f);

}  // namespace probekit::scene
