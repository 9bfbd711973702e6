// A closed road centreline sampled at uniform plan arc length, and the road frame between the
// samples: what the procedural track is built along (track.h) and what a .glb records for any
// consumer that drives it (Scene::track, scene.h; scenes[0].extras.probekit_track, written by
// gltf_export.h and read by gltf_import.h).
//
// Frame: glTF's (+Y up, metres). Arc length s runs in the direction of travel from s = 0 at the
// first sample; `right` is to the driver's right. Plan arc length is measured in the horizontal
// (x, z) plane; the 3D length is a little longer where the road climbs.
//
// This header depends on the runtime's core only, so that scene.h can hold a centreline without
// including the track generator.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/core/math.h"

namespace probekit::scene {

// The most samples a centreline read from a file may have (about 50 MB of JSON text).
inline constexpr std::size_t kMaxCentrelinePoints = 1'000'000;
// The longest plan length a centreline read from a file may have, metres. Generated tracks stay
// within kMaxTrackLength (12 km, track.h); files may describe longer real circuits.
inline constexpr float kMaxCentrelineLength = 100'000.0f;

// A point of the road: where the centreline is and how the road surface is oriented there.
struct TrackFrame {
  float s = 0.0f;     // arc length, [0, length)
  Vec3 position{};    // on the road surface, at the centreline
  Vec3 tangent{};     // unit, direction of travel (includes the grade)
  Vec3 right{};       // unit, across the road surface to the right (includes the banking)
  Vec3 up{};          // unit, the road surface normal: cross(right, tangent)
  Vec3 flat_right{};  // unit, horizontal, to the right (terrain and props are laid out on it)
  float bank = 0.0f;  // radians, > 0 raises the right edge
};

// The closed centreline, resampled at uniform arc length. Cheap to query: frame() interpolates
// linearly between stored samples (spacing sample_spacing()); tangents are central differences
// of the samples.
class TrackCentreline {
 public:
  TrackCentreline() = default;
  // points: uniformly spaced (by plan arc length) positions of a closed curve, the last one
  // NOT repeating the first; banks: radians per point. Caller contract (asserted): at least 4
  // points, one bank per point, plan_length > 0. Data from a file goes through
  // validate_centreline first.
  TrackCentreline(std::vector<Vec3> points, std::vector<float> banks, float plan_length);

  float length() const { return length_; }  // plan length, metres
  float sample_spacing() const { return spacing_; }
  std::size_t sample_count() const { return points_.size(); }
  // The stored samples: sample i sits at arc length i * sample_spacing().
  std::span<const Vec3> points() const { return points_; }
  std::span<const float> banks() const { return banks_; }
  // The road frame at arc length s (any finite s: wrapped into [0, length)).
  TrackFrame frame(float s) const;
  // Wraps s into [0, length).
  float wrap(float s) const;
  // Road surface point at lateral offset `lateral` (metres, + to the right) from the centreline.
  Vec3 surface_point(float s, float lateral) const;
  // The 3D length (with the grades), metres.
  float length_3d() const;

  // Same samples, same length (tangents follow from them).
  friend bool operator==(const TrackCentreline& a, const TrackCentreline& b) {
    return a.length_ == b.length_ && a.points_ == b.points_ && a.banks_ == b.banks_;
  }

 private:
  std::vector<Vec3> points_;
  std::vector<Vec3> tangents_;
  std::vector<float> banks_;
  float length_ = 0.0f;
  float spacing_ = 1.0f;
};

// The same closed curve sampled every length / n metres, with n = max(4, round(length /
// target_spacing)): positions and banks are frame(i * length / n). Deterministic. Asserts
// target_spacing > 0 and a non-empty centreline.
TrackCentreline resample_centreline(const TrackCentreline& line, float target_spacing);

// Checks samples that came from untrusted data before they become a TrackCentreline, so that
// every frame() of the result is finite:
//  - 4 to kMaxCentrelinePoints points, one bank per point;
//  - plan_length finite, > 0 and at most kMaxCentrelineLength;
//  - every coordinate finite and within kMaxWorldCoordinate of the origin (within_world_limit);
//  - every bank finite and strictly between -pi/2 and pi/2;
//  - at every point the central difference (next - previous) is no steeper than 45 degrees
//    and spans at least 1 mm horizontally (a road is not vertical and does not stop), and
//    the central differences of neighbouring points differ by less than 90 degrees (it does
//    not turn back on itself);
//  - the points' closed plan perimeter is within 10% of plan_length (the samples are spaced by
//    plan arc length).
// The Error's element is "points[7]", "banks[2]" or "plan_length" (callers prefix their path);
// its file is empty.
Status validate_centreline(std::span<const Vec3> points, std::span<const float> banks, float plan_length);

}  // namespace probekit::scene
