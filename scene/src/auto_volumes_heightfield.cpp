// The heightfield of automatic volume placement (auto_volumes_heightfield.h): triangles sampled
// at cell centres, merged into surfaces per cell, floors found by slope and clearance, joined
// into connected pieces by union-find.
#include "auto_volumes_heightfield.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numeric>

namespace probekit::scene::detail {
namespace {

constexpr float kWallNormalY = 0.17f;  // |n.y| below this (steeper than ~80 degrees): a wall, no floor or roof
constexpr std::uint64_t kMaxCells = 4u << 20;

enum SampleFlags : std::uint8_t { kWalkable = 1, kFollowed = 2 };

struct Sample {
  std::uint32_t cell;
  float y;
  std::uint8_t flags;
};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Samples one triangle at the centres of the cells its x-z projection covers.
void rasterise(const Heightfield& hf, const Vec3& a, const Vec3& b, const Vec3& c, std::uint8_t flags,
               std::vector<Sample>& out) {
  const float d = (b.x - a.x) * (c.z - a.z) - (c.x - a.x) * (b.z - a.z);
  const float lo_x = std::min({a.x, b.x, c.x}), hi_x = std::max({a.x, b.x, c.x});
  const float lo_z = std::min({a.z, b.z, c.z}), hi_z = std::max({a.z, b.z, c.z});
  const int ix0 = std::max(0, static_cast<int>(std::ceil((lo_x - hf.min_x) / hf.cell - 0.5f)));
  const int ix1 = std::min(hf.nx - 1, static_cast<int>(std::floor((hi_x - hf.min_x) / hf.cell - 0.5f)));
  const int iz0 = std::max(0, static_cast<int>(std::ceil((lo_z - hf.min_z) / hf.cell - 0.5f)));
  const int iz1 = std::min(hf.nz - 1, static_cast<int>(std::floor((hi_z - hf.min_z) / hf.cell - 0.5f)));
  bool any = false;
  if (std::fabs(d) > 1e-12f) {
    for (int iz = iz0; iz <= iz1; ++iz) {
      for (int ix = ix0; ix <= ix1; ++ix) {
        const Vec3 p = hf.cell_centre(ix, iz, 0.0f);
        const float w1 = ((p.x - a.x) * (c.z - a.z) - (c.x - a.x) * (p.z - a.z)) / d;
        const float w2 = ((b.x - a.x) * (p.z - a.z) - (p.x - a.x) * (b.z - a.z)) / d;
        const float w0 = 1.0f - w1 - w2;
        if (w0 < -1e-5f || w1 < -1e-5f || w2 < -1e-5f) continue;
        out.push_back({static_cast<std::uint32_t>(hf.cell_index(ix, iz)), w0 * a.y + w1 * b.y + w2 * c.y, flags});
        any = true;
      }
    }
  }
  if (any) return;
  const Vec3 centroid = (a + b + c) * (1.0f / 3.0f);
  int ix = 0, iz = 0;
  if (hf.cell_of(centroid.x, centroid.z, ix, iz)) {
    out.push_back({static_cast<std::uint32_t>(hf.cell_index(ix, iz)), centroid.y, flags});
  }
}

std::vector<Sample> sample_scene(const Scene& scene, const Heightfield& hf, const AutoVolumeSettings& st,
                                 const std::vector<bool>& followed, bool follow_only) {
  const float cos_slope = std::cos(st.max_slope_deg * kPi / 180.0f);
  std::vector<Sample> samples;
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const Mesh& mesh = scene.meshes[m];
    const bool double_sided = scene.materials[mesh.material].double_sided;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
      const Vec3& a = mesh.positions[mesh.indices[3 * t]];
      const Vec3& b = mesh.positions[mesh.indices[3 * t + 1]];
      const Vec3& c = mesh.positions[mesh.indices[3 * t + 2]];
      const Vec3 n = cross(b - a, c - a);
      const float len = length(n);
      if (!(len > 0.0f) || std::fabs(n.y / len) < kWallNormalY) continue;
      const bool walk = walkable_normal(n * (1.0f / len), double_sided, cos_slope) && (!follow_only || followed[m]);
      const std::uint8_t flags =
          static_cast<std::uint8_t>((walk ? kWalkable : 0) | (walk && followed[m] ? kFollowed : 0));
      rasterise(hf, a, b, c, flags, samples);
    }
  }
  std::sort(samples.begin(), samples.end(),
            [](const Sample& p, const Sample& q) { return p.cell != q.cell ? p.cell < q.cell : p.y < q.y; });
  return samples;
}

