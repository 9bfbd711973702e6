// Invalid probes: detection, relocation and neighbour fill.
//
// A probe is invalid, tested in this order, when its capture rays (one per texel sample,
// capture.h) and a closed-solid survey (closed_solids.h) show that it is
//  - inside geometry: the share of rays whose first hit is the back of a single-sided surface
//    is above back_face_threshold (default 0.25, as RTXGI-DDGI's probe classification uses);
//    a probe in open space sees back faces only through gaps in the modelling, a probe inside a
//    wall or a block sees them in most directions; or
//  - inside a solid: more than solid_threshold (default 0.5) of the kSolidRays rays of a
//    closed-solid survey (closed_solids.h) meet a closed solid first from behind, looking
//    through open surfaces. A closed solid is closed and consistently wound, so which side of it
//    a point is on does not depend on the materials' sidedness (most exported materials are
//    double-sided, and the back-face share above never fires on them): a probe in a thick
//    double-sided deck, wall, pillar or rock meets its inside along every ray, a probe beside,
//    above or below it along none, a probe in a room modelled from the inside meets the room's
//    front. Open surfaces (a single quad deck, terrain, a tunnel arch) and cut-out or blended
//    ones (foliage cards, fences, glass, water) bound no solid and never make a probe invalid
//    this way: a probe under a thin deck in open air is in free space (what it needs is the
//    lookup's rule against light through surfaces, not invalidation); or
//  - enclosed: at least enclosed_share (default 0.97) of the capture rays hit something, on
//    either side, within enclosure_cells (default 0.5) of the volume's smallest cell spacing and
//    at most kMaxEnclosureDistance (1 m). A pocket that small in every direction is a cavity
//    inside modelled geometry (a solid whose edges do not pair up, so the survey cannot see it),
//    never a place a player or a camera goes; or
//  - outside the world: not one ray meets a front-facing surface within `reach` metres, so the
//    probe lights nothing a player can reach (a probe in the void beyond a track's edge, or above
//    the sky dome of an indoor level). Reach is a distance from the probe; by default
//    kDefaultReachCells cell diagonals of its volume (at least the cell diagonal itself), which
//    keeps probes whose neighbourhood holds surfaces and drops those far from everything.
// What stays undetected: a probe under open double-sided terrain, or inside a double-sided solid
// that is not closed (T-junctions, mixed winding, a building box with no floor sunk into the
// ground) and larger than the enclosure distance; single-sided materials there are caught by the
// back-face share.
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
//     dropped (an open double-sided surface bounds no solid and is passed over; a closed
//     solid's surface counts by its facing whatever its sidedness); one whose segment
//     meets nothing stays in the same open pocket, and is
//     kept only when a second ray from it, towards the probe's nearest back face, no longer
//     meets a back face (it has come out from under the edge of a deck, not moved along under
//     it), or when the probe's back-face share is below kParallaxShare times the threshold (a
//     slanted view of one wall's back, which moving may fix). A probe with nothing left is not
//     surveyed at all: it goes to the fill. At most kMaxRelocationSurveys candidates are kept,
//     the crossing ones first.
//     A probe inside a solid is planned the same way, its first candidate stepping through the
//     nearest closed-solid back face its survey met, and only candidates whose segment comes
//     out through a back face are kept. Candidates are surveyed with the closed-solid survey
//     too, so no relocated probe ends inside a solid. Enclosed probes try the candidates as they
//     are, as outside-world ones do.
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
#include "probekit/bake/closed_solids.h"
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
inline constexpr float kDefaultSolidThreshold = 0.5f;
inline constexpr float kDefaultEnclosureCells = 0.5f;
inline constexpr float kDefaultEnclosedShare = 0.97f;
// The enclosure distance never exceeds this (metres): a pocket a metre across in every direction
// may be a small room, and a sparse grid's probe in it must keep its own light.
inline constexpr float kMaxEnclosureDistance = 1.0f;

struct ValiditySettings {
  float back_face_threshold = kDefaultBackFaceThreshold;  // (0, 1]
  float reach = 0.0f;                                     // metres; 0: kDefaultReachCells cell diagonals per volume
  float max_relocation = kDefaultMaxRelocation;           // fraction of the cell spacing, [0, 0.5)
  int survey_face_size = kDefaultSurveyFaceSize;          // rays per candidate: 6 N^2
  bool detect_solids = true;                              // the inside-solid test (closed solids)
  float solid_threshold = kDefaultSolidThreshold;         // [0, 1): closed-solid back share above it is inside
  float enclosure_cells = kDefaultEnclosureCells;         // [0, 4]; 0: no enclosure test
  float enclosed_share = kDefaultEnclosedShare;           // (0, 1]
  bool relocate = true;
  bool fill = true;
};

enum class InvalidReason : std::uint8_t {
  none = 0,
  inside_geometry = 1,  // back faces of single-sided surfaces
  outside_world = 2,
  inside_solid = 3,  // behind the faces of a closed solid, any sidedness
  enclosed = 4,      // surrounded within a fraction of a cell
};

// The classification above (the first overload with the default solid and enclosure
// thresholds). The inside-solid test applies when stats holds a closed-solid survey
// (solid_rays > 0), the enclosure test when its near hits were counted (enclosure > 0).
InvalidReason classify_probe(const CaptureStats& stats, float back_face_threshold);
InvalidReason classify_probe(const CaptureStats& stats, const ValiditySettings& settings);

// The enclosure distance of a volume's probes: enclosure_cells times its smallest cell spacing,
// at most kMaxEnclosureDistance.
float volume_enclosure(const ProbeVolume& volume, const ValiditySettings& settings);

// Distance between neighbouring probes along each local axis of a volume (metres); the whole
// box edge (2 h) along an axis with a single slice (the runtime's probe_spacing, world/visibility.h).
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
// inside_geometry and inside_solid, relocation_candidates() pruned and ordered with a few
// closest-hit rays each (counted in counts.intersect); for outside_world and enclosed,
// relocation_candidates() as it is (capped). solids are the scene's closed solids (empty: every
// double-sided surface counts as open). A pure function of the scene and its inputs
// (deterministic; safe from any thread).
std::vector<Vec3> plan_relocation(const Tracer& tracer, const Vec3& p, const CaptureStats& stats, InvalidReason reason,
                                  const OrientedBox& box, const Vec3& spacing, const ValiditySettings& settings,
                                  RayCounts& counts, const ClosedSolids& solids = {});

// Fill, steps 2 and 3 above. usable[i] != 0 marks probes with good light (valid or relocated);
// probes[] of the others are overwritten where a neighbour ring reaches them. Returns how many
// were filled; the rest (only when no probe of the volume is usable, or fill is impossible) are
// set to `fallback` and counted in *unfilled.
std::size_t fill_invalid_probes(const ProbeVolume& volume, std::span<RadianceSh> probes,
                                std::span<const std::uint8_t> usable, const RadianceSh& fallback,
                                std::size_t* unfilled);

}  // namespace probekit::bake
