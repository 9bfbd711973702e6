// Surface interpolation and material lookups at ray hits; see surface.h.
#include "probekit/scene/surface.h"

#include "probekit/runtime/core/assert.h"

namespace probekit::scene {
namespace {

Rgba sample_ref(const Scene& scene, const TextureRef& ref, const SurfacePoint& point) {
  if (!ref.present() || static_cast<std::size_t>(ref.texture) >= scene.textures.size() || ref.uv_set >= kMaxUvSets) {
    return Rgba{};
  }
  return sample(scene.textures[static_cast<std::size_t>(ref.texture)], ref.sampler, point.uv[ref.uv_set]);
}

}  // namespace

SurfacePoint surface_point(const Mesh& mesh, std::size_t triangle, float b1, float b2) {
  PROBEKIT_ASSERT(3 * triangle + 2 < mesh.indices.size(), "triangle index out of range");
  const std::uint32_t i0 = mesh.indices[3 * triangle];
  const std::uint32_t i1 = mesh.indices[3 * triangle + 1];
  const std::uint32_t i2 = mesh.indices[3 * triangle + 2];
  const float b0 = 1.0f - b1 - b2;
  SurfacePoint p;
  const Vec3& p0 = mesh.positions[i0];
  const Vec3& p1 = mesh.positions[i1];
  const Vec3& p2 = mesh.positions[i2];
  p.position = p0 * b0 + p1 * b1 + p2 * b2;
  p.geometric_normal = normalize(cross(p1 - p0, p2 - p0));
  p.shading_normal = p.geometric_normal;
  if (!mesh.normals.empty()) {
    const Vec3 n = normalize(mesh.normals[i0] * b0 + mesh.normals[i1] * b1 + mesh.normals[i2] * b2);
    if (length(n) > 0.5f) p.shading_normal = n;
  }
  for (std::size_t set = 0; set < kMaxUvSets; ++set) {
    const auto& uv = mesh.uvs[set];
    if (uv.empty()) continue;
    p.uv[set] = {uv[i0].u * b0 + uv[i1].u * b1 + uv[i2].u * b2, uv[i0].v * b0 + uv[i1].v * b1 + uv[i2].v * b2};
  }
  if (!mesh.colors.empty()) {
    const Rgba& c0 = mesh.colors[i0];
    const Rgba& c1 = mesh.colors[i1];
    const Rgba& c2 = mesh.colors[i2];
    p.color = {c0.r * b0 + c1.r * b1 + c2.r * b2, c0.g * b0 + c1.g * b1 + c2.g * b2, c0.b * b0 + c1.b * b1 + c2.b * b2,
               c0.a * b0 + c1.a * b1 + c2.a * b2};
  }
  return p;
}

Rgba base_color(const Scene& scene, const Material& material, const SurfacePoint& point) {
  return material.base_color_factor * sample_ref(scene, material.base_color_texture, point) * point.color;
}

Vec3 emission(const Scene& scene, const Material& material, const SurfacePoint& point) {
  const Vec3 factor = material.emission_factor();
  if (!material.emissive_texture.present()) return factor;
  const Rgba t = sample_ref(scene, material.emissive_texture, point);
  return {factor.x * t.r, factor.y * t.g, factor.z * t.b};
}

bool is_cut_out(const Scene& scene, const Material& material, const SurfacePoint& point) {
  if (material.alpha_mode != AlphaMode::mask) return false;
  return base_color(scene, material, point).a < material.alpha_cutoff;
}

}  // namespace probekit::scene
