// Argument parsing shared by several subcommands (values CLI11 cannot check by itself).
#pragma once

#include <string>

#include "probekit/runtime/core/math.h"

namespace probekit::cli {

// What a point option beyond the world limit is told (scene::within_world_limit).
inline constexpr const char* kOutsideWorld = "each coordinate must be within 1e6 m of the origin";

// "X,Y,Z" as three finite numbers within the world limit (scene::within_world_limit), the bound
// of every point that reaches the tracer or the lookup; anything else is a UsageError naming
// `what` (the option).
Vec3 parse_point(const std::string& text, const std::string& what);

// The file extension of path, lower case, with its dot (".png"); empty when there is none.
std::string lower_extension(const std::string& path);

}  // namespace probekit::cli
