// The scene model: what a baker ray-traces, independent of the file it came from.
//
// Everything is flattened into world space when the scene is built (gltf_import.h does that
// for glTF): there is no node hierarchy, no instancing and no shared vertex data left, so a ray
// tracer can hand every Mesh to Embree as one triangle geometry (geomID = mesh index, primID =
// triangle index) and find everything a hit needs through surface.h.
//
// Frame and units (../shared/DESIGN.md): glTF's right-handed frame, +Y up, metres. Colours are
// linear Rec.709. Light intensities keep glTF's photometric units: directional lights in lux
// (lm/m^2), point and spot lights in candela (lm/sr); the baker decides how they become
// radiance. Emission is the material's emissive colour times its strength, in the units of the
// probes (a strength of 1 with factor 1 is radiance 1).
//
// Invariants of a Scene that an importer returns (tests check them; a hand-built Scene should
// keep them too, see validate_scene):
//  - every Mesh has at least one triangle, indices.size() == 3 * triangle_count(), every index
//    is below positions.size(), every vertex is referenced and finite, no triangle has zero area;
//  - normals, colors and each uvs[k] are empty or have one entry per position; normals that are
//    present have unit length;
//  - every Mesh's material indexes Scene::materials, and every texture a Material names indexes
//    Scene::textures;
//  - Scene::bounds is the smallest box holding every vertex (all zeros when the scene has no
//    meshes, see has_geometry());
//  - a track, when present, passes validate_scene_track.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/core/math.h"
#include "probekit/runtime/world/volume.h"
#include "probekit/scene/texture.h"
#include "probekit/scene/track_centreline.h"
#include "probekit/scene/volume_description.h"

namespace probekit::scene {

// Texture coordinate sets kept per mesh (TEXCOORD_0 and TEXCOORD_1). A material that samples a
// higher set is imported without that texture and a warning.
inline constexpr std::size_t kMaxUvSets = 2;

// A reference from a material to a texture: which image, how it is sampled, which UV set.
struct TextureRef {
  std::int32_t texture = -1;  // index into Scene::textures, -1 for none
  TextureSampler sampler;
  std::uint32_t uv_set = 0;  // 0 or 1: Mesh::uvs[uv_set]
  bool present() const { return texture >= 0; }
  friend constexpr bool operator==(const TextureRef&, const TextureRef&) = default;
};

// glTF alpha modes. OPAQUE ignores alpha; MASK makes a texel transparent where alpha is below
// alpha_cutoff (cut-outs: foliage, fences); BLEND is partial transparency, which a baker has to
// treat in some documented way (the scene only reports it).
enum class AlphaMode { opaque, mask, blend };

// glTF metallic-roughness material, reduced to what light transport needs. The metallic,
// roughness, normal and occlusion textures are not decoded (a probe baker uses the factors).
struct Material {
  std::string name;
  Rgba base_color_factor{};        // linear RGBA, multiplies the texture
  TextureRef base_color_texture;   // sRGB-encoded image
  Vec3 emissive_factor{};          // linear RGB in [0, 1], multiplies the texture
  float emissive_strength = 1.0f;  // KHR_materials_emissive_strength, >= 0
  TextureRef emissive_texture;     // sRGB-encoded image
  float metallic_factor = 1.0f;    // [0, 1]
  float roughness_factor = 1.0f;   // [0, 1]
  AlphaMode alpha_mode = AlphaMode::opaque;
  float alpha_cutoff = 0.5f;  // used by AlphaMode::mask
  bool double_sided = false;  // false: back faces are culled by rasterisers
  bool is_default = false;    // the glTF default material, for primitives without one

