// Triangle-mesh building blocks for the procedural track: grids (road, terrain) with smooth
// normals, flat-shaded quads and boxes (barriers, buildings), crossed cards (foliage). Each
// batch collects one material's triangles for one stretch of track and becomes one Mesh that
// keeps scene.h's invariants (no zero-area triangles, every vertex used, unit normals, one UV
// per vertex). Private to probekit::scene.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "probekit/scene/scene.h"

namespace probekit::scene::detail {

class MeshBatch {
 public:
  std::uint32_t add_vertex(const Vec3& p, const Vec3& n, Uv uv) {
    positions_.push_back(p);
    normals_.push_back(n);
    uvs_.push_back(uv);
    return static_cast<std::uint32_t>(positions_.size() - 1);
  }
  void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    indices_.push_back(a);
    indices_.push_back(b);
    indices_.push_back(c);
  }

  // A planar quad p0 p1 p2 p3, counter-clockwise seen from its front; flat normal.
  void add_quad(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3, Uv uv_scale = {1.0f, 1.0f}) {
    const Vec3 n = normalize(cross(p1 - p0, p3 - p0));
    if (!(length(n) > 0.5f)) return;  // degenerate: nothing to draw
    const std::uint32_t a = add_vertex(p0, n, {0.0f, uv_scale.v});
    const std::uint32_t b = add_vertex(p1, n, {uv_scale.u, uv_scale.v});
    const std::uint32_t c = add_vertex(p2, n, {uv_scale.u, 0.0f});
    const std::uint32_t d = add_vertex(p3, n, {0.0f, 0.0f});
    add_triangle(a, b, c);
    add_triangle(a, c, d);
  }

  // A box: centre, three orthonormal axes (right-handed) and half sizes. Faces outward. When
  // top_batch is given, the +axis_y face goes there instead (roofs in their own material).
  void add_box(const Vec3& centre, const Vec3& ax, const Vec3& ay, const Vec3& az, const Vec3& half,
               MeshBatch* top_batch = nullptr, bool with_bottom = false) {
    const Vec3 x = ax * half.x, y = ay * half.y, z = az * half.z;
    auto corner = [&](float sx, float sy, float sz) { return centre + x * sx + y * sy + z * sz; };
    // Each face counter-clockwise seen from outside.
    add_quad(corner(1, -1, 1), corner(1, -1, -1), corner(1, 1, -1), corner(1, 1, 1));      // +x
    add_quad(corner(-1, -1, -1), corner(-1, -1, 1), corner(-1, 1, 1), corner(-1, 1, -1));  // -x
    add_quad(corner(-1, -1, 1), corner(1, -1, 1), corner(1, 1, 1), corner(-1, 1, 1));      // +z
    add_quad(corner(1, -1, -1), corner(-1, -1, -1), corner(-1, 1, -1), corner(1, 1, -1));  // -z
    MeshBatch& top = top_batch != nullptr ? *top_batch : *this;
    top.add_quad(corner(-1, 1, 1), corner(1, 1, 1), corner(1, 1, -1), corner(-1, 1, -1));  // +y
    if (with_bottom) add_quad(corner(-1, -1, -1), corner(1, -1, -1), corner(1, -1, 1), corner(-1, -1, 1));
  }

  // A grid of rows x cols vertices (row-major, rows along the track), triangulated with the
  // front towards cross(row direction..., ) as given by `flip`; normals are smoothed afterwards.
  void add_grid(const std::vector<Vec3>& points, std::size_t rows, std::size_t cols, bool flip, float u_scale,
                float v_scale) {
    const std::uint32_t base = static_cast<std::uint32_t>(positions_.size());
    for (std::size_t r = 0; r < rows; ++r) {
      for (std::size_t c = 0; c < cols; ++c) {
        add_vertex(points[r * cols + c], {}, {static_cast<float>(c) * u_scale, static_cast<float>(r) * v_scale});
      }
    }
    for (std::size_t r = 0; r + 1 < rows; ++r) {
      for (std::size_t c = 0; c + 1 < cols; ++c) {
        const auto i00 = base + static_cast<std::uint32_t>(r * cols + c);
        const auto i01 = i00 + 1;
        const auto i10 = i00 + static_cast<std::uint32_t>(cols);
        const auto i11 = i10 + 1;
        if (flip) {
          add_triangle(i00, i01, i11);
          add_triangle(i00, i11, i10);
        } else {
          add_triangle(i00, i11, i01);
          add_triangle(i00, i10, i11);
        }
      }
    }
    smooth_.push_back({base, static_cast<std::uint32_t>(positions_.size())});
  }

  bool empty() const { return indices_.empty(); }

  // The Mesh, with zero-area triangles dropped, unused vertices removed and grid normals
  // smoothed (area-weighted face normals).
  Mesh finish(std::string name, std::uint32_t material) {
    for (const auto& [begin, end] : smooth_) {
      for (std::uint32_t v = begin; v < end; ++v) normals_[v] = {};
    }
    auto in_smooth = [&](std::uint32_t v) {
      for (const auto& [begin, end] : smooth_) {
        if (v >= begin && v < end) return true;
      }
      return false;
    };
    std::vector<std::uint32_t> kept;
    kept.reserve(indices_.size());
    for (std::size_t t = 0; t + 2 < indices_.size(); t += 3) {
      const std::uint32_t a = indices_[t], b = indices_[t + 1], c = indices_[t + 2];
      const Vec3 area = cross(positions_[b] - positions_[a], positions_[c] - positions_[a]);
      if (!(length(area) > 1e-6f)) continue;
      kept.insert(kept.end(), {a, b, c});
      for (const std::uint32_t v : {a, b, c}) {
        if (in_smooth(v)) normals_[v] += area;
      }
    }
    Mesh mesh;
    mesh.name = std::move(name);
    mesh.source = "procedural track";
    mesh.material = material;
    std::vector<std::uint32_t> remap(positions_.size(), UINT32_MAX);
    for (std::uint32_t& index : kept) {
      if (remap[index] == UINT32_MAX) {
        remap[index] = static_cast<std::uint32_t>(mesh.positions.size());
        mesh.positions.push_back(positions_[index]);
        Vec3 n = normalize(normals_[index]);
        if (!(length(n) > 0.5f)) n = {0.0f, 1.0f, 0.0f};
        mesh.normals.push_back(n);
        mesh.uvs[0].push_back(uvs_[index]);
      }
      index = remap[index];
    }
    mesh.indices = std::move(kept);
    return mesh;
  }

 private:
  std::vector<Vec3> positions_;
  std::vector<Vec3> normals_;
  std::vector<Uv> uvs_;
  std::vector<std::uint32_t> indices_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> smooth_;  // vertex ranges of grids
};

// Batches keyed by (name, material), in a sorted map so the meshes come out in the same order
// on every platform.
class MeshBatches {
 public:
  MeshBatch& get(const std::string& name, std::uint32_t material) { return batches_[{name, material}]; }

  void append_to(Scene& scene) {
    for (auto& [key, batch] : batches_) {
      if (!batch.empty()) {
        Mesh mesh = batch.finish(key.first, key.second);
        if (!mesh.indices.empty()) scene.meshes.push_back(std::move(mesh));
      }
    }
    batches_.clear();
  }

 private:
  std::map<std::pair<std::string, std::uint32_t>, MeshBatch> batches_;
};

}  // namespace probekit::scene::detail
