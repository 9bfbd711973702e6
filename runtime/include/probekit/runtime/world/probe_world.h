// The probe world: everything a game needs to light dynamic objects from baked probes.
//
// A world is a global probe (the lighting outside every volume), a list of volumes
// (world/volume.h), a list of environment maps (references to cubemaps with their capture
// positions) and world settings. It is plain data; build the lookup structure from it with
// WorldLookup (world/lookup.h). Read and write it with format/probes_file.h (binary, for the game) or
// probekit/io/world_json.h (JSON, for people and tests).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/sh/types.h"
#include "probekit/runtime/world/volume.h"

namespace probekit {

// A reflection cubemap: a relative path (forward slashes, from the folder of the world file) to
// an EXR cubemap, and the point it was captured from (for parallax correction by the renderer).
struct EnvironmentMap {
  std::string path;
  Vec3 capture_position{};
  friend bool operator==(const EnvironmentMap&, const EnvironmentMap&) = default;
};

struct WorldSettings {
  // Time averaging (world/time_averaging.h): after `half_life` seconds an object's lighting has moved
  // half way to a new target. 0 disables averaging.
  float time_averaging_half_life = 0.1f;
  // Invalid probes (world/lookup.h): where the valid probes of a cell carry less than this
  // fraction of the trilinear weight, the volume fades out towards what lies beneath, in
  // proportion. In (0, 1]; small values keep more of the volume, any value keeps it continuous.
  float validity_fade = 0.1f;
  // The environment map used outside every volume that names one, or kNoEnvironmentMap.
  std::int32_t global_environment_map = kNoEnvironmentMap;
  friend constexpr bool operator==(const WorldSettings&, const WorldSettings&) = default;
};

struct ProbeWorld {
  WorldSettings settings;
  RadianceSh global_probe{};  // lighting outside all volumes
  std::vector<ProbeVolume> volumes;
  std::vector<EnvironmentMap> environment_maps;

  std::size_t probe_count() const;
};

// Limits that every reader enforces (and validate_world checks), so that a forged file cannot
// make a reader allocate without bound and a runaway bake fails loudly instead of silently.
inline constexpr std::size_t kMaxVolumes = 1u << 16;
inline constexpr std::uint32_t kMaxDensityPerAxis = 4096;
inline constexpr std::uint64_t kMaxProbesPerVolume = std::uint64_t{1} << 24;
inline constexpr std::uint64_t kMaxWorldProbes = std::uint64_t{1} << 28;
inline constexpr std::size_t kMaxEnvironmentMaps = 1u << 16;
inline constexpr std::size_t kMaxOverridesPerVolume = 1u << 12;
inline constexpr std::size_t kMaxPathBytes = 4096;    // environment-map paths and volume names
inline constexpr float kMaxWorldCoordinate = 1.0e6f;  // metres from the origin
inline constexpr float kMinHalfExtent = 1.0e-4f;      // metres

// Checks every invariant of the data model and returns the first violation, naming the element
// ("volumes[3].fade_distance") and the problem; `file` goes into the Error as is. Checks:
// finite numbers everywhere; box half extents in [kMinHalfExtent, kMaxWorldCoordinate], centres
// within kMaxWorldCoordinate, rotations of unit length (within 1e-3); densities in
// [1, kMaxDensityPerAxis] with at most kMaxProbesPerVolume probes; probes.size() and
// validity.size() equal to the density's count, validity entries 0 or 1; fade distances in
// (0, half extent]; environment-map indices in range; settings in range; non-empty relative
// paths without NUL; area lights with positive sizes; the limits above.
// Safe on any contents (this is what readers call on untrusted data after parsing).
Status validate_world(const ProbeWorld& world, std::string_view file = {});

}  // namespace probekit