  // emissive_factor * emissive_strength, without the texture.
  Vec3 emission_factor() const { return emissive_factor * emissive_strength; }
  bool emissive() const {
    return emissive_strength > 0.0f &&
           (emissive_factor.x > 0.0f || emissive_factor.y > 0.0f || emissive_factor.z > 0.0f);
  }
};

// One triangle mesh in world space: a glTF primitive as placed by one node (and one instance,
// for EXT_mesh_gpu_instancing).
//
// Winding: seen from the front, a triangle's vertices run counter-clockwise, so the geometric
// normal normalize(cross(p1 - p0, p2 - p0)) points to the front side. Mirrored node transforms
// (negative determinant) have had their winding flipped to keep this true.
struct Mesh {
  std::string name;             // "<node name>/<mesh name>" (or element paths where they have no name)
  std::string source;           // where it came from: "nodes[4] meshes[1].primitives[0]" (+ " instance 7")
  std::uint32_t material = 0;   // index into Scene::materials
  std::vector<Vec3> positions;  // world space, metres
  std::vector<Vec3> normals;    // world space, unit; empty: use the geometric normal (flat)
  std::array<std::vector<Uv>, kMaxUvSets> uvs;  // TEXCOORD_0, TEXCOORD_1; empty when absent
  std::vector<Rgba> colors;                     // COLOR_0, linear; empty: white
  std::vector<std::uint32_t> indices;           // three per triangle
  Aabb bounds{};                                // of positions
  std::int32_t node = -1;                       // glTF node index
  std::uint32_t instance = 0;                   // EXT_mesh_gpu_instancing instance, 0 without instancing

  std::size_t triangle_count() const { return indices.size() / 3; }
  std::size_t vertex_count() const { return positions.size(); }
};

enum class LightType { directional, point, spot };

// A KHR_lights_punctual light placed in the world.
struct Light {
  std::string name;  // the light's name, else its node's name
  LightType type = LightType::point;
  Vec3 color{1.0f, 1.0f, 1.0f};  // linear RGB
  float intensity = 1.0f;        // lux (directional) or candela (point, spot); >= 0
  // Distance (metres) beyond which the light has no effect; +infinity when the file gives none.
  float range = std::numeric_limits<float>::infinity();
  float inner_cone_angle = 0.0f;        // spot only: radians, full intensity inside
  float outer_cone_angle = kPi / 4.0f;  // spot only: radians, zero outside; inner < outer <= pi/2
  Vec3 position{};                      // world; unused for directional lights
  Vec3 direction{0.0f, 0.0f, -1.0f};    // world, unit: where the light shines (its node's -Z)
  // Baked lights are captured into the probes; realtime lights are drawn by the renderer and
  // must not be baked too (they would count twice). From the light node's extras, default baked.
  bool baked = true;
  std::int32_t node = -1;         // glTF node index
  std::int32_t light_index = -1;  // index in the file's KHR_lights_punctual.lights
};

enum class CameraType { perspective, orthographic };

// A glTF camera placed in the world. It looks down its local -Z with +Y up.
struct Camera {
  std::string name;
  CameraType type = CameraType::perspective;
  float yfov = 0.0f;               // perspective: vertical field of view, radians
  float aspect_ratio = 0.0f;       // perspective: width / height; 0 when the file leaves it to the viewer
  float xmag = 0.0f, ymag = 0.0f;  // orthographic: half width and half height of the view, metres
  float znear = 0.0f;              // metres, > 0 for perspective
  float zfar = std::numeric_limits<float>::infinity();  // metres; infinity for an infinite projection
  Vec3 position{};                                      // world
  Mat3 orientation{};  // world rotation: columns are the camera's right, up and back (+Z)
  Vec3 forward() const { return -orientation.column(2); }
  Vec3 up() const { return orientation.column(1); }
  std::int32_t node = -1;
};

// A warning: something the importer repaired or left out, and where.
struct ImportWarning {
  std::string element;  // e.g. "meshes[2].primitives[0]" or "materials[1].baseColorTexture"
  std::string message;
};

// What the importer did besides building the scene. Warnings are kept in order, at most
// kMaxStoredWarnings of them; dropped_warnings counts the rest.
struct ImportReport {
  static constexpr std::size_t kMaxStoredWarnings = 256;
  std::vector<ImportWarning> warnings;
  std::size_t dropped_warnings = 0;
  // Repairs, summed over the scene.
  std::size_t degenerate_triangles_dropped = 0;    // zero area or repeated vertex
  std::size_t nonfinite_triangles_dropped = 0;     // a NaN or infinite vertex position
  std::size_t out_of_range_triangles_dropped = 0;  // an index past the vertex count (lenient mode)
  std::size_t normals_repaired = 0;                // zero or non-finite normals replaced
  std::size_t primitives_skipped = 0;              // points, lines, or no positions
  std::size_t instances_expanded = 0;              // EXT_mesh_gpu_instancing instances flattened

