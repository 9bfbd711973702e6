// Uniform-grid index over oriented boxes, with an exact box/cell overlap test when filling cells
// (the separating-axis theorem for two boxes: Gottschalk, Lin & Manocha 1996, "OBBTree").
#include "probekit/runtime/world/index.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>

#include "probekit/runtime/core/assert.h"

namespace probekit {
namespace {

// Every cell is widened by this fraction of its edge (plus an absolute millimetre) before the
// overlap test, so float rounding in the test can only add a candidate, never lose one.
constexpr float kCellPadFraction = 1.0e-3f;
constexpr float kCellPadAbsolute = 1.0e-3f;
// At most this many (cell, volume) pairs by the AABB bound (8 MiB of lists, and a bounded
// number of overlap tests while building); beyond it the cells grow.
constexpr std::uint64_t kMaxEntries = std::uint64_t{1} << 21;

std::pmr::memory_resource* or_default(std::pmr::memory_resource* m) {
  return m != nullptr ? m : std::pmr::get_default_resource();
}

std::size_t cells_along(float extent, float cell) {
  const double n = std::ceil(static_cast<double>(extent) / static_cast<double>(cell));
  return static_cast<std::size_t>(std::max(1.0, n));
}

}  // namespace

Aabb world_aabb(const OrientedBox& box) {
  const Mat3 r = to_mat3(box.rotation);
  Vec3 reach;
  for (int a = 0; a < 3; ++a) {
    reach[a] = std::fabs(r.m[static_cast<std::size_t>(a)][0]) * box.half_extents.x +
               std::fabs(r.m[static_cast<std::size_t>(a)][1]) * box.half_extents.y +
               std::fabs(r.m[static_cast<std::size_t>(a)][2]) * box.half_extents.z;
  }
  return {box.centre - reach, box.centre + reach};
}

bool box_overlaps_aabb(const OrientedBox& box, const Aabb& aabb) {
  // Work in the AABB's frame: its axes are the world axes, its centre c and half size e.
  const Vec3 c = (aabb.min + aabb.max) * 0.5f;
  const Vec3 e = (aabb.max - aabb.min) * 0.5f;
  const Mat3 r = to_mat3(box.rotation);  // column k is the box's k-th axis in world space
  const Vec3 h = box.half_extents;
  const Vec3 t = box.centre - c;
  // abs_r[i][k] = |world axis i . box axis k|, padded against parallel-edge degeneracy.
  std::array<std::array<float, 3>, 3> abs_r{};
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t k = 0; k < 3; ++k) abs_r[i][k] = std::fabs(r.m[i][k]) + 1.0e-6f;
  }
  // World axes.
  for (int i = 0; i < 3; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    const float rb = abs_r[iu][0] * h.x + abs_r[iu][1] * h.y + abs_r[iu][2] * h.z;
    if (std::fabs(t[i]) > e[i] + rb) return false;
  }
  // Box axes.
  for (int k = 0; k < 3; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    const float ra = abs_r[0][ku] * e.x + abs_r[1][ku] * e.y + abs_r[2][ku] * e.z;
    const float proj = t.x * r.m[0][ku] + t.y * r.m[1][ku] + t.z * r.m[2][ku];
    if (std::fabs(proj) > ra + h[k]) return false;
  }
  // Cross products of world axis i and box axis k.
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    const auto iu = static_cast<std::size_t>(i), i1u = static_cast<std::size_t>(i1), i2u = static_cast<std::size_t>(i2);
    for (int k = 0; k < 3; ++k) {
      const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
      const auto ku = static_cast<std::size_t>(k), k1u = static_cast<std::size_t>(k1),
                 k2u = static_cast<std::size_t>(k2);
      const float ra = e[i1] * abs_r[i2u][ku] + e[i2] * abs_r[i1u][ku];
      const float rb = h[k1] * abs_r[iu][k2u] + h[k2] * abs_r[iu][k1u];
      const float proj = t[i2] * r.m[i1u][ku] - t[i1] * r.m[i2u][ku];
      if (std::fabs(proj) > ra + rb) return false;
    }
  }
  return true;
}

