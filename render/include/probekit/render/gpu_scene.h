// A scene (scene/scene.h: flattened world-space meshes, glTF materials, decoded textures)
// uploaded for drawing, and the light it is drawn with until the probe world is sampled on the
// GPU.
//
// Upload: every mesh's vertices go into one interleaved vertex buffer (position, normal, two UV
// sets, colour: 56 bytes a vertex) and its indices into one index buffer, drawn with a base
// vertex; each material becomes one MaterialConstants element (shaders/blocks.h) of a uniform
// buffer, bound by range per draw; each texture an immutable RGBA8 or SRGB8_ALPHA8 texture with
// a full mip chain (glGenerateTextureMipmap), sampled with the glTF sampler's wrap modes and
// magnification filter and trilinear minification. Meshes without normals are shaded with the
// geometric normal (screen derivatives); without colours, white.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "probekit/render/gl_object.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/sh/types.h"
#include "probekit/scene/scene.h"

namespace probekit::render {

struct DirectionalLight {
  Vec3 direction{0.0f, 1.0f, 0.0f};  // unit, from the surface towards the light
  Vec3 illuminance{};                // lux per channel (colour * intensity)
};

// The light a frame is drawn with: diffuse irradiance SH around the scene (what the probe world
// will give per pixel; for now one "global probe"), the realtime directional lights drawn per
// pixel, and the background radiance behind everything.
struct SceneLighting {
  IrradianceSh environment;
  std::vector<DirectionalLight> realtime;  // the first 4 are drawn (PK_MAX_DIRECTIONAL_LIGHTS)
  Vec3 background{};
};

// The scene's own light, as the baker would see it: its sky (extras.probekit_sky, else a
// default sky of radiance (0.55, 0.62, 0.75) over a ground of (0.25, 0.22, 0.2)) and its baked
// directional lights folded into the SH, its realtime directional lights kept per pixel. A scene
// with no sky and no light at all also gets a default sun (2 lux from (0.4, 0.8, 0.45)) in the
// SH, so that its shapes read. Point and spot lights are not drawn yet.
SceneLighting lighting_for_scene(const scene::Scene& scene);

class GpuScene {
 public:
  struct Draw {
    std::uint32_t index_count = 0;
    std::uint32_t first_index = 0;
    std::int32_t base_vertex = 0;
    std::uint32_t material = 0;
    Vec3 centre{};  // of the mesh's bounds, for sorting blended draws
    Aabb bounds;    // the mesh's, in the scene's frame (culling)
  };
  struct MaterialState {
    std::uint32_t base_color_texture = 0;  // GL names; 0: a white texture is bound
    std::uint32_t base_color_sampler = 0;
    std::uint32_t emissive_texture = 0;
    std::uint32_t emissive_sampler = 0;
    bool double_sided = false;
    bool blend = false;
    bool alpha_mask = false;
  };

  // Uploads the scene (a valid Scene, scene.h's invariants). Errors: limit when it has more
  // than 2^31 vertices or a texture exceeds GL_MAX_TEXTURE_SIZE.
  static Result<GpuScene> upload(const scene::Scene& scene);

  const std::vector<Draw>& draws() const { return draws_; }
  const std::vector<MaterialState>& materials() const { return materials_; }
  std::uint32_t vertex_array() const { return vao_.get(); }
  std::uint32_t material_buffer() const { return material_buffer_.get(); }
  std::size_t material_stride() const { return material_stride_; }
  std::uint32_t white_texture() const { return white_.get(); }
  std::size_t triangle_count() const { return triangles_; }
  std::size_t vertex_count() const { return vertex_count_; }

  // Per-vertex light (PK_LIGHTING_VERTEX): RGB floats, one per vertex in upload order (the
  // scene's meshes in order), read from `buffer` at `offset` bytes; buffer 0 turns it off.
  void bind_vertex_light(std::uint32_t buffer, std::size_t offset) const;

 private:
  GlObject vertices_, indices_, vao_, material_buffer_, white_;
  std::vector<GlObject> textures_;
  std::vector<GlObject> samplers_;
  std::vector<Draw> draws_;
  std::vector<MaterialState> materials_;
  std::size_t material_stride_ = 0;
  std::size_t triangles_ = 0;
  std::size_t vertex_count_ = 0;
};

}  // namespace probekit::render
