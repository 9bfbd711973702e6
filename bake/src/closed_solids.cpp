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

// Every use of an edge by a triangle (over all meshes, vertices welded), grouped: the uses of
// one undirected edge are consecutive, group e spans [group_begin[e], group_begin[e + 1]).
struct EdgeTable {
  std::vector<std::uint32_t> first;   // per mesh, its first triangle's global index; then the total
  std::vector<std::uint8_t> skipped;  // per triangle: degenerate once welded, or of a cut-out material
  std::vector<EdgeUse> uses;
  std::vector<std::size_t> group_begin;
  std::vector<std::array<std::uint32_t, 3>> groups_of;  // per triangle, its three edge groups
  std::uint32_t triangles() const { return first.back(); }
  std::size_t groups() const { return group_begin.size() - 1; }
};

void collect_uses(const scene::Scene& scene, EdgeTable& table) {
  VertexWelder welder(weld_tolerance(scene));
  table.first.assign(scene.meshes.size() + 1, 0);
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    table.first[m + 1] = table.first[m] + static_cast<std::uint32_t>(scene.meshes[m].indices.size() / 3);
  }
  table.skipped.assign(table.triangles(), 0);
  table.uses.reserve(static_cast<std::size_t>(table.triangles()) * 3);
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const scene::Mesh& mesh = scene.meshes[m];
    if (mesh.material >= scene.materials.size() || !may_bound_solid(scene.materials[mesh.material])) {
      std::fill(table.skipped.begin() + table.first[m], table.skipped.begin() + table.first[m + 1], std::uint8_t{1});
      continue;
    }
    std::vector<std::uint32_t> ids(mesh.positions.size());
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) ids[v] = welder.weld(mesh.positions[v]);
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const std::uint32_t tri = table.first[m] + static_cast<std::uint32_t>(t / 3);
      const std::uint32_t a = ids[mesh.indices[t]], b = ids[mesh.indices[t + 1]], c = ids[mesh.indices[t + 2]];
      if (a == b || b == c || a == c) {
        table.skipped[tri] = 1;
        continue;
      }
      for (const auto& [u, v] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
        table.uses.push_back({(static_cast<std::uint64_t>(std::min(u, v)) << 32) | std::max(u, v), tri, u < v});
      }
    }
  }
}

EdgeTable edge_table(const scene::Scene& scene) {
  EdgeTable table;
  collect_uses(scene, table);
  std::vector<EdgeUse>& uses = table.uses;
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.edge != y.edge ? x.edge < y.edge : x.triangle < y.triangle;
  });
  table.groups_of.resize(table.triangles());
  std::vector<std::uint8_t> filled(table.triangles(), 0);
  for (std::size_t i = 0; i < uses.size(); ++i) {
    if (i == 0 || uses[i].edge != uses[i - 1].edge) table.group_begin.push_back(i);
    const std::uint32_t t = uses[i].triangle;
    table.groups_of[t][filled[t]++] = static_cast<std::uint32_t>(table.group_begin.size() - 1);
  }
  table.group_begin.push_back(uses.size());
  return table;
}

// Peels open sheets off: a triangle with an edge no other live triangle uses cannot be part of a
// closed surface. Repeated until none is left, this removes every open surface, also one
// standing on a solid along shared edges (a barrier on a deck's edge). Returns the live ones.
std::vector<std::uint8_t> peel_open_sheets(const EdgeTable& table) {
  std::vector<std::uint32_t> live_uses(table.groups());
  for (std::size_t e = 0; e < table.groups(); ++e) {
    live_uses[e] = static_cast<std::uint32_t>(table.group_begin[e + 1] - table.group_begin[e]);
  }
  std::vector<std::uint8_t> alive(table.triangles(), 0);
  for (std::uint32_t t = 0; t < table.triangles(); ++t) alive[t] = table.skipped[t] ? 0 : 1;
  const auto is_loose = [&](std::uint32_t t) {
    const auto& g = table.groups_of[t];
    return alive[t] && (live_uses[g[0]] < 2 || live_uses[g[1]] < 2 || live_uses[g[2]] < 2);
  };
  std::vector<std::uint32_t> peel;
  for (std::uint32_t t = 0; t < table.triangles(); ++t) {
    if (is_loose(t)) peel.push_back(t);
  }
  while (!peel.empty()) {
    const std::uint32_t t = peel.back();
    peel.pop_back();
    if (!alive[t]) continue;
    alive[t] = 0;
    for (const std::uint32_t e : table.groups_of[t]) {
      if (--live_uses[e] != 1) continue;
      for (std::size_t i = table.group_begin[e]; i < table.group_begin[e + 1]; ++i) {
        if (is_loose(table.uses[i].triangle)) peel.push_back(table.uses[i].triangle);
      }
    }
  }
  return alive;
}

// Joins the live triangles sharing an edge into sets; marks open (in `open`, by root) every set
// with an edge its triangles do not use as often in each direction (neighbours wound against
// each other).
UnionFind join_sets(const EdgeTable& table, const std::vector<std::uint8_t>& alive, std::vector<std::uint8_t>& open) {
  UnionFind sets(table.triangles());
  std::vector<std::uint32_t> unbalanced;
  for (std::size_t e = 0; e < table.groups(); ++e) {
    long balance = 0;
    std::uint32_t any = kNoSolid;
    for (std::size_t i = table.group_begin[e]; i < table.group_begin[e + 1]; ++i) {
      const EdgeUse& use = table.uses[i];
      if (!alive[use.triangle]) continue;
      if (any != kNoSolid) sets.join(any, use.triangle);
      any = use.triangle;
      balance += use.forward ? 1 : -1;
    }
    if (balance != 0 && any != kNoSolid) unbalanced.push_back(any);
  }
  open.assign(table.triangles(), 0);
  for (const std::uint32_t t : unbalanced) open[sets.root(t)] = 1;
  return sets;
}

}  // namespace

ClosedSolids ClosedSolids::find(const scene::Scene& scene) {
  const EdgeTable table = edge_table(scene);
  const std::vector<std::uint8_t> alive = peel_open_sheets(table);
  std::vector<std::uint8_t> open;
  UnionFind sets = join_sets(table, alive, open);
  // Solid ids in the order of each set's first triangle.
  ClosedSolids out;
  std::vector<std::uint32_t> id_of_root(table.triangles(), kNoSolid);
  out.solid_of_.resize(scene.meshes.size());
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    std::vector<std::uint32_t>& ids = out.solid_of_[m];
    ids.assign(table.first[m + 1] - table.first[m], kNoSolid);
    for (std::uint32_t t = 0; t < ids.size(); ++t) {
      const std::uint32_t tri = table.first[m] + t;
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
