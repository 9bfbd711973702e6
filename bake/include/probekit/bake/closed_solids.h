// Closed solids of a scene, and the test of whether a point lies inside one whatever the
// materials' sidedness (validity.h uses it to find probes inside double-sided geometry).
//
// A closed solid is a connected set of triangles, over all meshes, that is closed and
// consistently wound: once vertices closer than a small tolerance are welded, every edge is
// used as often in one direction as in the other by the triangles around it (so a box made of
// separate quads, or a deck whose top is in one mesh and its sides in another, is one solid).
// Its triangles' fronts then all face out of it (a block, a deck, a rock) or all into it (a room
// modelled from the inside). Either way the side of such a surface a point is on is known from
// any ray: a ray that meets it first from behind comes from inside the solid (or, for a room,
// from the rock around it). Triangles of alpha-masked or blended materials (foliage cards,
// fences, glass, water) bound no solid and are left out, as are open surfaces (a single quad
// deck, terrain, a tunnel arch) and sets with T-junctions, cracks or mixed winding, where
// edges do not pair up.
//
// survey_solids() casts kSolidRays rays from a point; each one passes through open surfaces
// (restarting just past each hit, at most kMaxSolidHits of them) to the first triangle of a
// closed solid, and counts whether it met its back. Inside a solid every ray does; beside, above
// or below one, none does.
//
// Cost: find() welds vertices through a hash grid and sorts the edges, O(T log T) for T
// triangles. Threading: a ClosedSolids is immutable once found; survey_solids is safe from any
// thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "probekit/bake/capture.h"
#include "probekit/bake/tracer.h"
#include "probekit/scene/scene.h"

namespace probekit::bake {

inline constexpr std::uint32_t kNoSolid = 0xFFFFFFFFu;
// Rays of one survey (directions of a spherical Fibonacci set, turned by a random rotation drawn
// from the survey's key so that no direction runs along the scene's axes).
inline constexpr int kSolidRays = 32;
// Surfaces a survey ray may pass before it is given up (it then counts as meeting no solid).
inline constexpr int kMaxSolidHits = 32;

class ClosedSolids {
 public:
  ClosedSolids() = default;

  // The closed solids of a scene that satisfies validate_scene(). Deterministic.
  static ClosedSolids find(const scene::Scene& scene);

  // The solid a triangle belongs to (0 .. count() - 1), or kNoSolid for a triangle of an open
  // or cut-out surface (or a mesh index beyond the scene's).
  std::uint32_t solid(std::uint32_t mesh, std::uint32_t triangle) const {
    if (mesh >= solid_of_.size() || triangle >= solid_of_[mesh].size()) return kNoSolid;
    return solid_of_[mesh][triangle];
  }
  std::size_t count() const { return count_; }
  bool empty() const { return count_ == 0; }

 private:
  std::vector<std::vector<std::uint32_t>> solid_of_;  // per mesh, per triangle
  std::size_t count_ = 0;
};

// The survey above at p: adds kSolidRays to stats.solid_rays, the rays whose first closed-solid
// hit is a back face to stats.solid_back_hits, and the nearest such hit to
// stats.nearest_solid_back (and its direction). Rays are counted in counts.intersect. Does
// nothing when solids is empty. A pure function of (scene, p, key).
void survey_solids(const Tracer& tracer, const ClosedSolids& solids, const Vec3& p, std::uint64_t key,
                   CaptureStats& stats, RayCounts& counts);

}  // namespace probekit::bake