  void warn(std::string element, std::string message);
  std::size_t warning_count() const { return warnings.size() + dropped_warnings; }
};

// A sky the scene file describes for the baker: scenes[i].extras.probekit_sky (what
// `probekit track --export` writes, track_export.h): a two-colour hemisphere, radiance above and
// below the horizon, in the scene's light units. The sun, if any, is one of the scene's lights.
struct SceneSky {
  Vec3 sky_radiance{};
  Vec3 ground_radiance{};
};

inline constexpr float kMaxTrackRoadWidth = 1000.0f;  // metres

// A road the scene file describes for anything that drives it (a renderer's cars, a camera
// rig): scenes[i].extras.probekit_track (gltf_export.h writes it, gltf_import.h reads it; the
// procedural track records its centreline every ~4 m, track.h). Arc lengths are plan arc
// lengths along the centreline, in [0, centreline.length()].
struct SceneTrack {
  struct Tunnel {
    float s_begin = 0.0f;  // s_begin < s_end; a tunnel does not wrap past s = 0
    float s_end = 0.0f;
    friend constexpr bool operator==(const Tunnel&, const Tunnel&) = default;
  };
  TrackCentreline centreline;
  float road_width = 0.0f;      // asphalt, edge to edge, metres; (0, kMaxTrackRoadWidth]
  std::vector<Tunnel> tunnels;  // stretches under a roof, in file order

  friend bool operator==(const SceneTrack&, const SceneTrack&) = default;
};

struct Scene {
  std::string source;  // the file (or memory name) it was imported from
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<TextureImage> textures;
  std::vector<Light> lights;
  std::vector<Camera> cameras;
  std::vector<VolumeDescription> volumes;  // authored in the scene (node extras), in node order
  std::optional<SceneSky> sky;             // the imported scene's extras.probekit_sky, when present
  std::optional<SceneTrack> track;         // extras.probekit_track: exported and imported, when present
  Aabb bounds{};                           // world bounds of all vertices
  ImportReport report;

  bool has_geometry() const { return !meshes.empty(); }
  std::size_t triangle_count() const;
  std::size_t vertex_count() const;
  // Bytes the meshes' arrays and the decoded textures hold (what a bake's memory estimate adds
  // for the scene it was given).
  std::uint64_t memory_bytes() const;
};

// Recomputes Mesh::bounds of every mesh and Scene::bounds from the positions.
void update_bounds(Scene& scene);

// Checks a track: its centreline's samples pass validate_centreline (track_centreline.h), the
// road width is finite, above 0 and at most kMaxTrackRoadWidth, and every tunnel has
// 0 <= s_begin < s_end <= centreline.length(). The Error's element is "points[3]", "banks[0]",
// "plan_length", "road_width" or "tunnels[1]" (the keys of extras.probekit_track); its file is
// empty. Safe on any SceneTrack.
Status validate_scene_track(const SceneTrack& track);

// Checks the invariants listed at the top of this file; returns the first violation naming
// the element ("meshes[3].indices"). For scenes built by hand or changed after import.
Status validate_scene(const Scene& scene);

}  // namespace probekit::scene
