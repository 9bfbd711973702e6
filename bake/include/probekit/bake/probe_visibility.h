// Fitting a probe's occluder planes (runtime world/visibility.h) from short rays.
//
// For each of the 8 octants of directions (box-local signs) around the point where the probe's
// light was captured, kVisibilityRaysPerOctant rays (a fixed area-uniform pattern over the
// octant, so every probe is fitted the same way) are traced up to 1.5 cell diagonals: far
// enough to cover the cell the octant faces from anywhere relocation may have moved the probe.
// Every hit offers a candidate plane, the hit's surface turned to face the probe. A candidate
// is scored over the parts of the octant's rays that lie in the cell the octant faces (what
// lies beyond it no lookup of this probe reads):
//   + 1 for a ray whose hit lies on the plane (within kPlaneTolerance of the diagonal): the
//       plane explains that ray's occlusion;
//   - 2 for a ray that the plane would cut short (it crosses the plane well before its hit or,
//       for a ray that met nothing, before its end): the plane would hide space the probe sees.
// The best-scoring plane is kept when it explains at least kMinExplainedRays rays and scores
// above zero; otherwise the octant is clear. So a wall, a floor or a deck (many rays, all on one
// plane) gives its plane; a thin pole or a railing (few rays, and a tangent plane that rays
// pass beside) gives none, and light flows round it as before; a concave surface (inside a
// tunnel) gives the tangent plane nearest the probe, which hides only what lies behind the
// wall. Where two walls meet, the one that explains more rays wins and the other is not
// represented (one plane an octant is the data's limit).
//
// The plane is stored relative to the probe's grid point (where the world keeps the probe), so
// a probe moved out of a wall for its capture describes what the capture point sees.
// Deterministic: no random numbers; safe from any thread.
#pragma once

#include <array>
#include <cstdint>

#include "probekit/bake/path_tracer.h"
#include "probekit/bake/tracer.h"
#include "probekit/runtime/world/visibility.h"

namespace probekit::bake {

inline constexpr int kVisibilityRaysPerOctant = 32;
inline constexpr float kPlaneTolerance = 0.02f;  // of the cell diagonal
inline constexpr int kMinExplainedRays = 4;

// The 8 words for a probe stored at `grid` and captured at `eye`, in a volume of box `box`:
// `cell` is how far the cells an octant faces reach along each local axis (the probe spacing,
// or the half extent on an axis of a single slice, where the probe sits at the centre:
// octant_cell_extent()), `cell_diagonal` the unit of the plane offsets (world/visibility.h's
// cell_diagonal()). counts.intersect grows by the rays traced (8 x 32).
std::array<std::uint32_t, kOctantsPerProbe> fit_occluder_planes(const Tracer& tracer, const Vec3& eye, const Vec3& grid,
                                                                const OrientedBox& box, const Vec3& cell,
                                                                float cell_diagonal, RayCounts& counts);

// The `cell` argument above for a volume.
Vec3 octant_cell_extent(const ProbeVolume& volume);

}  // namespace probekit::bake
