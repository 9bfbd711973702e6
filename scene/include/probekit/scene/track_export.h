// The track world as one .glb: its Scene with the placed volumes as node extras (so an artist
// can adjust them in Blender and bake again) and the sky in the scene's extras:
//   scenes[0].extras.probekit_sky = {"sun_direction": [x, y, z], "sun_colour": [r, g, b],
//     "sun_illuminance": E, "sky_radiance": [r, g, b], "ground_radiance": [r, g, b],
//     "global_probe": "sky"}
// (directions towards the sun, glTF frame; the same relative units as the scene's lights, see
// track.h). "global_probe": "sky" records that the world's global probe is the analytic sky
// (sky_global_probe) rather than a capture. Beside it, scenes[0].extras.probekit_track holds the
// road for anything that drives it: the centreline every ~4 m (kTrackRecordSpacing), the road
// width and the tunnels (Scene::track, written by export_glb, gltf_export.h). Byte-identical for
// identical inputs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "probekit/scene/scene.h"
#include "probekit/scene/track.h"
#include "probekit/scene/volume_placement.h"

namespace probekit::scene {

// The scene extras above, as JSON text.
std::string track_sky_extras_json(const TrackSky& sky);

// world.scene with placement.volumes as its volumes (what export_glb writes and the importer
// reads back).
Scene track_scene_with_volumes(const TrackWorld& world, const VolumePlacement& placement);

// export_glb of track_scene_with_volumes with the sky extras.
Result<std::vector<std::uint8_t>> export_track_glb(const TrackWorld& world, const VolumePlacement& placement);

}  // namespace probekit::scene
