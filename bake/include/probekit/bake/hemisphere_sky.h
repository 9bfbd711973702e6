// Two-colour hemisphere skies: radiance `sky` above the horizon and `ground` below it, as the
// baker's Sky. This is the sky of the procedural track (scene/track.h TrackSky) and of any
// scene whose glTF carries scenes[i].extras.probekit_sky (scene.h SceneSky), so that
// `probekit bake track.glb` sees the light `probekit demo` sees. A sun is not part of it: those
// scenes carry the sun as a directional light, which the baker samples with shadow rays.
//
// Stored as a 64 x 32 lat-long environment image: the horizon falls on a row boundary, so both
// halves are exact and a bilinear lookup only blends within half a row (2.8 degrees) of it.
#pragma once

#include <string>

#include "probekit/bake/sky.h"
#include "probekit/scene/scene.h"
#include "probekit/scene/track.h"

namespace probekit::bake {

// Radiance in the scene's units (finite, >= 0: asserted). name appears in the bake log.
Sky hemisphere_sky(const Vec3& sky, const Vec3& ground, const std::string& name);

// The track's sky (its sun excluded, see above).
Sky track_sky(const scene::TrackSky& sky);

// The sky a scene file describes (SceneSky).
Sky scene_sky(const scene::SceneSky& sky);

}  // namespace probekit::bake