struct Surface {
  float y;
  std::uint8_t flags;
};

// Merges one cell's sorted samples into surfaces and appends its floors and surfaces.
void build_cell(const Sample* begin, const Sample* end, Heightfield& hf) {
  std::vector<Surface> merged;
  for (const Sample* s = begin; s != end; ++s) {
    if (!merged.empty() && s->y - merged.back().y <= kLayerMerge) {
      merged.back().y = s->y;
      merged.back().flags |= s->flags;
    } else {
      merged.push_back({s->y, s->flags});
    }
  }
  for (std::size_t i = 0; i < merged.size(); ++i) {
    hf.surfaces.push_back(merged[i].y);
    if ((merged[i].flags & kWalkable) == 0) continue;
    Floor f;
    f.y = merged[i].y;
    f.ceiling = i + 1 < merged.size() ? merged[i + 1].y : kNoCeiling;
    f.followed = (merged[i].flags & kFollowed) != 0;
    hf.floors.push_back(f);
  }
}

bool inside_region(const std::optional<Aabb>& region, const Vec3& p) {
  if (!region) return true;
  return p.x >= region->min.x && p.x <= region->max.x && p.y >= region->min.y && p.y <= region->max.y &&
         p.z >= region->min.z && p.z <= region->max.z;
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

// Joins accepted floors of neighbouring cells and drops the pieces smaller than min_island_m2.
void drop_islands(Heightfield& hf, const AutoVolumeSettings& st) {
  std::vector<std::uint32_t> parent(hf.floors.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto join = [&](std::size_t cell_a, std::size_t cell_b) {
    for (std::uint32_t i = hf.first[cell_a]; i < hf.first[cell_a + 1]; ++i) {
      if (!hf.floors[i].accepted) continue;
      for (std::uint32_t j = hf.first[cell_b]; j < hf.first[cell_b + 1]; ++j) {
        if (hf.floors[j].accepted && std::fabs(hf.floors[i].y - hf.floors[j].y) <= st.step_height_m) {
          parent[find_root(parent, i)] = find_root(parent, j);
        }
      }
    }
  };
  for (int iz = 0; iz < hf.nz; ++iz) {
    for (int ix = 0; ix < hf.nx; ++ix) {
      if (ix + 1 < hf.nx) join(hf.cell_index(ix, iz), hf.cell_index(ix + 1, iz));
      if (iz + 1 < hf.nz) join(hf.cell_index(ix, iz), hf.cell_index(ix, iz + 1));
    }
  }
  std::vector<std::uint32_t> size(hf.floors.size(), 0);
  for (std::uint32_t i = 0; i < hf.floors.size(); ++i) {
    if (hf.floors[i].accepted) ++size[find_root(parent, i)];
  }
  const double cell_area = static_cast<double>(hf.cell) * static_cast<double>(hf.cell);
  for (std::uint32_t i = 0; i < hf.floors.size(); ++i) {
    Floor& f = hf.floors[i];
    if (!f.accepted) continue;
    f.component = find_root(parent, i);
    f.accepted = static_cast<double>(size[f.component]) * cell_area >= static_cast<double>(st.min_island_m2);
  }
}

}  // namespace

bool Heightfield::cell_of(float x, float z, int& ix, int& iz) const {
  const float fx = std::floor((x - min_x) / cell), fz = std::floor((z - min_z) / cell);
  if (!(fx >= 0.0f && fz >= 0.0f && fx < static_cast<float>(nx) && fz < static_cast<float>(nz))) return false;
  ix = static_cast<int>(fx);
  iz = static_cast<int>(fz);
  return true;
}

const Floor* Heightfield::floor_near(int ix, int iz, float y, float tolerance) const {
  const std::size_t c = cell_index(ix, iz);
  const Floor* best = nullptr;
  for (std::uint32_t i = first[c]; i < first[c + 1]; ++i) {
    const float d = std::fabs(floors[i].y - y);
    if (d <= tolerance && (best == nullptr || d < std::fabs(best->y - y))) best = &floors[i];
  }
  return best;
}

bool Heightfield::ground_under(int ix, int iz, float y, float tolerance, float& ground, float& ceiling) const {
  const std::size_t c = cell_index(ix, iz);
  bool found = false;
  ceiling = kNoCeiling;
  for (std::uint32_t i = surface_first[c]; i < surface_first[c + 1]; ++i) {
    if (surfaces[i] <= y + tolerance) {
      ground = surfaces[i];
      found = true;
    } else {
      ceiling = surfaces[i];
      break;
    }
  }
  return found;
}

std::vector<bool> followed_meshes(const Scene& scene, const std::vector<std::string>& names) {
  std::vector<bool> out(scene.meshes.size(), false);
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const std::string mesh = lower(scene.meshes[m].name);
    const std::string material = lower(scene.materials[scene.meshes[m].material].name);
    for (const std::string& name : names) {
      const std::string n = lower(name);
      if (mesh.find(n) != std::string::npos || material.find(n) != std::string::npos) out[m] = true;
    }
  }
  return out;
}

