// Closed solids by directed-edge matching over welded vertices, and the survey through open
// surfaces to the first closed-solid hit (closed_solids.h).
#include "probekit/bake/closed_solids.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <utility>

#include "probekit/bake/rng.h"

namespace probekit::bake {

namespace {

// Welds positions closer than `tolerance` (per axis) into one vertex id. The hash grid's cells
// are twice the tolerance, so a position's neighbours within it lie in its own cell or in the
// one cell per axis on the side it is nearer to: eight cells to look in.
class VertexWelder {
 public:
  explicit VertexWelder(float tolerance) : tolerance_(tolerance), cell_(2.0f * tolerance) {}

  std::uint32_t weld(const Vec3& p) {
    std::array<std::int64_t, 3> base{};
    std::array<std::int64_t, 3> step{};
    for (int a = 0; a < 3; ++a) {
      const double c = static_cast<double>(p[a]) / static_cast<double>(cell_);
      const double f = std::floor(c);
      base[static_cast<std::size_t>(a)] = static_cast<std::int64_t>(f);
      step[static_cast<std::size_t>(a)] = c - f < 0.5 ? -1 : 1;
    }
    for (int corner = 0; corner < 8; ++corner) {
      std::array<std::int64_t, 3> k = base;
      for (int a = 0; a < 3; ++a) {
        if ((corner >> a) & 1) k[static_cast<std::size_t>(a)] += step[static_cast<std::size_t>(a)];
      }
      const auto it = cells_.find(key(k));
      if (it == cells_.end()) continue;
      for (const std::uint32_t id : it->second) {
        const Vec3& q = positions_[id];
        if (std::fabs(q.x - p.x) <= tolerance_ && std::fabs(q.y - p.y) <= tolerance_ &&
            std::fabs(q.z - p.z) <= tolerance_) {
          return id;
        }
      }
    }
    const auto id = static_cast<std::uint32_t>(positions_.size());
    positions_.push_back(p);
    cells_[key(base)].push_back(id);
    return id;
  }

 private:
  static std::uint64_t key(const std::array<std::int64_t, 3>& k) {
    return hash_key(
        {static_cast<std::uint64_t>(k[0]), static_cast<std::uint64_t>(k[1]), static_cast<std::uint64_t>(k[2])});
  }

  float tolerance_;
  float cell_;
  std::vector<Vec3> positions_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  std::uint32_t root(std::uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = root(a);
    b = root(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::uint32_t> parent_;
};

// The weld tolerance: a millionth of the scene's extent, so coordinates a few rounding steps
// apart meet and distinct corners of millimetre-sized detail do not.
float weld_tolerance(const scene::Scene& scene) {
  float extent = 0.0f;
  for (const scene::Mesh& m : scene.meshes) {
    for (const Vec3& p : m.positions) extent = std::max({extent, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
  }
  return std::max(1e-6f * extent, 1e-6f);
}

struct EdgeUse {
  std::uint64_t edge;      // the smaller welded vertex id in the high half
  std::uint32_t triangle;  // global index
  bool forward;            // the triangle runs along it from the smaller id to the larger
};

// Cut-outs and blended surfaces let light through their holes: they bound nothing.
bool may_bound_solid(const scene::Material& m) { return m.alpha_mode == scene::AlphaMode::opaque; }

}  // namespace

ClosedSolids ClosedSolids::find(const scene::Scene& scene) {
  ClosedSolids out;
  VertexWelder welder(weld_tolerance(scene));
  std::vector<std::uint32_t> first(scene.meshes.size() + 1, 0);
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    first[m + 1] = first[m] + static_cast<std::uint32_t>(scene.meshes[m].indices.size() / 3);
  }
  const std::uint32_t triangles = first.back();
  std::vector<EdgeUse> edges;
  edges.reserve(static_cast<std::size_t>(triangles) * 3);
  std::vector<std::uint8_t> degenerate(triangles, 0);
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const scene::Mesh& mesh = scene.meshes[m];
    if (mesh.material >= scene.materials.size() || !may_bound_solid(scene.materials[mesh.material])) {
      std::fill(degenerate.begin() + first[m], degenerate.begin() + first[m + 1], std::uint8_t{1});
      continue;
    }
    std::vector<std::uint32_t> ids(mesh.positions.size());
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) ids[v] = welder.weld(mesh.positions[v]);
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const std::uint32_t tri = first[m] + static_cast<std::uint32_t>(t / 3);
      const std::uint32_t a = ids[mesh.indices[t]], b = ids[mesh.indices[t + 1]], c = ids[mesh.indices[t + 2]];
      if (a == b || b == c || a == c) {
        degenerate[tri] = 1;
        continue;
      }
      for (const auto& [u, v] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
        edges.push_back({(static_cast<std::uint64_t>(std::min(u, v)) << 32) | std::max(u, v), tri, u < v});
      }
    }
  }
  std::sort(edges.begin(), edges.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.edge != y.edge ? x.edge < y.edge : x.triangle < y.triangle;
  });

