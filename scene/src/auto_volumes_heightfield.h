// The heightfield of automatic volume placement (auto_volumes.h, steps 1 and 2): floors per
// x-z cell with their ceilings, connected across cells, small islands dropped.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "probekit/runtime/core/math.h"
#include "probekit/scene/auto_volumes.h"
#include "probekit/scene/scene.h"

namespace probekit::scene::detail {

inline constexpr float kLayerMerge = 0.15f;  // surfaces this close in height are one (metres)
inline constexpr float kNoCeiling = std::numeric_limits<float>::infinity();

struct Floor {
  float y = 0.0f;
  float ceiling = kNoCeiling;  // the next surface above, or kNoCeiling
  bool followed = false;       // one of its triangles belongs to a followed mesh or material
  bool accepted = false;       // clearance, region and island tests passed
  std::uint32_t component = 0;
  bool roofed(float reach) const { return ceiling - y <= reach; }
};

struct Heightfield {
  float min_x = 0.0f, min_z = 0.0f, cell = 1.0f;
  int nx = 0, nz = 0;
  std::vector<std::uint32_t> first;  // nx * nz + 1 offsets into floors
  std::vector<Floor> floors;         // per cell, ascending y
  std::vector<float> surfaces;       // every merged surface, per cell, ascending (for ceilings of paths)
  std::vector<std::uint32_t> surface_first;

  std::size_t cell_index(int ix, int iz) const {
    return static_cast<std::size_t>(iz) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(ix);
  }
  bool cell_of(float x, float z, int& ix, int& iz) const;
  Vec3 cell_centre(int ix, int iz, float y) const {
    return {min_x + (static_cast<float>(ix) + 0.5f) * cell, y, min_z + (static_cast<float>(iz) + 0.5f) * cell};
  }
  // The floor of cell (ix, iz) nearest to height y within tolerance, or nullptr.
  const Floor* floor_near(int ix, int iz, float y, float tolerance) const;
  // The highest surface of the cell at or below y + tolerance, and the next one above it.
  bool ground_under(int ix, int iz, float y, float tolerance, float& ground, float& ceiling) const;
};

// Which meshes are followed (one flag per mesh; all false without follow names).
std::vector<bool> followed_meshes(const Scene& scene, const std::vector<std::string>& names);

// Whether a triangle with this unit geometric normal is walkable from above.
bool walkable_normal(const Vec3& normal, bool double_sided, float cos_max_slope);

// Builds the heightfield of the scene (over the region's x-z extent when there is one). With
// follow_only, only followed triangles make floors (every triangle still makes ceilings).
Heightfield build_heightfield(const Scene& scene, const AutoVolumeSettings& settings, const std::vector<bool>& followed,
                              bool follow_only, float cell);

// The part of the scene the heightfield covers: the scene's bounds, or the followed meshes'
// (with follow names and no path), cut to the region.
Aabb placement_extent(const Scene& scene, const AutoVolumeSettings& settings, const std::vector<bool>& followed);

// The cell size for an extent: settings.cell_m, or 0.5 m grown until the grid has at most 4M cells.
float choose_cell_size(const Aabb& extent, const AutoVolumeSettings& settings);

}  // namespace probekit::scene::detail
