// The procedural track's sky (scene/track.h TrackSky) as the baker's Sky: a two-colour
// hemisphere, sky_radiance above the horizon and ground_radiance below, stored as a small
// lat-long environment image. The sun is not part of it: the track's scene carries the sun as
// a directional light, which the baker samples with shadow rays.
//
// The image is 64 x 32: the horizon falls on a row boundary, so both halves are exact and a
// bilinear lookup only blends within half a row (2.8 degrees) of the horizon.
#pragma once

#include "probekit/bake/sky.h"
#include "probekit/scene/track.h"

namespace probekit::bake {

// The Sky of the track's TrackSky (its sun excluded, see above). Radiance in the track's units.
Sky track_sky(const scene::TrackSky& sky);

}  // namespace probekit::bake
