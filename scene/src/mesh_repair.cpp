// Mesh repairs after flattening: degenerate and non-finite triangles, unused vertices, broken
// normals (area-weighted vertex normals, as most DCC tools compute them), non-finite UVs and
// colours. See mesh_repair.h.
#include "mesh_repair.h"

#include <cmath>
#include <limits>

namespace probekit::scene::detail {
namespace {

struct DVec3 {
  double x, y, z;
};
DVec3 to_d(const Vec3& v) { return {v.x, v.y, v.z}; }
DVec3 sub(const DVec3& a, const DVec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
DVec3 cross_d(const DVec3& a, const DVec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

bool normal_ok(const Vec3& n) { return is_finite(n) && std::fabs(dot(n, n) - 1.0f) < 1e-3f; }

// Keeps the triangles that have three distinct, finite vertices and a non-zero area.
void drop_bad_triangles(Mesh& mesh, RepairCounts& counts) {
  const std::size_t vertex_count = mesh.positions.size();
  std::vector<std::uint32_t> kept;
  kept.reserve(mesh.indices.size());
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const std::uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
    if (a >= vertex_count || b >= vertex_count || c >= vertex_count) continue;  // callers drop these before
    const Vec3& pa = mesh.positions[a];
    const Vec3& pb = mesh.positions[b];
    const Vec3& pc = mesh.positions[c];
    if (!is_finite(pa) || !is_finite(pb) || !is_finite(pc)) {
      ++counts.nonfinite;
      continue;
    }
    if (a == b || b == c || a == c) {
      ++counts.degenerate;
      continue;
    }
    const DVec3 n = cross_d(sub(to_d(pb), to_d(pa)), sub(to_d(pc), to_d(pa)));
    if (n.x == 0.0 && n.y == 0.0 && n.z == 0.0) {
      ++counts.degenerate;
      continue;
    }
    kept.insert(kept.end(), {a, b, c});
  }
  mesh.indices = std::move(kept);
}

// Removes the vertices no triangle uses, keeping the order of the rest.
void remove_unused_vertices(Mesh& mesh) {
  const std::size_t vertex_count = mesh.positions.size();
  constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> remap(vertex_count, kUnused);
  for (std::uint32_t i : mesh.indices) remap[i] = 0;
  std::uint32_t next = 0;
  for (auto& r : remap) {
    if (r != kUnused) r = next++;
  }
  auto compact = [&](auto& attribute) {
    if (attribute.empty()) return;
    std::size_t out = 0;
    for (std::size_t i = 0; i < vertex_count; ++i) {
      if (remap[i] != kUnused) attribute[out++] = attribute[i];
    }
    attribute.resize(out);
  };
  if (next != vertex_count) {
    compact(mesh.positions);
    compact(mesh.normals);
    for (auto& uv : mesh.uvs) compact(uv);
    compact(mesh.colors);
    for (auto& i : mesh.indices) i = remap[i];
  }
}

// Replaces broken normals by the area-weighted normal of the triangles around them.
void repair_normals(Mesh& mesh, RepairCounts& counts) {
  if (mesh.normals.empty()) return;
  std::vector<std::uint8_t> broken(mesh.normals.size(), 0);
  bool any = false;
  for (std::size_t i = 0; i < mesh.normals.size(); ++i) {
    if (!normal_ok(mesh.normals[i])) {
      broken[i] = 1;
      any = true;
    }
  }
  if (any) {
    std::vector<DVec3> sum(mesh.normals.size(), DVec3{0, 0, 0});
    for (std::size_t t = 0; t < mesh.indices.size(); t += 3) {
      const std::uint32_t v[3] = {mesh.indices[t], mesh.indices[t + 1], mesh.indices[t + 2]};
      const DVec3 p0 = to_d(mesh.positions[v[0]]);
      // The cross product's length is twice the area: the weighting comes for free.
      const DVec3 n = cross_d(sub(to_d(mesh.positions[v[1]]), p0), sub(to_d(mesh.positions[v[2]]), p0));
      for (std::uint32_t k : v) {
        if (broken[k] == 0) continue;
        sum[k] = {sum[k].x + n.x, sum[k].y + n.y, sum[k].z + n.z};
      }
    }
    for (std::size_t i = 0; i < mesh.normals.size(); ++i) {
      if (broken[i] == 0) continue;
      const double len = std::sqrt(sum[i].x * sum[i].x + sum[i].y * sum[i].y + sum[i].z * sum[i].z);
      if (!(len > 0.0) || !std::isfinite(len)) {
        // Opposite faces cancelled out: no normal to give; the mesh becomes flat-shaded.
        mesh.normals.clear();
        counts.normals_dropped = true;
        break;
      }
      mesh.normals[i] = {static_cast<float>(sum[i].x / len), static_cast<float>(sum[i].y / len),
                         static_cast<float>(sum[i].z / len)};
      ++counts.normals;
    }
  }
}

// Texture coordinates and colours: non-finite values would poison every lookup.
void fix_uvs_and_colors(Mesh& mesh, RepairCounts& counts) {
  for (auto& set : mesh.uvs) {
    for (Uv& uv : set) {
      if (!std::isfinite(uv.u) || !std::isfinite(uv.v)) {
        uv = Uv{};
        counts.uvs_fixed = true;
      }
    }
  }
  for (Rgba& c : mesh.colors) {
    float* channels[4] = {&c.r, &c.g, &c.b, &c.a};
    for (float* ch : channels) {
      if (!std::isfinite(*ch)) {
        *ch = 1.0f;
        counts.colors_fixed = true;
      }
    }
  }
}

}  // namespace

Aabb bounds_of(const std::vector<Vec3>& points) {
  if (points.empty()) return Aabb{};
  Aabb box{points.front(), points.front()};
  for (const Vec3& p : points) {
    box.min = min(box.min, p);
    box.max = max(box.max, p);
  }
  return box;
}

void repair_mesh(Mesh& mesh, RepairCounts& counts) {
  drop_bad_triangles(mesh, counts);
  remove_unused_vertices(mesh);
  repair_normals(mesh, counts);
  fix_uvs_and_colors(mesh, counts);
  mesh.bounds = bounds_of(mesh.positions);
}

}  // namespace probekit::scene::detail
