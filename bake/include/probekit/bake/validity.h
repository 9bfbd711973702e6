// Invalid probes: detection, relocation and neighbour fill.
//
// A probe is invalid when its capture rays (one per texel sample, capture.h) show that it is
//  - inside geometry: the share of rays whose first hit is the back of a single-sided surface
//    is above back_face_threshold (default 0.25, as RTXGI-DDGI's probe classification uses);
//    a probe in open space sees back faces only through gaps in the modelling, a probe inside a
//    wall or a block sees them in most directions; or
//  - outside the world: not one ray meets a front-facing surface within `reach` metres, so the
//    probe lights nothing a player can reach (a probe in the void beyond a track's edge, or above
//    the sky dome of an indoor level). Reach is a distance from the probe; by default
//    kDefaultReachCells cell diagonals of its volume (at least the cell diagonal itself), which
//    keeps probes whose neighbourhood holds surfaces and drops those far from everything.
//
// Repair, in this order (DDGI's relocation, Majercik et al., "Scaling Probe-Based Real-Time
// Dynamic Global Illumination for Production", JCGT 2021):
//  1. Relocation: candidate positions inside the probe's cell, never more than max_relocation
//     (default 0.45) of the cell spacing along any box axis from the grid point. The first
//     candidate tried steps through the nearest back face (where the probe most likely left
//     the open space), the next ones (for a probe outside the world) step towards the nearest
//     front face, then a fixed pattern of 26 directions at half and full distance. Each is
//     surveyed with survey_face_size^2 * 6 rays; the first valid one is captured in full, and if
//     that capture is valid too the probe is valid again (it keeps its grid index; the world
//     stores no offset).
//     For a probe inside geometry, plan_relocation() first follows the segment from the grid
//     point to each candidate and keeps only those that can leave the solid: a candidate whose
//     segment last passes through the back of a surface (it comes out through a surface the
//     probe is behind, or out of a barrier it went through) is kept; one whose segment last
//     passes through a front face ends inside another solid (the ground under a road) and is
//     dropped (double-sided surfaces bound no solid and are passed over); one whose segment
//     meets nothing stays in the same open pocket, and is
//     kept only when a second ray from it, towards the probe's nearest back face, no longer
//     meets a back face (it has come out from under the edge of a deck, not moved along under
//     it), or when the probe's back-face share is below kParallaxShare times the threshold (a
//     slanted view of one wall's back, which moving may fix). A probe with nothing left is not
//     surveyed at all: it goes to the fill. At most kMaxRelocationSurveys candidates are kept,
//     the crossing ones first.
//  2. Fill: a probe that no candidate saved takes the distance-weighted mean of its valid
//     neighbours (26-neighbourhood, weight 1 / d^2), spreading ring by ring into larger invalid
//     regions (each ring only reads the rings before it, so the order of probes does not
//     matter). It stays marked invalid: the lookup ignores it, but a renderer that samples the
//     raw grid (hardware trilinear filtering) sees plausible light instead of black.
//  3. A volume with no valid probe at all is filled with the global probe.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "probekit/bake/capture.h"
#include "probekit/bake/tracer.h"
#include "probekit/runtime/sh/types.h"
#include "probekit/runtime/world/volume.h"

namespace probekit::bake {

inline constexpr float kDefaultBackFaceThreshold = 0.25f;
inline constexpr float kDefaultMaxRelocation = 0.45f;
inline constexpr float kDefaultReachCells = 4.0f;
inline constexpr int kDefaultSurveyFaceSize = 8;
// plan_relocation(): candidates that stay in the probe's open pocket are tried only when its
// back-face share is below this multiple of the threshold.
inline constexpr float kParallaxShare = 1.5f;
// plan_relocation(): the most candidates one probe surveys.
inline constexpr std::size_t kMaxRelocationSurveys = 24;

struct ValiditySettings {
  float back_face_threshold = kDefaultBackFaceThreshold;  // (0, 1]
  float reach = 0.0f;                                     // metres; 0: kDefaultReachCells cell diagonals per volume
  float max_relocation = kDefaultMaxRelocation;           // fraction of the cell spacing, [0, 0.5)
  int survey_face_size = kDefaultSurveyFaceSize;          // rays per candidate: 6 N^2
  bool relocate = true;
  bool fill = true;
};

enum class InvalidReason : std::uint8_t { none = 0, inside_geometry = 1, outside_world = 2 };

// The classification above.
InvalidReason classify_probe(const CaptureStats& stats, float back_face_threshold);

// Distance between neighbouring probes along each local axis of a volume (metres); the whole
// box edge (2 h) along an axis with a single slice.
Vec3 cell_spacing(const ProbeVolume& volume);

// The reach of a volume's probes: settings.reach when > 0, else kDefaultReachCells times the
// length of cell_spacing().
float volume_reach(const ProbeVolume& volume, const ValiditySettings& settings);

// The relocation candidates of a probe, as world-space offsets from its grid position, in the
// order they are tried (see above). Every offset satisfies |local_a| <= max_relocation *
// spacing_a on each box axis. The list is a pure function of its inputs.
std::vector<Vec3> relocation_candidates(const CaptureStats& stats, const OrientedBox& box, const Vec3& spacing,
                                        float max_relocation);

// The candidates worth surveying for a probe at grid point p with first-capture stats `stats`
// and classification `reason`, in survey order (see "For a probe inside geometry" above): for
// inside_geometry, relocation_candidates() pruned and ordered with a few closest-hit rays
// each (counted in counts.intersect); for outside_world, relocation_candidates() as it is (capped).
// A pure function of the scene and its inputs (deterministic; safe from any thread).
std::vector<Vec3> plan_relocation(const Tracer& tracer, const Vec3& p, const CaptureStats& stats, InvalidReason reason,
                                  const OrientedBox& box, const Vec3& spacing, const ValiditySettings& settings,
                                  RayCounts& counts);

// Fill, steps 2 and 3 above. usable[i] != 0 marks probes with good light (valid or relocated);
// probes[] of the others are overwritten where a neighbour ring reaches them. Returns how many
// were filled; the rest (only when no probe of the volume is usable, or fill is impossible) are
// set to `fallback` and counted in *unfilled.
std::size_t fill_invalid_probes(const ProbeVolume& volume, std::span<RadianceSh> probes,
                                std::span<const std::uint8_t> usable, const RadianceSh& fallback,
                                std::size_t* unfilled);

}  // namespace probekit::bake