VolumeIndex::VolumeIndex(const VolumeIndex& other)
    : bounds_(other.bounds_),
      origin_(other.origin_),
      cell_size_(other.cell_size_),
      inv_cell_size_(other.inv_cell_size_),
      cells_(other.cells_),
      extent_f_(other.extent_f_),
      max_candidates_(other.max_candidates_),
      cell_lists_(other.cell_lists_, other.cell_lists_.get_allocator()),
      entries_(other.entries_, other.entries_.get_allocator()) {}

VolumeIndex VolumeIndex::build(std::span<const OrientedBox> boxes, std::span<const std::int32_t> priorities,
                               const VolumeIndexSettings& settings, const BuildMemory& memory) {
  PROBEKIT_ASSERT(boxes.size() == priorities.size(), "one priority per box");
  PROBEKIT_ASSERT(settings.max_cells >= 1, "max_cells must be at least 1");
  // At most 2^24 cells: per-axis counts then stay exact in float and in int32 (candidates()).
  const std::size_t max_cells = std::min<std::size_t>(settings.max_cells, std::size_t{1} << 24);
  std::pmr::memory_resource* scratch = or_default(memory.scratch);
  VolumeIndex index(or_default(memory.storage));
  if (boxes.empty()) return index;

  std::pmr::vector<Aabb> aabbs(boxes.size(), scratch);
  std::pmr::vector<float> largest(boxes.size(), scratch);
  Aabb bounds = world_aabb(boxes[0]);
  for (std::size_t v = 0; v < boxes.size(); ++v) {
    aabbs[v] = world_aabb(boxes[v]);
    bounds.min = min(bounds.min, aabbs[v].min);
    bounds.max = max(bounds.max, aabbs[v].max);
    const Vec3 s = aabbs[v].size();
    largest[v] = std::max({s.x, s.y, s.z});
  }

  float cell = settings.cell_size;
  if (!(cell > 0.0f)) {
    std::pmr::vector<float> sorted(largest, scratch);
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    cell = 0.5f * sorted[sorted.size() / 2];
  }
  const Vec3 extent = bounds.size();
  // A cell no smaller than a millionth of the world, so the grid stays finite for tiny boxes.
  cell = std::max(cell, 1.0e-6f * std::max({extent.x, extent.y, extent.z, 1.0f}));

  // Volumes in lookup order: priority descending, then index ascending. Filling cells in this
  // order leaves every cell's list sorted.
  std::pmr::vector<std::uint32_t> order(boxes.size(), scratch);
  std::iota(order.begin(), order.end(), 0u);
  // Lookup order: priority descending, then index ascending (a total order: std::sort, which
  // unlike std::stable_sort takes no temporary buffer from the global heap).
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return priorities[a] != priorities[b] ? priorities[a] > priorities[b] : a < b;
  });

  for (;;) {
    // The grid covers the bounds widened by `pad`, so every point with a non-zero weight lies
    // strictly inside it despite rounding in candidates().
    std::array<std::size_t, 3> n{};
    float pad = 0.0f;
    for (;;) {
      pad = kCellPadFraction * cell + kCellPadAbsolute;
      const Vec3 e = extent + Vec3{2 * pad, 2 * pad, 2 * pad};
      n = {cells_along(e.x, cell), cells_along(e.y, cell), cells_along(e.z, cell)};
      const double total = static_cast<double>(n[0]) * static_cast<double>(n[1]) * static_cast<double>(n[2]);
      if (total <= static_cast<double>(max_cells)) break;
      cell *= static_cast<float>(std::max(1.01, std::cbrt(total / static_cast<double>(max_cells))));
    }
    const Vec3 origin = bounds.min - Vec3{pad, pad, pad};
    const std::size_t cell_total = n[0] * n[1] * n[2];
    auto cell_range = [&](const Aabb& a, std::array<std::size_t, 3>& lo, std::array<std::size_t, 3>& hi) {
      for (int ax = 0; ax < 3; ++ax) {
        const auto au = static_cast<std::size_t>(ax);
        const float top = static_cast<float>(n[au] - 1);
        lo[au] = static_cast<std::size_t>(std::clamp(std::floor((a.min[ax] - pad - origin[ax]) / cell), 0.0f, top));
        hi[au] = static_cast<std::size_t>(std::clamp(std::floor((a.max[ax] + pad - origin[ax]) / cell), 0.0f, top));
      }
    };
    // The AABB cell ranges bound the list sizes from above, cheaply: when volumes overlap so
    // much that the lists could be huge, coarser cells list each volume fewer times (a single
    // cell lists every volume once).
    std::uint64_t bound = 0;
    for (const Aabb& a : aabbs) {
      std::array<std::size_t, 3> lo{}, hi{};
      cell_range(a, lo, hi);
      bound += static_cast<std::uint64_t>(hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1);
    }
    if (bound > kMaxEntries && cell_total > 1) {
      cell *= 1.5f;
      continue;
    }
    auto for_each_cell = [&](std::uint32_t v, auto&& visit) {
      const Aabb& a = aabbs[v];
      std::array<std::size_t, 3> lo{}, hi{};
      cell_range(a, lo, hi);
      for (std::size_t z = lo[2]; z <= hi[2]; ++z) {
        for (std::size_t y = lo[1]; y <= hi[1]; ++y) {
          for (std::size_t x = lo[0]; x <= hi[0]; ++x) {
            Aabb c;
            c.min = origin + Vec3{static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)} * cell;
            c.max = c.min + Vec3{cell, cell, cell};
            c.min -= Vec3{pad, pad, pad};
            c.max += Vec3{pad, pad, pad};
            if (box_overlaps_aabb(boxes[v], c)) visit(x + n[0] * (y + n[1] * z));
          }
        }
      }
    };
    // Two passes over the same overlap tests: count, then fill (compressed sparse rows).
    std::pmr::vector<std::uint64_t> counts(cell_total + 1, 0, scratch);
    for (const std::uint32_t v : order) for_each_cell(v, [&](std::size_t c) { ++counts[c + 1]; });
    std::uint64_t max_count = 0;
    for (std::size_t c = 0; c < cell_total; ++c) {
      max_count = std::max(max_count, counts[c + 1]);
      counts[c + 1] += counts[c];
    }
    index.bounds_ = bounds;
    index.origin_ = origin;
    index.cell_size_ = cell;
    index.inv_cell_size_ = 1.0f / cell;
    index.cells_ = n;
    index.extent_f_ = {static_cast<float>(n[0]), static_cast<float>(n[1]), static_cast<float>(n[2])};
    index.max_candidates_ = static_cast<std::size_t>(max_count);
    std::pmr::vector<std::uint32_t> csr(static_cast<std::size_t>(counts[cell_total]), scratch);
    {
      std::pmr::vector<std::uint64_t> cursor(counts.begin(), counts.end() - 1, scratch);
      for (const std::uint32_t v : order) for_each_cell(v, [&](std::size_t c) { csr[cursor[c]++] = v; });
    }
    // One copy of each distinct list (the previous cell's is checked first: neighbours mostly
    // agree), addressed per cell by (first entry, count).
    index.cell_lists_.assign(2 * cell_total, 0);
    std::pmr::vector<std::uint32_t> entries(scratch);
    std::pmr::unordered_map<std::pmr::u32string, std::uint32_t> seen(scratch);
    std::pmr::u32string key(scratch);
    std::size_t prev_begin = 0, prev_count = 0;
    bool have_prev = false;
    for (std::size_t c = 0; c < cell_total; ++c) {
      const auto from = static_cast<std::size_t>(counts[c]);
      const auto count = static_cast<std::size_t>(counts[c + 1] - counts[c]);
      if (count == 0) continue;
      const std::uint32_t* list = csr.data() + from;
      std::size_t begin = 0;
      if (have_prev && prev_count == count && std::equal(list, list + count, entries.data() + prev_begin)) {
        begin = prev_begin;
      } else {
        key.assign(list, list + count);
        const auto [it, added] = seen.try_emplace(key, static_cast<std::uint32_t>(entries.size()));
        if (added) entries.insert(entries.end(), list, list + count);
        begin = it->second;
      }
      index.cell_lists_[2 * c] = static_cast<std::uint32_t>(begin);
      index.cell_lists_[2 * c + 1] = static_cast<std::uint32_t>(count);
      prev_begin = begin;
      prev_count = count;
      have_prev = true;
    }
    index.entries_.assign(entries.begin(), entries.end());
    return index;
  }
}

}  // namespace probekit
