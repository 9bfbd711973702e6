// Probe visibility: what keeps light from passing through walls when probes are interpolated.
//
// Trilinear interpolation mixes the 8 probes around a point whatever lies between them: a
// point just inside a tunnel wall gets half its light from the bright probes outside, a point
// on a road deck gets the dark probes under it. A volume may therefore carry, for every probe,
// one occluder plane per octant: the 8 cells a probe is a corner of each lie in one octant of
// the directions from it, and the plane says where, in that cell, the probe stops seeing.
//
// The data (4 bytes an octant, 32 bytes a probe; ProbeVolume::visibility):
//  - Octant o of a probe holds the directions whose box-local components have the signs of its
//    bits: bit a set means positive along local axis a (octant_index()). The cell that lies in
//    octant o of probe (i, j, k) is the one whose corner the probe is from the other side.
//  - A word of 0 is a clear octant: nothing the probe needs to be hidden from in that cell.
//    Otherwise bits 0-9 and 10-19 are the plane's unit normal n in the box's local frame,
//    octahedral-encoded (x, y in [-1, 1] at 1023 steps each), pointing from the occluder
//    towards the probe; bits 20-31 are its signed offset o from the probe in units of the cell
//    diagonal D (cell_diagonal(): the length of probe_spacing()), o = D ((q - 1) / 4094 * 2 - 1) for q in 1..4095, so
//    the plane is the set of points x with dot(n, x - probe) + o = 0. A probe on the free side has o > 0; a probe moved
//    out of a wall for its capture, whose grid point stays inside it, can have o < 0 (its light was taken where it
//    sees, not where it is stored).
//
// The rule (world/lookup.h step 1 uses it for every corner of a cell that has a plane): with d
// the box-local offset in metres from the probe to the point,
//     s = dot(n, d) + o            (the point's signed distance from the plane, + on the probe's side)
//     visibility = clamp(1 + s / (kVisibilityBand D), 0, 1)
// so the probe keeps its full weight on its own side and loses it over a thin band behind the
// plane (a band rather than a step keeps the lighting continuous where one side of a wall is
// resolved, for example at a point exactly on a surface). Where no valid corner sees the point
// at all the lookup falls back to the validity weights, so the lighting jumps where the last
// corner's visibility reaches zero: on the far side of a wall thinner than a cell with every
// probe on the near side (no probe there has the light to give). The bake (probekit bake) fits the
// planes from short rays in each octant; docs/probe-world.md, "Visibility", gives the method,
// its limits (one plane an octant: a corner where two walls meet keeps the one that hides the
// most) and its cost.
#pragma once

#include <cstdint>

#include "probekit/runtime/core/math.h"
#include "probekit/runtime/world/volume.h"

namespace probekit {

inline constexpr int kOctantsPerProbe = 8;
inline constexpr std::uint32_t kClearOctant = 0;
// The width of the band behind a plane over which a probe's weight falls to zero, as a fraction
// of the cell diagonal.
inline constexpr float kVisibilityBand = 1.0f / 32.0f;

// The octant of directions with the given signs (true: positive along that local axis).
constexpr int octant_index(bool positive_x, bool positive_y, bool positive_z) {
  return (positive_x ? 1 : 0) | (positive_y ? 2 : 0) | (positive_z ? 4 : 0);
}

// The distance between neighbouring probes along each local axis (the whole box edge 2 h on an
// axis with a single slice), and its length: the unit of the plane offsets.
Vec3 probe_spacing(const ProbeVolume& volume);
float cell_diagonal(const ProbeVolume& volume);
float cell_diagonal(const OrientedBox& box, const ProbeGridDims& density);

struct OccluderPlane {
  Vec3 normal{};        // unit, box-local, towards the probe's side
  float offset = 0.0f;  // metres
};

// The word of a plane (normal need not be exactly unit; offset is clamped to [-D, D]). Never
// returns kClearOctant.
std::uint32_t encode_occluder_plane(const OccluderPlane& plane, float cell_diagonal);
// The plane of a word that is not kClearOctant.
OccluderPlane decode_occluder_plane(std::uint32_t word, float cell_diagonal);

// The rule above for one probe and one point: 1 for a clear octant.
float occluder_visibility(std::uint32_t word, const Vec3& offset_local, float cell_diagonal);

}  // namespace probekit
