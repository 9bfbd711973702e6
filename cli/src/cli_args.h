// Argument parsing shared by several subcommands (values CLI11 cannot check by itself).
#pragma once

#include <string>

#include "probekit/runtime/core/math.h"

namespace probekit::cli {

// "X,Y,Z" as three finite numbers; anything else is a UsageError naming `what` (the option).
Vec3 parse_point(const std::string& text, const std::string& what);

// The file extension of path, lower case, with its dot (".png"); empty when there is none.
std::string lower_extension(const std::string& path);

}  // namespace probekit::cli
