// Spatial index over a world's volumes: which volumes can influence a point, in O(1) of the
// number of volumes.
//
// A uniform grid over the union of the volumes' world AABBs. Each cell lists the volumes whose
// oriented box overlaps the cell (an exact separating-axis test, so a long box rotated along a
// curving track is not listed in every cell of its large AABB), sorted by priority (highest
// first) and then by volume index. A query is one cell computation and returns that list: the
// cost depends on how many volumes overlap near the point, never on how many the world has.
//
// Deterministic: the same boxes and settings give the same cells and lists on every machine.
// Memory: 8 bytes per cell plus 4 per entry of each distinct list (equal lists are stored once);
// cells grow until they fit max_cells. Both arrays come from BuildMemory::storage; the build's
// temporaries (8 bytes a cell and 4 per listed (cell, volume) pair at most, released before
// build returns) from BuildMemory::scratch. Immutable after build; queries are thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory_resource>
#include <span>
#include <vector>

#include "probekit/runtime/world/volume.h"

namespace probekit {

struct VolumeIndexSettings {
  // Cell edge in metres; 0 chooses half the median of the volumes' largest AABB extents, so a
  // typical volume spans two or three cells per axis.
  float cell_size = 0.0f;
  // Upper bound on the number of cells (at most 2^24 is used); cells grow until the grid fits.
  std::size_t max_cells = std::size_t{1} << 20;
};

// Where a structure's memory comes from when it is built (std::pmr resources; null means
// std::pmr::get_default_resource(), which is new and delete unless the program changed it).
// `storage` holds what the built structure keeps, `scratch` the build's temporaries, all
// released before the build returns: an engine can pass its level heap and its frame allocator,
// or a std::pmr::monotonic_buffer_resource over memory it owns.
struct BuildMemory {
  std::pmr::memory_resource* storage = nullptr;
  std::pmr::memory_resource* scratch = nullptr;
};

class VolumeIndex {
 public:
  // An empty index: every query returns no volumes.
  VolumeIndex() = default;
  explicit VolumeIndex(std::pmr::memory_resource* storage) : cell_lists_(storage), entries_(storage) {}
  // A copy allocates from the same resource as the original.
  VolumeIndex(const VolumeIndex& other);
  VolumeIndex& operator=(const VolumeIndex&) = default;
  VolumeIndex(VolumeIndex&&) noexcept = default;
  VolumeIndex& operator=(VolumeIndex&&) = default;

  // boxes[i] and priorities[i] describe volume i (the two spans have equal length, asserted).
  // Boxes must be valid (finite, positive half extents; validate_world checks this).
  static VolumeIndex build(std::span<const OrientedBox> boxes, std::span<const std::int32_t> priorities,
                           const VolumeIndexSettings& settings = {}, const BuildMemory& memory = {});

  // Indices of the volumes whose box may contain p: every volume that contains p is listed;
  // volumes that do not may be listed too (the caller tests the box). Highest priority first,
  // ties by ascending index. Empty outside the grid and for non-finite p. The span stays valid
  // while the index lives.
  std::span<const std::uint32_t> candidates(const Vec3& p) const {
    const float fx = (p.x - origin_.x) * inv_cell_size_;
    const float fy = (p.y - origin_.y) * inv_cell_size_;
    const float fz = (p.z - origin_.z) * inv_cell_size_;
    // Written so that NaN fails every comparison and lands outside.
    if (!(fx >= 0.0f && fy >= 0.0f && fz >= 0.0f && fx < extent_f_[0] && fy < extent_f_[1] && fz < extent_f_[2])) {
      return {};
    }
    // Cell counts are below 2^24 (max_cells), so a signed 32-bit conversion is exact and cheap.
    const auto cx = static_cast<std::size_t>(static_cast<std::int32_t>(fx));
    const auto cy = static_cast<std::size_t>(static_cast<std::int32_t>(fy));
    const auto cz = static_cast<std::size_t>(static_cast<std::int32_t>(fz));
    const std::size_t cell = cx + cells_[0] * (cy + cells_[1] * cz);
    return {entries_.data() + cell_lists_[2 * cell], cell_lists_[2 * cell + 1]};
  }

  // The grid's box (the union of the volumes' world AABBs), its cells per axis and cell edge.
  const Aabb& bounds() const { return bounds_; }
  std::array<std::size_t, 3> cell_counts() const { return cells_; }
  float cell_size() const { return cell_size_; }
  std::size_t cell_count() const { return cells_[0] * cells_[1] * cells_[2]; }
  // The longest candidate list of any cell.
  std::size_t max_candidates() const { return max_candidates_; }
  std::size_t memory_bytes() const {
    return cell_lists_.capacity() * sizeof(std::uint32_t) + entries_.capacity() * sizeof(std::uint32_t);
  }

 private:
  friend struct WorldLookupImpl;  // the batches compute the cells of 8 points at once (SIMD)
  Aabb bounds_{};
  Vec3 origin_{};
  float cell_size_ = 1.0f;
  float inv_cell_size_ = 0.0f;
  std::array<std::size_t, 3> cells_{0, 0, 0};
  std::array<float, 3> extent_f_{0.0f, 0.0f, 0.0f};  // cells_ as float, for the range test
  std::size_t max_candidates_ = 0;
  // Cell c lists cell_lists_[2c + 1] entries of entries_ from cell_lists_[2c]. Cells with the
  // same list share one copy of it (along a track most neighbouring cells list the same
  // volumes), so equal lists have equal addresses: the batches group points by list address.
  std::pmr::vector<std::uint32_t> cell_lists_;
  std::pmr::vector<std::uint32_t> entries_;
};

// True when the oriented box and the axis-aligned box overlap (separating-axis test over the
// 3 + 3 face normals and 9 edge cross products). Touching counts as overlapping.
bool box_overlaps_aabb(const OrientedBox& box, const Aabb& aabb);

}  // namespace probekit
