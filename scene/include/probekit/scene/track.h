// The procedural race track: a deterministic, seeded world of the kind probekit is made for
// (a closed circuit of 0.4 to 8 km, mostly outdoors, thin and curvy), built directly as a
// flattened Scene (scene.h) that the baker ray-traces and that gltf_export.h writes as .glb.
// docs/track.md describes the generator with pictures.
//
// What is in it
//  - The road: a closed smooth centreline (a perturbed circle of control points through a
//    centripetal Catmull-Rom spline, resampled by arc length), with rolling elevation (grades
//    below about 5%), banking that follows the curvature (flat in tunnels), an asphalt surface
//    of road_width_m, concrete shoulders out to the barriers, and barriers on both sides.
//  - Terrain on both sides: a heightfield strip following the track, blending from the barrier
//    foot (cuttings and embankments) into rolling ground, plus a flat fallback ground under
//    everything, so no ray escapes below the horizon.
//  - At least one tunnel (walls, roof, lamps, an earth mound over it) and one overpass: a
//    separate, narrow crossing road on a bridge deck over the track, with ramps and pillars.
//  - Buildings, trees (a trunk and three crossed foliage cards with an alpha-tested MASK
//    material, so the baker's cut-out path is exercised), a grandstand, a paddock (a flat
//    concrete apron) with a small open garage, a start/finish gantry with emissive lights
//    (KHR_materials_emissive_strength), a sun (a directional light) and a sky description.
//
// Determinism: everything comes from TrackSettings, with random numbers from TrackRng
// (track_rng.h); no unordered containers, no threads. The same settings give the same Scene
// bit for bit, and therefore the same .glb bytes.
//
// Frame: glTF's (+Y up, metres). The start/finish line is at arc length 0; the road's
// tangent direction is the direction of travel. `right` is to the driver's right.
//
// Light units: the scene uses relative photometric units chosen so that glTF viewers show it
// well without exposure settings: the sun gives an illuminance of TrackSky::sun_illuminance
// (3 by default) on a surface facing it, the sky a radiance of about 0.25; multiply every light
// and emissive strength by the same factor (about 3e4) for physical lux. The probes are in the
// same units.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/types.h"
#include "probekit/runtime/world/volume.h"
#include "probekit/scene/scene.h"
#include "probekit/scene/track_centreline.h"

