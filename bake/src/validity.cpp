// Invalid-probe classification, DDGI-style relocation candidates and neighbour fill
// (validity.h).
#include "probekit/bake/validity.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "probekit/runtime/world/visibility.h"

namespace probekit::bake {

namespace {
Vec3 walk_direction(const Vec3& c) { return c * (1.0f / length(c)); }
}  // namespace

InvalidReason classify_probe(const CaptureStats& stats, const ValiditySettings& settings) {
  if (stats.rays == 0) return InvalidReason::outside_world;
  if (stats.back_face_ratio() > settings.back_face_threshold) return InvalidReason::inside_geometry;
  if (stats.solid_rays > 0 && stats.solid_back_ratio() > settings.solid_threshold) return InvalidReason::inside_solid;
  if (stats.enclosure > 0.0f && stats.near_ratio() >= settings.enclosed_share) return InvalidReason::enclosed;
  if (stats.front_hits_in_reach == 0) return InvalidReason::outside_world;
  return InvalidReason::none;
}

InvalidReason classify_probe(const CaptureStats& stats, float back_face_threshold) {
  ValiditySettings settings;
  settings.back_face_threshold = back_face_threshold;
  return classify_probe(stats, settings);
}

Vec3 cell_spacing(const ProbeVolume& volume) { return probe_spacing(volume); }

float volume_reach(const ProbeVolume& volume, const ValiditySettings& settings) {
  if (settings.reach > 0.0f) return settings.reach;
  return kDefaultReachCells * length(cell_spacing(volume));
}

float volume_enclosure(const ProbeVolume& volume, const ValiditySettings& settings) {
  const Vec3 s = cell_spacing(volume);
  return std::min(settings.enclosure_cells * std::min({s.x, s.y, s.z}), kMaxEnclosureDistance);
}

namespace {

// Scales a local offset down (keeping its direction) until every component is within its bound.
Vec3 clamp_to_cell(const Vec3& local, const Vec3& bound) {
  float scale = 1.0f;
  for (int a = 0; a < 3; ++a) {
    const float m = std::fabs(local[a]);
    if (m > bound[a]) scale = std::min(scale, bound[a] / m);
  }
  return local * scale;
}

}  // namespace

std::vector<Vec3> relocation_candidates(const CaptureStats& stats, const OrientedBox& box, const Vec3& spacing,
                                        float max_relocation) {
  std::vector<Vec3> out;
  if (!(max_relocation > 0.0f)) return out;
  const Mat3 to_world = to_mat3(box.rotation);
  const Mat3 to_local = transpose(to_world);
  const Vec3 bound = spacing * max_relocation;
  const float margin = 0.05f * std::min({spacing.x, spacing.y, spacing.z});
  const auto push_local = [&](const Vec3& local) {
    const Vec3 c = clamp_to_cell(local, bound);
    if (dot(c, c) > 0.0f) out.push_back(to_world * c);
  };

  // 1. Through the nearest back face (of a single-sided surface, else of a closed solid): the
  //    probe is most likely just behind it.
  if (std::isfinite(stats.nearest_back)) {
    push_local(to_local * (stats.nearest_back_direction * (stats.nearest_back + margin)));
  } else if (std::isfinite(stats.nearest_solid_back)) {
    push_local(to_local * (stats.nearest_solid_back_direction * (stats.nearest_solid_back + margin)));
  }
  // 2. Towards the nearest front face (a probe outside the world, or one whose way out is
  //    the surface it sees): as far as the cell allows, then half way.
  if (std::isfinite(stats.nearest_front)) {
    const Vec3 d = to_local * stats.nearest_front_direction;
    push_local(d * (stats.nearest_front * 2.0f));
    push_local(clamp_to_cell(d * (stats.nearest_front * 2.0f), bound) * 0.5f);
  }
  // 3. The 26 directions of the cell's neighbours, at half and then full distance.
  for (const float scale : {0.5f, 1.0f}) {
    for (int k = -1; k <= 1; ++k) {
      for (int j = -1; j <= 1; ++j) {
        for (int i = -1; i <= 1; ++i) {
          if (i == 0 && j == 0 && k == 0) continue;
          out.push_back(to_world * Vec3{static_cast<float>(i) * bound.x * scale,
                                        static_cast<float>(j) * bound.y * scale,
                                        static_cast<float>(k) * bound.z * scale});
        }
      }
    }
  }
  return out;
}

namespace {

// The surfaces along a segment from p of direction dir and length distance. Surfaces after
// the first are found by restarting just past each hit, at most kMaxCrossings
// of them; more, and the segment is given up (overflow).
class SegmentWalk {
 public:
  static constexpr int kMaxCrossings = 8;

