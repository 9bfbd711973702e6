// Artist light rigs: a JSON description of distant lights that becomes the global probe.
//
//   {
//     "version": 1,                                        (optional)
//     "directional": [ {"direction": [x, y, z],           towards the light, any length > 0
//                       "illuminance": [r, g, b] or e} ], lux on a surface facing it
//     "ambient":     [ {"radiance": [r, g, b] or l} ],     uniform radiance from every direction
//     "hemisphere":  [ {"up": [x, y, z], "sky": [r, g, b] or l, "ground": [r, g, b] or l} ]
//   }
// Every key is optional; unknown keys are errors (a misspelt key must not be silently ignored).
// Numbers must be finite; colours may be negative (an artist's tool, as lighting overrides).
// Each light becomes exact L2 SH with sh/lights.h (a directional light is the delta E Y_i(d)).
//
// Parsing is strict and safe on untrusted text: every problem is an Error naming the file and
// the element ("directional[1].illuminance").
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/sh/types.h"

namespace probekit::bake {

// The SH of the rig described by text; name is used in errors.
Result<RadianceSh> parse_light_rig(std::string_view text, const std::string& name);

// Reads a file (at most 16 MiB) and parses it.
Result<RadianceSh> read_light_rig(const std::filesystem::path& path);

}  // namespace probekit::bake