  // Edge groups: the uses of one undirected edge are consecutive.
  std::vector<std::size_t> group_begin;  // per edge id, into `edges`; one past the last at the end
  std::vector<std::uint32_t> edge_of_use(edges.size());
  for (std::size_t i = 0; i < edges.size(); ++i) {
    if (i == 0 || edges[i].edge != edges[i - 1].edge) group_begin.push_back(i);
    edge_of_use[i] = static_cast<std::uint32_t>(group_begin.size() - 1);
  }
  group_begin.push_back(edges.size());
  std::vector<std::array<std::uint32_t, 3>> edges_of(triangles);
  std::vector<std::uint8_t> filled(triangles, 0);
  for (std::size_t i = 0; i < edges.size(); ++i)
    edges_of[edges[i].triangle][filled[edges[i].triangle]++] = edge_of_use[i];

  // Peel open sheets off: a triangle with an edge no other live triangle uses cannot be part of
  // a closed surface. Repeated until none is left, this removes every open surface, also one
  // standing on a solid along shared edges (a barrier on a deck's edge).
  std::vector<std::uint32_t> uses(group_begin.size() - 1);
  for (std::size_t e = 0; e + 1 < group_begin.size(); ++e)
    uses[e] = static_cast<std::uint32_t>(group_begin[e + 1] - group_begin[e]);
  std::vector<std::uint8_t> alive(triangles, 0);
  for (std::uint32_t t = 0; t < triangles; ++t) alive[t] = degenerate[t] ? 0 : 1;
  std::vector<std::uint32_t> peel;
  const auto is_loose = [&](std::uint32_t t) {
    return alive[t] && (uses[edges_of[t][0]] < 2 || uses[edges_of[t][1]] < 2 || uses[edges_of[t][2]] < 2);
  };
  for (std::uint32_t t = 0; t < triangles; ++t) {
    if (is_loose(t)) peel.push_back(t);
  }
  while (!peel.empty()) {
    const std::uint32_t t = peel.back();
    peel.pop_back();
    if (!alive[t]) continue;
    alive[t] = 0;
    for (const std::uint32_t e : edges_of[t]) {
      if (--uses[e] != 1) continue;
      for (std::size_t i = group_begin[e]; i < group_begin[e + 1]; ++i) {
        if (is_loose(edges[i].triangle)) peel.push_back(edges[i].triangle);
      }
    }
  }

  // The live triangles sharing an edge are one set; an edge not used as often in each direction
  // by them (neighbours wound against each other) opens its set.
  UnionFind sets(triangles);
  std::vector<std::uint8_t> open(triangles, 0);
  std::vector<std::uint32_t> unbalanced;
  for (std::size_t e = 0; e + 1 < group_begin.size(); ++e) {
    long balance = 0;
    std::uint32_t any = kNoSolid;
    for (std::size_t i = group_begin[e]; i < group_begin[e + 1]; ++i) {
      if (!alive[edges[i].triangle]) continue;
      if (any != kNoSolid) sets.join(any, edges[i].triangle);
      any = edges[i].triangle;
      balance += edges[i].forward ? 1 : -1;
    }
    if (balance != 0 && any != kNoSolid) unbalanced.push_back(any);
  }
  for (const std::uint32_t t : unbalanced) open[sets.root(t)] = 1;

