// A top-down map of the track and its placed volumes, for docs/ and for a person checking the
// placement: the volume picture of io/world_picture.h (each volume in its own colour, fades,
// outlines, probes as dots when they are far enough apart) with the road's edges drawn over it
// (dark grey; tunnels in orange, the overpass road in white) and the garage marked in magenta.
// Same view as world_picture.h: looking down -Y, +X to the right, +Z down. Deterministic.
#pragma once

#include "probekit/io/world_picture.h"
#include "probekit/scene/track.h"
#include "probekit/scene/volume_placement.h"

namespace probekit::scene {

// The runtime world of the placement: every volume with zero-valued probes (all valid), the sky
// as global probe. What a baker fills in.
ProbeWorld placement_world(const VolumePlacement& placement);

// The map. max_size: pixels along the longer side (16..8192).
io::WorldPicture render_track_map(const TrackWorld& world, const VolumePlacement& placement, int max_size = 1024,
                                  bool draw_probes = true);

// The same map over any world of the track, e.g. the baked one, whose probes show their
// validity (red: invalid). settings as in world_picture.h; region gives a zoomed view.
io::WorldPicture render_track_map(const TrackWorld& track, const ProbeWorld& world,
                                  const io::WorldPictureSettings& settings);

}  // namespace probekit::scene