  SegmentWalk(const Tracer& tracer, const ClosedSolids& solids, RayCounts& counts)
      : tracer_(tracer), solids_(solids), counts_(counts) {}

  // Calls on_hit(hit, solid) for every surface along the segment, in order. Returns false on
  // overflow.
  template <typename OnHit>
  bool walk(const Vec3& p, const Vec3& dir, float distance, OnHit&& on_hit) {
    float t = 0.0f;
    for (int n = 0; n < kMaxCrossings; ++n) {
      Ray ray;
      ray.origin = p;
      ray.direction = dir;
      ray.tnear = t;
      ray.tfar = distance;
      const Hit hit = tracer_.intersect(ray);
      ++counts_.intersect;
      if (!hit.valid()) return true;
      const std::uint32_t solid = solids_.solid(hit.mesh, hit.triangle);
      on_hit(hit, solid);
      t = hit.t + 1e-4f * std::max(hit.t, 1e-2f);
      if (!(t < distance)) return true;
    }
    return false;
  }

 private:
  const Tracer& tracer_;
  const ClosedSolids& solids_;
  RayCounts& counts_;
};

std::vector<Vec3> capped(std::vector<Vec3> candidates) {
  if (candidates.size() > kMaxRelocationSurveys) candidates.resize(kMaxRelocationSurveys);
  return candidates;
}

}  // namespace

std::vector<Vec3> plan_relocation(const Tracer& tracer, const Vec3& p, const CaptureStats& stats, InvalidReason reason,
                                  const OrientedBox& box, const Vec3& spacing, const ValiditySettings& settings,
                                  RayCounts& counts, const ClosedSolids& solids) {
  std::vector<Vec3> candidates = relocation_candidates(stats, box, spacing, settings.max_relocation);
  const bool in_solid = reason == InvalidReason::inside_solid;
  if (reason != InvalidReason::inside_geometry && !in_solid) return capped(std::move(candidates));
  const bool slanted = stats.back_face_ratio() < kParallaxShare * settings.back_face_threshold;
  const bool has_back = std::isfinite(stats.nearest_back);
  // The first hit along a ray: 1 for the back of a single-sided surface, 0 for a front (or
  // double-sided) one, -1 for none.
  const auto first_side = [&](const Vec3& origin, const Vec3& dir, float tfar) {
    Ray ray;
    ray.origin = origin;
    ray.direction = dir;
    ray.tfar = tfar;
    const Hit hit = tracer.intersect(ray);
    ++counts.intersect;
    if (!hit.valid()) return -1;
    return !tracer.mesh_double_sided(hit.mesh) && dot(tracer.front_normal(hit.mesh, hit.triangle), dir) > 0.0f ? 1 : 0;
  };
  // The last surface the segment from p to p + c passes through that bounds a solid (a
  // single-sided one, or any triangle of a closed solid, closed_solids.h): 1 when the segment
  // comes out through its back, 0 when it goes in through its front, -1 for none. An open
  // double-sided surface (foliage, a fence, a quad deck) bounds no solid: passing it changes
  // nothing. A segment through more than SegmentWalk::kMaxCrossings surfaces is treated as
  // going in.
  SegmentWalk walk(tracer, solids, counts);
  const auto last_side = [&](const Vec3& c) {
    const float distance = length(c);
    int side = -1;
    const bool complete = walk.walk(p, c * (1.0f / distance), distance, [&](const Hit& hit, std::uint32_t solid) {
      if (solid != kNoSolid || !tracer.mesh_double_sided(hit.mesh)) {
        side = dot(tracer.front_normal(hit.mesh, hit.triangle), walk_direction(c)) > 0.0f ? 1 : 0;
      }
    });
    return complete ? side : 0;
  };
  std::vector<Vec3> crossing, open;
  for (const Vec3& c : candidates) {
    const int side = last_side(c);
    if (side == 1) {
      crossing.push_back(c);
    } else if (side == -1 && !in_solid) {
      // Still in the probe's pocket. Worth a survey when the probe only sees back faces at a
      // slant, or when the candidate is no longer behind the surface the probe was nearest to
      // (it has moved out from under a deck's edge, not along under it).
      if (slanted || !has_back || first_side(p + c, stats.nearest_back_direction, kInfinity) != 1) open.push_back(c);
    }
  }
  crossing.insert(crossing.end(), open.begin(), open.end());
  return capped(std::move(crossing));
}

std::size_t fill_invalid_probes(const ProbeVolume& volume, std::span<RadianceSh> probes,
                                std::span<const std::uint8_t> usable, const RadianceSh& fallback,
                                std::size_t* unfilled) {
  const ProbeGridDims& d = volume.density;
  const std::size_t count = probes.size();
  std::vector<std::uint8_t> have(usable.begin(), usable.end());
  const Vec3 spacing = cell_spacing(volume);
  std::size_t filled = 0;

  std::vector<std::size_t> ring;
  std::vector<RadianceSh> ring_values;
  for (;;) {
    ring.clear();
    ring_values.clear();
    for (std::uint32_t k = 0; k < d.z; ++k) {
      for (std::uint32_t j = 0; j < d.y; ++j) {
        for (std::uint32_t i = 0; i < d.x; ++i) {
          const std::size_t index = volume.probe_index(i, j, k);
          if (have[index]) continue;
          RadianceSh sum{};
          double weight = 0.0;
          for (int dk = -1; dk <= 1; ++dk) {
            for (int dj = -1; dj <= 1; ++dj) {
              for (int di = -1; di <= 1; ++di) {
                const long long ni = static_cast<long long>(i) + di;
                const long long nj = static_cast<long long>(j) + dj;
                const long long nk = static_cast<long long>(k) + dk;
                if ((di == 0 && dj == 0 && dk == 0) || ni < 0 || nj < 0 || nk < 0 || ni >= d.x || nj >= d.y ||
                    nk >= d.z) {
                  continue;
                }
                const std::size_t n = volume.probe_index(static_cast<std::uint32_t>(ni), static_cast<std::uint32_t>(nj),
                                                         static_cast<std::uint32_t>(nk));
                if (!have[n]) continue;
                const Vec3 offset{spacing.x * static_cast<float>(di), spacing.y * static_cast<float>(dj),
                                  spacing.z * static_cast<float>(dk)};
                const float w = 1.0f / dot(offset, offset);
                sum += probes[n] * w;
                weight += static_cast<double>(w);
              }
            }
          }
          if (weight > 0.0) {
            ring.push_back(index);
            ring_values.push_back(sum * static_cast<float>(1.0 / weight));
          }
        }
      }
    }
    if (ring.empty()) break;
    for (std::size_t r = 0; r < ring.size(); ++r) {
      probes[ring[r]] = ring_values[r];
      have[ring[r]] = 1;
    }
    filled += ring.size();
  }
  std::size_t left = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (!have[i]) {
      probes[i] = fallback;
      ++left;
    }
  }
  if (unfilled != nullptr) *unfilled = left;
  return filled;
}

}  // namespace probekit::bake