bool walkable_normal(const Vec3& normal, bool double_sided, float cos_max_slope) {
  return (double_sided ? std::fabs(normal.y) : normal.y) >= cos_max_slope;
}

Aabb placement_extent(const Scene& scene, const AutoVolumeSettings& st, const std::vector<bool>& followed) {
  Aabb b = scene.bounds;
  if (!st.follow.empty() && st.path.empty()) {
    b = Aabb{{1e30f, 1e30f, 1e30f}, {-1e30f, -1e30f, -1e30f}};
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
      if (!followed[m]) continue;
      b.min = min(b.min, scene.meshes[m].bounds.min);
      b.max = max(b.max, scene.meshes[m].bounds.max);
    }
  }
  if (st.region) {
    b.min = max(b.min, st.region->min);
    b.max = min(b.max, st.region->max);
  }
  return b;
}

float choose_cell_size(const Aabb& b, const AutoVolumeSettings& st) {
  if (st.cell_m > 0.0f) return st.cell_m;
  const double w = std::max(0.0f, b.max.x - b.min.x), d = std::max(0.0f, b.max.z - b.min.z);
  float cell = 0.5f;
  while ((w / static_cast<double>(cell) + 1.0) * (d / static_cast<double>(cell) + 1.0) > static_cast<double>(kMaxCells))
    cell *= 1.25f;
  return cell;
}

Heightfield build_heightfield(const Scene& scene, const AutoVolumeSettings& st, const std::vector<bool>& followed,
                              bool follow_only, float cell) {
  Heightfield hf;
  const Aabb b = placement_extent(scene, st, followed);
  hf.cell = cell;
  hf.min_x = b.min.x;
  hf.min_z = b.min.z;
  hf.nx = std::max(1, static_cast<int>(std::ceil(std::max(0.0f, b.max.x - b.min.x) / cell)));
  hf.nz = std::max(1, static_cast<int>(std::ceil(std::max(0.0f, b.max.z - b.min.z) / cell)));
  const std::vector<Sample> samples = sample_scene(scene, hf, st, followed, follow_only);
  const std::size_t cells = static_cast<std::size_t>(hf.nx) * static_cast<std::size_t>(hf.nz);
  hf.first.assign(cells + 1, 0);
  hf.surface_first.assign(cells + 1, 0);
  std::size_t s = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    hf.first[c] = static_cast<std::uint32_t>(hf.floors.size());
    hf.surface_first[c] = static_cast<std::uint32_t>(hf.surfaces.size());
    const std::size_t begin = s;
    while (s < samples.size() && samples[s].cell == c) ++s;
    if (s > begin) build_cell(samples.data() + begin, samples.data() + s, hf);
  }
  hf.first[cells] = static_cast<std::uint32_t>(hf.floors.size());
  hf.surface_first[cells] = static_cast<std::uint32_t>(hf.surfaces.size());
  for (int iz = 0; iz < hf.nz; ++iz) {
    for (int ix = 0; ix < hf.nx; ++ix) {
      const std::size_t c = hf.cell_index(ix, iz);
      for (std::uint32_t i = hf.first[c]; i < hf.first[c + 1]; ++i) {
        Floor& f = hf.floors[i];
        f.accepted = f.ceiling - f.y >= st.agent_height_m && inside_region(st.region, hf.cell_centre(ix, iz, f.y));
      }
    }
  }
  drop_islands(hf, st);
  return hf;
}

}  // namespace probekit::scene::detail