  // Solid ids in the order of each set's first triangle.
  std::vector<std::uint32_t> id_of_root(triangles, kNoSolid);
  out.solid_of_.resize(scene.meshes.size());
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    std::vector<std::uint32_t>& ids = out.solid_of_[m];
    ids.assign(first[m + 1] - first[m], kNoSolid);
    for (std::uint32_t t = 0; t < ids.size(); ++t) {
      const std::uint32_t tri = first[m] + t;
      if (!alive[tri]) continue;
      const std::uint32_t r = sets.root(tri);
      if (open[r]) continue;
      if (id_of_root[r] == kNoSolid) id_of_root[r] = static_cast<std::uint32_t>(out.count_++);
      ids[t] = id_of_root[r];
    }
  }
  return out;
}

namespace {

// A uniformly random rotation (Shoemake's method) from three numbers in [0, 1).
Mat3 random_rotation(Rng& rng) {
  const float u1 = rng.next_float(), u2 = rng.next_float(), u3 = rng.next_float();
  const float a = std::sqrt(1.0f - u1), b = std::sqrt(u1);
  const Quat q = normalize(Quat{a * std::sin(2.0f * kPi * u2), a * std::cos(2.0f * kPi * u2),
                                b * std::sin(2.0f * kPi * u3), b * std::cos(2.0f * kPi * u3)});
  return to_mat3(q);
}

// Direction i of a spherical Fibonacci set of n.
Vec3 fibonacci_direction(int i, int n) {
  const float z = 1.0f - (2.0f * static_cast<float>(i) + 1.0f) / static_cast<float>(n);
  const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
  const float phi = static_cast<float>(i) * 2.39996323f;  // the golden angle
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// The next start along a ray past a hit at t (relative, so it scales with the distance).
float past(float t) { return t + 1e-4f * std::max(t, 1e-2f); }

struct SurveyRay {
  Vec3 direction;
  float t = 0.0f;
  int hits = 0;
  bool done = false;
};

}  // namespace

void survey_solids(const Tracer& tracer, const ClosedSolids& solids, const Vec3& p, std::uint64_t key,
                   CaptureStats& stats, RayCounts& counts) {
  if (solids.empty()) return;
  Rng rng(key);
  const Mat3 turn = random_rotation(rng);
  std::array<SurveyRay, kSolidRays> rays{};
  for (int i = 0; i < kSolidRays; ++i)
    rays[static_cast<std::size_t>(i)].direction = turn * fibonacci_direction(i, kSolidRays);
  stats.solid_rays += kSolidRays;

  // Rounds: every ray still going is traced to its next hit, all together in one stream call.
  std::array<RTCRayHit, kSolidRays> batch{};
  std::array<std::size_t, kSolidRays> which{};
  for (;;) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      if (rays[i].done) continue;
      set_ray_hit(batch[n], p, rays[i].direction);
      batch[n].ray.tnear = rays[i].t;
      which[n++] = i;
    }
    if (n == 0) break;
    tracer.intersect(std::span<RTCRayHit>(batch.data(), n), RayCoherence::incoherent);
    counts.intersect += n;
    for (std::size_t k = 0; k < n; ++k) {
      SurveyRay& r = rays[which[k]];
      const RTCRayHit& rh = batch[k];
      r.done = true;
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      if (solids.solid(rh.hit.geomID, rh.hit.primID) != kNoSolid) {
        if (dot(tracer.front_normal(rh.hit.geomID, rh.hit.primID), r.direction) > 0.0f) {
          ++stats.solid_back_hits;
          if (rh.ray.tfar < stats.nearest_solid_back) {
            stats.nearest_solid_back = rh.ray.tfar;
            stats.nearest_solid_back_direction = r.direction;
          }
        }
        continue;
      }
      r.t = past(rh.ray.tfar);
      r.done = ++r.hits >= kMaxSolidHits || !std::isfinite(r.t);
    }
  }
}

}  // namespace probekit::bake
