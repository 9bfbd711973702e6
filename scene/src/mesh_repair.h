// The documented repairs of a world-space mesh (gltf_import.h lists them): drop degenerate and
// non-finite triangles, remove unused vertices, replace broken normals, compute the bounds.
#pragma once

#include <cstddef>

#include "probekit/scene/scene.h"

namespace probekit::scene::detail {

struct RepairCounts {
  std::size_t degenerate = 0;    // triangles with a repeated vertex or zero area
  std::size_t nonfinite = 0;     // triangles with a NaN or infinite vertex
  std::size_t normals = 0;       // normals replaced
  bool normals_dropped = false;  // no replacement could be found; the mesh became flat-shaded
  bool uvs_fixed = false;        // non-finite UVs set to 0
  bool colors_fixed = false;     // non-finite colours set to 1
};

// Applies the repairs in place and adds what it did to `counts`. Afterwards the mesh satisfies
// the invariants of scene.h (it may be left without triangles; the caller drops it then).
// Zero area is tested exactly (the cross product of two edges, in double, is zero), so thin
// but real slivers are kept.
void repair_mesh(Mesh& mesh, RepairCounts& counts);

// The smallest box holding the points (all zeros for none).
Aabb bounds_of(const std::vector<Vec3>& points);

}  // namespace probekit::scene::detail
