// Occluder-plane fitting for probe visibility (probe_visibility.h).
#include "probekit/bake/probe_visibility.h"

#include <algorithm>
#include <cmath>

namespace probekit::bake {

namespace {

struct OctantRay {
  Vec3 direction;           // world, unit
  float free = 0.0f;        // distance to the hit, or the ray's length when it met nothing
  float cell_begin = 0.0f;  // the part of the ray inside the cell the octant faces:
  float cell_end = 0.0f;    // [cell_begin, cell_end], empty (end <= begin) when it misses the cell
  bool hit = false;
  Vec3 normal;  // the hit's surface normal, facing the probe
};

// The part [begin, end] of a ray from `from` (box-local, relative to the grid point) along
// local direction d inside the box [0, extent] (each axis mirrored to the octant's signs, so
// extent >= 0); end <= begin when the ray misses it. A relocated probe's rays may start outside.
void cell_segment(const Vec3& from, const Vec3& d, const Vec3& extent, float& begin, float& end) {
  begin = 0.0f;
  end = kInfinity;
  for (int a = 0; a < 3; ++a) {
    if (std::fabs(d[a]) < 1e-12f) {
      if (from[a] < 0.0f || from[a] > extent[a]) end = 0.0f;
      continue;
    }
    float t0 = (0.0f - from[a]) / d[a], t1 = (extent[a] - from[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    begin = std::max(begin, t0);
    end = std::min(end, t1);
  }
}

// Direction k of the octant pattern in box-local coordinates, all components >= 0: z uniform
// in (0, 1) and a golden-ratio sequence in azimuth, which is uniform in area over the octant.
Vec3 pattern_direction(int k) {
  constexpr float kGolden = 0.6180339887f;
  const float z = (static_cast<float>(k) + 0.5f) / kVisibilityRaysPerOctant;
  const float turn = static_cast<float>(k) * kGolden;
  const float phi = 1.5707963268f * (turn - std::floor(turn));
  const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// Where ray j meets the plane of ray k's hit (infinity when it runs parallel or away).
float plane_distance(const OctantRay& k, const OctantRay& j) {
  const float den = dot(k.normal, j.direction);
  if (!(den < -1e-6f)) return kInfinity;
  return k.free * dot(k.normal, k.direction) / den;
}

// The best plane over one octant's rays (index of the ray whose hit defines it), or -1.
int best_plane(const std::array<OctantRay, kVisibilityRaysPerOctant>& rays, float tolerance) {
  int best = -1;
  int best_score = 0;
  for (int k = 0; k < kVisibilityRaysPerOctant; ++k) {
    const OctantRay& candidate = rays[static_cast<std::size_t>(k)];
    if (!candidate.hit) continue;
    int explained = 0, cut = 0;
    for (const OctantRay& j : rays) {
      // Only the part of a ray inside the cell matters: what the plane hides beyond the cell
      // no lookup of this probe asks about.
      const float t = plane_distance(candidate, j);
      const float seen = std::min(j.free, j.cell_end);  // where the ray stops seeing the cell
      if (j.hit && j.free >= j.cell_begin - tolerance && j.free <= j.cell_end + tolerance &&
          std::fabs(t - j.free) <= tolerance)
        ++explained;
      if (seen > j.cell_begin && t < seen - tolerance) ++cut;
    }
    const int score = explained - 2 * cut;
    if (explained >= kMinExplainedRays && score > best_score) {
      best = k;
      best_score = score;
    }
  }
  return best;
}

}  // namespace

std::array<std::uint32_t, kOctantsPerProbe> fit_occluder_planes(const Tracer& tracer, const Vec3& eye, const Vec3& grid,
                                                                const OrientedBox& box, const Vec3& cell,
                                                                float cell_diagonal, RayCounts& counts) {
  const Mat3 to_world = to_mat3(box.rotation);
  const Mat3 to_local = transpose(to_world);
  const Vec3 eye_local = to_local * (eye - grid);
  const float range = 1.5f * cell_diagonal;
  const float tolerance = kPlaneTolerance * cell_diagonal;
  std::array<std::uint32_t, kOctantsPerProbe> words{};
  std::array<OctantRay, kVisibilityRaysPerOctant> rays;
  for (int octant = 0; octant < kOctantsPerProbe; ++octant) {
    const Vec3 sign{octant & 1 ? 1.0f : -1.0f, octant & 2 ? 1.0f : -1.0f, octant & 4 ? 1.0f : -1.0f};
    for (int k = 0; k < kVisibilityRaysPerOctant; ++k) {
      const Vec3 local = pattern_direction(k);
      OctantRay& r = rays[static_cast<std::size_t>(k)];
      r.direction = normalize(to_world * Vec3{local.x * sign.x, local.y * sign.y, local.z * sign.z});
      cell_segment({eye_local.x * sign.x, eye_local.y * sign.y, eye_local.z * sign.z}, local, cell, r.cell_begin,
                   r.cell_end);
      Ray ray;
      ray.origin = eye;
      ray.direction = r.direction;
      ray.tfar = range;
      const Hit hit = tracer.intersect(ray);
      ++counts.intersect;
      r.hit = hit.valid();
      r.free = r.hit ? hit.t : range;
      if (r.hit) {
        const Vec3 n = tracer.front_normal(hit.mesh, hit.triangle);
        r.normal = dot(n, r.direction) > 0.0f ? n * -1.0f : n;
      }
    }
    const int best = best_plane(rays, tolerance);
    if (best < 0) continue;
    const OctantRay& r = rays[static_cast<std::size_t>(best)];
    const Vec3 on_plane = eye + r.direction * r.free;
    const float offset = -dot(r.normal, on_plane - grid);
    if (offset >= cell_diagonal) continue;  // beyond every point of the probe's cells
    words[static_cast<std::size_t>(octant)] = encode_occluder_plane({to_local * r.normal, offset}, cell_diagonal);
  }
  return words;
}

Vec3 octant_cell_extent(const ProbeVolume& volume) {
  Vec3 extent = probe_spacing(volume);
  for (int a = 0; a < 3; ++a) {
    if (volume.density[a] == 1) extent[a] = volume.box.half_extents[a];
  }
  return extent;
}

}  // namespace probekit::bake
