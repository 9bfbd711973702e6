// Probe volumes as an artist authors them: in the scene (glTF node extras, e.g. a Blender cube
// with custom properties) or in a JSON sidecar file (`--volumes volumes.json`). Both give the
// same plain description; docs/authoring-volumes.md is the user's manual for every field.
//
// A volume in the scene is a node whose extras mark it as one. The node's world transform
// places, rotates and scales the unit box [-1, 1]^3 (Blender's default cube, so the cube an
// artist sees is the volume): centre = transform of the origin, half extents = the lengths of
// the transformed axes, rotation = their directions. A transform with shear has no exact box;
// the importer keeps the box spanned by the axes made orthogonal (Gram-Schmidt in x, y, z
// order) and warns. A mirrored transform gives the same box as its unmirrored twin. The node's
// own mesh, if any, is the artist's helper and is NOT imported as geometry (it would cast
// shadows into the bake); its children are imported as usual.
//
// Field names (docs/authoring-volumes.md): in node extras every field is prefixed "probekit_"
// (flat keys, what Blender's custom properties give) or nested unprefixed in an object
// "probekit_volume": {...}; in the sidecar each volume is an object with unprefixed names.
//   volume                     true (or 1) marks a node as a volume; false (or 0) turns it off
//   density                    probes per axis: an integer or [nx, ny, nz], each >= 1
//   spacing                    metres between probes: a number or [sx, sy, sz], each > 0;
//                              n = round(2 h / s) + 1 per axis (so the faces carry probes)
//                              (density and spacing exclude each other; neither: spacing 1 m)
//   fade                       fade width in metres inward from each face: a number or
//                              [fx, fy, fz], in (0, half extent]; default min(0.5 m, half extent)
//   priority                   integer, higher lies on top; default 0
//   environment_map            true: capture a reflection cubemap for this volume; default false
//   environment_capture_point  [x, y, z] world point of that capture, each coordinate within
//                              kMaxWorldCoordinate (1e6 m) of the origin; default the box centre
//   overrides                  local lighting overrides (object, or a string holding one):
//                              {"directional": [{"direction": [..], "illuminance": [..]}],
//                               "ambient": [{"radiance": [..]}],
//                               "spheres": [{"centre": [..], "radius": r, "radiance": [..]}],
//                               "rectangles": [{"centre": [..], "half_u": [..], "half_v": [..],
//                                               "radiance": [..], "two_sided": false}]}
//                              (world space; see probekit/runtime/world/overrides.h)
//   sidecar only: name (string), centre [x, y, z], half_extents [hx, hy, hz] or size
//                 [sx, sy, sz] (full edge lengths), rotation [x, y, z, w] (unit quaternion,
//                 glTF order; default identity)
// Unknown fields are errors (a misspelt field must not be silently ignored); in node extras only
// keys that start with "probekit_" are ours, everything else is left alone.
//
// Parsing is strict and safe on untrusted input: wrong types, non-finite or out-of-range
// numbers, and sizes beyond the limits in probekit/runtime/world/probe_world.h are Errors naming the
// file and the element ("volumes[2].fade").
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/core/math.h"
#include "probekit/runtime/world/overrides.h"
#include "probekit/runtime/world/volume.h"

namespace probekit::scene {

// Default probe spacing when a volume gives neither density nor spacing, metres.
inline constexpr float kDefaultProbeSpacing = 1.0f;
// Default fade width (clamped to each half extent), metres.
inline constexpr float kDefaultFadeDistance = 0.5f;

struct VolumeDescription {
  std::string name;             // the node's name, or the sidecar's "name"; may be empty
  std::string source;           // where it was authored: "nodes[5]" or "volumes.json: volumes[2]"
  OrientedBox box;              // world space
  ProbeGridDims density;        // probes per local axis (from density, or derived from spacing)
  std::optional<Vec3> spacing;  // the spacing asked for, when the volume gave one
  Vec3 fade_distance{};         // per local axis, in (0, half extent]
  std::int32_t priority = 0;
  bool environment_map = false;      // capture a reflection cubemap for this volume
  Vec3 environment_capture_point{};  // world; the box centre unless given
  LightingOverrides overrides;
};

// Whether every coordinate of p is finite and at most kMaxWorldCoordinate (1e6 m, in
// probekit/runtime/world/probe_world.h) from the origin: the bound every point that reaches the
// tracer (a capture point, a preview sphere or camera) is checked against where it enters, as
// volume centres are. Embree aborts on rays that start near 1e19 m; the world limit is far
// inside that and inside what the lookup handles.
bool within_world_limit(const Vec3& p);

// Probes per axis for a spacing: round(2 h / s) + 1, at least 1; 0 when it would exceed
// kMaxDensityPerAxis (the caller reports that).
std::uint32_t density_for_spacing(float half_extent, float spacing);

// The runtime volume for a description: density.count() zero probes, all valid, the given
// environment-map index (into the world's list, or kNoEnvironmentMap).
ProbeVolume to_probe_volume(const VolumeDescription& description, std::int32_t environment_map = kNoEnvironmentMap);

// Reads a sidecar: {"volumes": [ {...}, ... ]} (an optional "version": 1 is accepted; any other
// top-level key is an error). name is the file name used in errors.
Result<std::vector<VolumeDescription>> read_volumes_json_from_memory(std::span<const std::uint8_t> bytes,
                                                                     const std::string& name);
// Reads a whole file (at most 64 MiB) and parses it with read_volumes_json_from_memory.
Result<std::vector<VolumeDescription>> read_volumes_json(const std::filesystem::path& path);

}  // namespace probekit::scene
