// Argument parsing shared by several subcommands (values CLI11 cannot check by itself).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "probekit/runtime/core/math.h"

namespace probekit::cli {

// What a point option beyond the world limit is told (scene::within_world_limit).
inline constexpr const char* kOutsideWorld = "each coordinate must be within 1e6 m of the origin";

// "X,Y,Z" as three finite numbers within the world limit (scene::within_world_limit), the bound
// of every point that reaches the tracer or the lookup; anything else is a UsageError naming
// `what` (the option).
Vec3 parse_point(const std::string& text, const std::string& what);

// "A,B,..." as exactly `count` finite numbers; anything else is a UsageError naming `what` and
// `form` (how the value is written, e.g. "LO,HI").
std::vector<float> parse_numbers(const std::string& text, std::size_t count, const std::string& what,
                                 const std::string& form);

// A path a command reads or writes, and what the user calls it in a message ("-o", "the scene").
struct NamedPath {
  std::string role;
  std::string path;  // empty: not given (skipped)
};

// Checks a command's outputs before it does its work:
//  - an output that exists and is not a regular file (a device node such as /dev/null, a FIFO, a
//    folder) is refused, a ToolError of kind io naming it (exit 3): it would be replaced by a
//    regular file (the writers refuse too; this finds it before a long bake);
//  - an output that is the same file as one of the inputs or as another output (bake t.glb -o
//    t.glb; --log equal to -o) is a UsageError (exit 2): the command would overwrite what it
//    reads, or one output the other. Files that exist are compared by identity
//    (std::filesystem::equivalent: links and other spellings of one file match); a path that
//    does not exist yet is compared by its absolute, normalised spelling;
//  - an output whose folder exists but refuses new files (read-only, no permission, a full or
//    read-only file system) is a ToolError of kind io, found by creating and removing a file
//    there, before the work rather than after it.
void check_outputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs);

// CLI::Range(lo, hi) that also refuses NaN and infinities (which every comparison of a plain
// range lets through): the check of every number option. A usage error, exit 2.
CLI::Validator finite_range(double lo, double hi);

// Makes an empty value of every option and positional argument of app and its subcommands
// (`--seed ''`, `--shard ''`, `sample '' 0 0`) a usage error naming the option: CLI11 assigns
// a number option's default (0) for an empty string, and the commands took an empty string as
// "not given". Flags are left alone. Call once, after every option is declared.
void refuse_empty_values(CLI::App& app);

// "WIDTHxHEIGHT", each 16 to 8192 (a picture or frame size); anything else is a UsageError naming
// `option`.
struct PixelSize {
  int width = 0, height = 0;
};
PixelSize parse_pixel_size(const std::string& text, const std::string& option);

// The file extension of path, lower case, with its dot (".png"); empty when there is none.
std::string lower_extension(const std::string& path);

}  // namespace probekit::cli
