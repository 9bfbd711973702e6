// One irradiance volume: an oriented box of L2 SH light probes with a fade region, a priority,
// an optional environment map and local lighting overrides.
//
// Geometry (docs/conventions.md, docs/probe-world.md):
//  - The box has a centre, a rotation (local to world) and half extents h (metres, > 0 on every
//    axis). A point p has local coordinates l = R^T (p - centre); it is inside when |l_a| <= h_a.
//  - Density n_a >= 1 probes along local axis a, at l_a = -h_a + 2 h_a i / (n_a - 1), i = 0..n_a-1
//    (on the faces and the slices between them); n_a = 1 puts the single slice at l_a = 0. So a
//    density of 1 on one axis gives a 2D sheet of probes, on two axes a 1D line, on all three a
//    single probe; the box still has thickness on those axes, and its fade still applies there.
//  - Probes are stored x fastest, then y, then z: index = i + n_x (j + n_y k).
//  - The outer fade box is the box itself; the inner box is the box shrunk by fade_distance on
//    each axis (per face). The volume's weight is 1 in the inner box and falls smoothly to 0 at
//    the outer box (volume_fade_weight below). What the weight blends over is decided by the
//    world's overlap rule (world/lookup.h).
//
// The struct is plain data: the caller may build one by hand, the .probes reader and the JSON
// importer fill it. validate_world() (world/probe_world.h) checks every invariant stated here.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/types.h"
#include "probekit/runtime/world/overrides.h"

namespace probekit {

// Axis-aligned box in world space.
struct Aabb {
  Vec3 min{};
  Vec3 max{};

  constexpr bool contains(const Vec3& p) const {
    return p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y && p.z >= min.z && p.z <= max.z;
  }
  constexpr Vec3 size() const { return max - min; }
  friend constexpr bool operator==(const Aabb&, const Aabb&) = default;
};

// A box that can be moved, rotated and scaled to fit anywhere.
struct OrientedBox {
  Vec3 centre{};
  Quat rotation{};             // local to world, unit length
  Vec3 half_extents{1, 1, 1};  // metres, > 0 on every axis
  friend constexpr bool operator==(const OrientedBox&, const OrientedBox&) = default;
};

// World point -> box-local point (metres, box axes). `rotation` is R = to_mat3(box.rotation).
inline Vec3 world_to_local(const OrientedBox& box, const Vec3& p) {
  return transpose(to_mat3(box.rotation)) * (p - box.centre);
}
inline Vec3 local_to_world(const OrientedBox& box, const Vec3& local) {
  return to_mat3(box.rotation) * local + box.centre;
}
// The smallest world AABB that holds the box.
Aabb world_aabb(const OrientedBox& box);

// Probes per local axis; each >= 1.
struct ProbeGridDims {
  std::uint32_t x = 1, y = 1, z = 1;

  constexpr std::uint64_t count() const {
    return static_cast<std::uint64_t>(x) * static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(z);
  }
  constexpr std::uint32_t operator[](int a) const { return a == 0 ? x : (a == 1 ? y : z); }
  friend constexpr bool operator==(const ProbeGridDims&, const ProbeGridDims&) = default;
};

// Index of no environment map (ProbeVolume::environment_map, WorldSettings).
inline constexpr std::int32_t kNoEnvironmentMap = -1;

struct ProbeVolume {
  std::string name;  // for tools and messages; may be empty; not used by the lookup
  OrientedBox box;
  ProbeGridDims density;
  // Width of the fade region per local axis, metres, measured inward from each face:
  // 0 < fade_distance_a <= half_extents_a. A zero width would be a hard edge (a jump in the
  // lighting), so validate_world() refuses it.
  Vec3 fade_distance{0.5f, 0.5f, 0.5f};
  // Higher priority lies on top (world/lookup.h); equal priorities blend by weight.
  std::int32_t priority = 0;
  // Index into ProbeWorld::environment_maps, or kNoEnvironmentMap: the volume then leaves the
  // environment-map choice to what lies beneath it.
  std::int32_t environment_map = kNoEnvironmentMap;
  std::vector<RadianceSh> probes;      // density.count() probes, x fastest, then y, then z
  std::vector<std::uint8_t> validity;  // one entry per probe: 1 valid, 0 invalid (inside geometry)
  LightingOverrides overrides;         // lights added inside the volume, weighted by its fade
  // Empty, or kOctantsPerProbe (8) occluder-plane words per probe, probe-major: what stops the
  // lookup carrying light through walls (world/visibility.h). Empty: every probe sees its
  // whole neighbourhood, the rule of worlds baked without visibility.
  std::vector<std::uint32_t> visibility;

  constexpr std::size_t probe_index(std::uint32_t i, std::uint32_t j, std::uint32_t k) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(density.x) *
                                             (static_cast<std::size_t>(j) + static_cast<std::size_t>(density.y) * k);
  }
  std::size_t probe_count() const { return probes.size(); }
  bool is_valid(std::size_t index) const { return validity[index] != 0; }
  // Box-local and world positions of probe (i, j, k).
  Vec3 local_probe_position(std::uint32_t i, std::uint32_t j, std::uint32_t k) const;
  Vec3 probe_position(std::uint32_t i, std::uint32_t j, std::uint32_t k) const {
    return local_to_world(box, local_probe_position(i, j, k));
  }
};

// A volume with density.count() copies of `fill`, all valid, and no overrides.
ProbeVolume make_probe_volume(const OrientedBox& box, const ProbeGridDims& density, const Vec3& fade_distance,
                              const RadianceSh& fill = {});

// The fade curve: smoothstep(0, 1, t) = t^2 (3 - 2t) for t in [0, 1]. Its slope is zero at both
// ends (no visible crease where the fade starts) and s(t) + s(1 - t) = 1, so two volumes whose
// fade regions overlap exactly sum to a weight of one across the whole overlap.
constexpr float fade_curve(float t) {
  t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
  return t * t * (3.0f - 2.0f * t);
}

// The volume's fade weight at a box-local point: prod_a fade_curve((h_a - |l_a|) / f_a).
// 1 in the inner box, 0 on and outside the outer box, continuous (and C1) everywhere.
// NaN coordinates give 0.
inline float volume_fade_weight(const Vec3& local, const Vec3& half_extents, const Vec3& fade_distance) {
  float w = 1.0f;
  for (int a = 0; a < 3; ++a) {
    const float t = (half_extents[a] - std::fabs(local[a])) / fade_distance[a];
    w *= (t > 0.0f) ? fade_curve(t) : 0.0f;  // (t > 0) is false for NaN
  }
  return w;
}

}  // namespace probekit
