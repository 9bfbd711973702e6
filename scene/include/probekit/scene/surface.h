// What a ray tracer needs at a hit: the interpolated surface point and the material's colours
// there.
//
// Barycentrics follow Embree (and most ray tracers): a hit at (b1, b2) on triangle t of a mesh
// is p = (1 - b1 - b2) p0 + b1 p1 + b2 p2 for the triangle's vertices p0, p1, p2 in index order.
#pragma once

#include <array>
#include <cstdint>

#include "probekit/runtime/core/math.h"
#include "probekit/scene/scene.h"

namespace probekit::scene {

struct SurfacePoint {
  Vec3 position{};
  // Unit normal of the triangle's plane, on its front side (counter-clockwise winding).
  Vec3 geometric_normal{};
  // Unit interpolated vertex normal; the geometric normal when the mesh has no normals or they
  // cancel out at this point. It may face away from geometric_normal on curved low-poly meshes;
  // the caller decides (most renderers flip or bend it).
  Vec3 shading_normal{};
  std::array<Uv, kMaxUvSets> uv{};  // zero for sets the mesh lacks
  Rgba color{};                     // COLOR_0, white when absent
};

// Interpolates triangle `triangle` of `mesh` at barycentrics (b1, b2). The triangle index must be
// in range (assert). Degenerate input (b1, b2 outside the triangle) extrapolates.
SurfacePoint surface_point(const Mesh& mesh, std::size_t triangle, float b1, float b2);

// The material's base colour at the point: factor * texture (decoded to linear) * vertex colour.
// Alpha is coverage: compare it with material.alpha_cutoff for AlphaMode::mask.
Rgba base_color(const Scene& scene, const Material& material, const SurfacePoint& point);

// The emitted radiance at the point: emissive factor * strength * texture (linear RGB).
Vec3 emission(const Scene& scene, const Material& material, const SurfacePoint& point);

// True when a ray hitting the point should pass through it: alpha below the cutoff of a MASK
// material. OPAQUE and BLEND materials never cut out (the baker documents what it does with
// BLEND).
bool is_cut_out(const Scene& scene, const Material& material, const SurfacePoint& point);

}  // namespace probekit::scene