namespace probekit::scene {

inline constexpr float kMinTrackLength = 200.0f;    // metres
inline constexpr float kMaxTrackLength = 12000.0f;  // metres (tracks of up to 8 km are the supported range)

// The sample spacing of the centreline a track's Scene records (Scene::track, and so the .glb's
// extras.probekit_track), metres: the exact spacing is length / round(length / 4). The 4 m
// chords stay within about 2 / R metres (R the bend radius) of the generator's 0.5 m samples:
// 2.6 cm on the default 3 km lap, 9 cm on a 500 m one, a few millimetres vertically.
inline constexpr float kTrackRecordSpacing = 4.0f;

struct TrackSettings {
  float length_m = 3000.0f;  // centreline length in plan (the 3D length is a little longer)
  std::uint64_t seed = 1;
  float road_width_m = 12.0f;  // asphalt, edge to edge
  float shoulder_m = 1.5f;     // concrete from the asphalt edge to the barrier
  float barrier_height_m = 1.0f;
  float max_elevation_m = 10.0f;      // amplitude of the hills (the grade stays below ~5%)
  float max_bank_deg = 7.0f;          // banking in the tightest corners
  float terrain_width_m = 80.0f;      // terrain strip beyond each barrier (less inside small loops)
  float sample_step_m = 2.0f;         // mesh resolution along the road, 0.5..10
  float prop_density = 1.0f;          // scales the number of trees and buildings, 0..4
  float tunnel_height_m = 6.5f;       // road to tunnel roof
  float overpass_clearance_m = 7.5f;  // road to the bridge deck's top
  // Hard cases for the baker, each off by default (the track is then unchanged, byte for byte):
  //  - double_sided_deck: the road is a deck of deck_thickness_m, a closed solid (asphalt and
  //    shoulders on top, concrete sides, underside and ends, chunk by chunk) whose materials are
  //    all double-sided, as most exported scenes are: a probe inside it sees no back face.
  //  - open_tunnel: the tunnel is a thin double-sided shell standing in the open (no earth
  //    mound), its walls reaching from the flat ground to the roof, with no floor at road level:
  //    the road passes through it. Bright open air lies a few centimetres outside its walls.
  //  - bridge_over_water: at the lap's highest stretch the road crosses a basin on a bridge, over
  //    a blended (BLEND) double-sided water surface; the terrain beside the road falls to the
  //    basin's floor.
  bool double_sided_deck = false;
  float deck_thickness_m = 1.4f;  // 0.2..5
  bool open_tunnel = false;
  bool bridge_over_water = false;
};

// Checks every field (finite, in range); the Error names the field ("length_m").
Status validate_track_settings(const TrackSettings& settings);

// A tunnel: the road between s_begin and s_end (s_begin < s_end, no wrap) runs under a roof.
struct TrackTunnel {
  float s_begin = 0.0f;
  float s_end = 0.0f;
  float height = 0.0f;      // road surface to roof, metres
  float half_width = 0.0f;  // centreline to each wall, metres
};

// The overpass: a narrow crossing road on a bridge over the track at arc length s.
struct TrackOverpass {
  float s = 0.0f;
  Vec3 centre{};             // top of the deck above the track's centreline
  Vec3 direction{};          // unit, horizontal, along the crossing road (the track's flat_right there)
  float half_span = 0.0f;    // half length of the level deck, metres
  float ramp_length = 0.0f;  // each ramp, from the deck's end down to the ground
  float half_width = 0.0f;   // half width of the crossing road
  Vec3 ramp_end[2]{};        // where the two ramps meet the ground (- and + direction)
};

// The bridge of bridge_over_water: the road between s_begin and s_end (no wrap) crosses water.
struct TrackBridge {
  float s_begin = 0.0f;
  float s_end = 0.0f;
  float water_y = 0.0f;  // height of the water surface
};

// A flat area beside the track (the paddock: a level concrete apron following the curve) and
// the small open garage on it. Positions on the apron are frame(s).position +
// flat_right * side * (barrier offset + d) at the height of the barrier foot + 2 cm.
struct TrackPaddock {
  float s_begin = 0.0f, s_end = 0.0f;  // along the track
  int side = 1;                        // +1 right of the road, -1 left (always the infield)
  float d_begin = 0.0f, d_end = 0.0f;  // metres beyond the barrier line
  OrientedBox garage;                  // the garage's inside, floor to ceiling; open towards the track
};

// The sky and sun. The sky is a two-colour hemisphere (sky radiance above the horizon, ground
// radiance below), the sun a directional light of sun_illuminance towards sun_direction.
struct TrackSky {
  Vec3 sun_direction{0, 1, 0};  // unit, from the ground towards the sun
  Vec3 sun_colour{1.0f, 0.96f, 0.9f};
  float sun_illuminance = 3.0f;  // on a surface facing the sun (relative units, see top)
  Vec3 sky_radiance{0.20f, 0.26f, 0.36f};
  Vec3 ground_radiance{0.05f, 0.05f, 0.04f};
};

// The global probe of the sky: sh_hemisphere_light(+Y, sky, ground) plus the sun. It ignores
// every occluder, so it is what an object far from all volumes (in the open) should see.
RadianceSh sky_global_probe(const TrackSky& sky);

// Counts, for reports and tests.
struct TrackStats {
  std::size_t trees = 0;
  std::size_t buildings = 0;
  std::size_t grandstand_segments = 0;
  std::size_t gantry_lights = 0;
  std::size_t tunnel_lamps = 0;
};

struct TrackWorld {
  TrackSettings settings;
  TrackCentreline centreline;
  std::vector<TrackTunnel> tunnels;  // at least one, sorted by s_begin
  TrackOverpass overpass;
  TrackBridge bridge;  // all zero unless settings.bridge_over_water
  TrackPaddock paddock;
  TrackSky sky;
  TrackStats stats;
  // Meshes, materials, the foliage texture, the sun, and the track description (Scene::track:
  // the centreline resampled every ~kTrackRecordSpacing, the road width and the tunnels'
  // [s_begin, s_end], what the .glb records); no volumes (volume_placement.h).
  Scene scene;

  // True when arc length s lies in a tunnel.
  bool in_tunnel(float s) const;
  // True when arc length s lies on the bridge over water.
  bool on_bridge(float s) const { return bridge.s_end > bridge.s_begin && s >= bridge.s_begin && s <= bridge.s_end; }
};

// Builds the world. Errors only for invalid settings (validate_track_settings). Time and memory
// grow linearly with length / sample_step_m: about 0.1 s and 20 MB for the default 3 km.
Result<TrackWorld> generate_track(const TrackSettings& settings);

}  // namespace probekit::scene
