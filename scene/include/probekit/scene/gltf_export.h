// glTF 2.0 export: a Scene (scene.h) as a binary .glb that any glTF viewer shows and that
// gltf_import.h reads back, with its probe volumes as node extras an artist can edit in Blender
// (docs/authoring-volumes.md).
//
// What is written
//  - One node and one mesh per Scene::Mesh, in world space (identity transform): POSITION (with
//    min/max), NORMAL, TEXCOORD_0/1, COLOR_0 where present, unsigned 32-bit indices (16-bit when
//    every index fits).
//  - Materials (pbrMetallicRoughness factors, base colour and emissive textures with their
//    sampler and UV set, emissive factor, KHR_materials_emissive_strength when the strength is
//    not 1, alpha mode and cutoff, double-sided). A mesh whose material is the importer's
//    default material gets no material.
//  - Textures as PNG images embedded in the binary buffer (RGBA, 8 bits; stb_image_write).
//  - KHR_lights_punctual lights on their own nodes (the node's -Z along Light::direction);
//    realtime lights carry "probekit_light": "realtime" in their node extras.
//  - Cameras on their own nodes.
//  - Scene::volumes as nodes whose TRS is the box (translation = centre, rotation, scale = half
//    extents) with flat "probekit_*" extras: volume, spacing (when the description has one,
//    else density), fade, priority, environment_map and its capture point, overrides. Each
//    volume node shows the unit cube [-1, 1]^3 as 12 edges (a LINES primitive): a wire box in
//    viewers and in Blender, never baked.
//  - Optional scene extras (a JSON object given as text), e.g. the sky description.
//  - Scene::track, when present, as scenes[0].extras.probekit_track (after the options' extras):
//      {"plan_length": L, "road_width": w, "points": [[x, y, z], ...], "banks": [b, ...],
//       "tunnels": [[s_begin, s_end], ...]}
//    the centreline's stored samples (point i at plan arc length i * L / points.size(), the
//    last not repeating the first), banks in radians (> 0 raises the right edge), every number
//    in the shortest decimal form that reads back as the same float (the importer rebuilds
//    the identical centreline). docs/track.md describes it.
//
// Byte-identical output for identical input: keys in a fixed order, floats printed in their
// shortest exact form (they read back bit for bit), no time stamps, no unordered containers.
// Nothing here reads untrusted data; the Scene should pass validate_scene (asserted in debug).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "probekit/scene/scene.h"

namespace probekit::scene {

struct GltfExportOptions {
  std::string generator = "probekit";
  // A JSON object (text) written as scenes[0].extras; empty for none. Must parse.
  std::string scene_extras_json;
  // Give volume nodes the unit-cube wire mesh (see above).
  bool volume_cubes = true;
};

// The .glb bytes. Fails only when the Scene breaks an invariant (validate_scene), a texture
// cannot be encoded, scene_extras_json is not a JSON object (or holds a probekit_track while
// the Scene has a track), or the buffer would exceed 4 GiB.
Result<std::vector<std::uint8_t>> export_glb(const Scene& scene, const GltfExportOptions& options = {});

// export_glb, then write_file_atomic (a temporary file beside `path`, renamed into place).
Status write_glb(const std::filesystem::path& path, const Scene& scene, const GltfExportOptions& options = {});

// The extras object of a volume node (flat "probekit_*" keys, as above), as JSON text.
std::string volume_extras_json(const VolumeDescription& volume);

// A sidecar file (docs/authoring-volumes.md, read back by read_volumes_json) holding the
// volumes: {"version": 1, "volumes": [{name, centre, half_extents, rotation, spacing or
// density, fade, priority, environment_map, ...}]}, pretty-printed, ending in a newline.
std::string volumes_sidecar_json(std::span<const VolumeDescription> volumes);

}  // namespace probekit::scene
