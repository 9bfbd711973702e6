// Scene model helpers: counts, bounds, the import report, and the invariant check of scene.h.
#include "probekit/scene/scene.h"

#include <cmath>

#include "mesh_repair.h"

namespace probekit::scene {

void ImportReport::warn(std::string element, std::string message) {
  if (warnings.size() < kMaxStoredWarnings) {
    warnings.push_back({std::move(element), std::move(message)});
  } else {
    ++dropped_warnings;
  }
}

std::size_t Scene::triangle_count() const {
  std::size_t n = 0;
  for (const Mesh& m : meshes) n += m.triangle_count();
  return n;
}

std::size_t Scene::vertex_count() const {
  std::size_t n = 0;
  for (const Mesh& m : meshes) n += m.vertex_count();
  return n;
}

std::uint64_t Scene::memory_bytes() const {
  std::uint64_t n = 0;
  for (const Mesh& m : meshes) {
    n += m.positions.size() * sizeof(Vec3) + m.normals.size() * sizeof(Vec3) + m.colors.size() * sizeof(Rgba) +
         m.indices.size() * sizeof(std::uint32_t);
    for (const auto& uv : m.uvs) n += uv.size() * sizeof(Uv);
  }
  for (const TextureImage& t : textures) n += t.image.pixels.size();
  return n;
}

void update_bounds(Scene& scene) {
  bool first = true;
  scene.bounds = Aabb{};
  for (Mesh& m : scene.meshes) {
    m.bounds = detail::bounds_of(m.positions);
    if (m.positions.empty()) continue;
    if (first) {
      scene.bounds = m.bounds;
      first = false;
    } else {
      scene.bounds.min = min(scene.bounds.min, m.bounds.min);
      scene.bounds.max = max(scene.bounds.max, m.bounds.max);
    }
  }
}

namespace {

Status check_texture(const Scene& scene, const TextureRef& ref, const std::string& element) {
  if (!ref.present()) return Ok{};
  if (static_cast<std::size_t>(ref.texture) >= scene.textures.size()) {
    return Error{scene.source, element, "refers to a missing texture " + std::to_string(ref.texture)};
  }
  if (ref.uv_set >= kMaxUvSets) return Error{scene.source, element, "uses an unsupported UV set"};
  const TextureImage& t = scene.textures[static_cast<std::size_t>(ref.texture)];
  if (t.image.width <= 0 || t.image.height <= 0 ||
      t.image.pixels.size() != static_cast<std::size_t>(t.image.width) * static_cast<std::size_t>(t.image.height) * 4) {
    return Error{scene.source, element, "refers to an empty or inconsistent texture"};
  }
  return Ok{};
}

bool inside(const Aabb& box, const Vec3& p) { return box.contains(p); }

}  // namespace

Status validate_scene_track(const SceneTrack& track) {
  const TrackCentreline& line = track.centreline;
  if (auto s = validate_centreline(line.points(), line.banks(), line.length()); !s) return s;
  if (!(std::isfinite(track.road_width) && track.road_width > 0.0f && track.road_width <= kMaxTrackRoadWidth)) {
    return Error{"", "road_width", "must be a finite number above 0 and at most 1000 m"};
  }
  for (std::size_t i = 0; i < track.tunnels.size(); ++i) {
    const SceneTrack::Tunnel& t = track.tunnels[i];
    // Written so that NaN fails.
    if (!(t.s_begin >= 0.0f && t.s_begin < t.s_end && t.s_end <= line.length())) {
      return Error{"", "tunnels[" + std::to_string(i) + "]",
                   "a tunnel needs 0 <= s_begin < s_end <= plan_length (" + std::to_string(line.length()) + " m)"};
    }
  }
  return Ok{};
}

Status validate_scene(const Scene& scene) {
  for (std::size_t mi = 0; mi < scene.materials.size(); ++mi) {
    const std::string element = "materials[" + std::to_string(mi) + "]";
    const Material& m = scene.materials[mi];
    if (auto s = check_texture(scene, m.base_color_texture, element + ".base_color_texture"); !s) return s;
    if (auto s = check_texture(scene, m.emissive_texture, element + ".emissive_texture"); !s) return s;
    if (!(m.emissive_strength >= 0.0f) || !std::isfinite(m.emissive_strength)) {
      return Error{scene.source, element, "emissive strength must be finite and >= 0"};
    }
  }
  for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
    const Mesh& m = scene.meshes[i];
    const std::string element = "meshes[" + std::to_string(i) + "]";
    const std::size_t n = m.positions.size();
    if (m.indices.empty() || m.indices.size() % 3 != 0) {
      return Error{scene.source, element + ".indices", "a mesh needs a non-zero multiple of 3 indices"};
    }
    if (m.material >= scene.materials.size())
      return Error{scene.source, element + ".material", "refers to a missing material"};
    if (!m.normals.empty() && m.normals.size() != n)
      return Error{scene.source, element + ".normals", "count differs from positions"};
    if (!m.colors.empty() && m.colors.size() != n)
      return Error{scene.source, element + ".colors", "count differs from positions"};
    for (std::size_t k = 0; k < kMaxUvSets; ++k) {
      if (!m.uvs[k].empty() && m.uvs[k].size() != n) {
        return Error{scene.source, element + ".uvs[" + std::to_string(k) + "]", "count differs from positions"};
      }
    }
    std::vector<std::uint8_t> used(n, 0);
    for (std::size_t t = 0; t < m.indices.size(); ++t) {
      if (m.indices[t] >= n)
        return Error{scene.source, element + ".indices", "index " + std::to_string(t) + " is out of range"};
      used[m.indices[t]] = 1;
    }
    // Zero area is not re-tested here: the importer tests it exactly in double precision, and a
    // float cross product of a tiny but valid triangle may underflow to zero.
    for (std::size_t t = 0; t < m.indices.size(); t += 3) {
      if (m.indices[t] == m.indices[t + 1] || m.indices[t + 1] == m.indices[t + 2] ||
          m.indices[t] == m.indices[t + 2]) {
        return Error{scene.source, element, "triangle " + std::to_string(t / 3) + " repeats a vertex"};
      }
    }
    for (std::size_t v = 0; v < n; ++v) {
      if (used[v] == 0)
        return Error{scene.source, element, "vertex " + std::to_string(v) + " is not used by any triangle"};
      if (!is_finite(m.positions[v]))
        return Error{scene.source, element, "vertex " + std::to_string(v) + " is not finite"};
      if (!m.normals.empty() && !(std::fabs(length(m.normals[v]) - 1.0f) < 1e-3f)) {
        return Error{scene.source, element, "normal " + std::to_string(v) + " is not of unit length"};
      }
      if (!inside(m.bounds, m.positions[v]) || !inside(scene.bounds, m.positions[v])) {
        return Error{scene.source, element, "vertex " + std::to_string(v) + " lies outside the bounds"};
      }
    }
  }
  if (scene.track.has_value()) {
    if (Status s = validate_scene_track(*scene.track); !s) {
      Error e = s.error();
      e.file = scene.source;
      e.element = "track." + e.element;
      return e;
    }
  }
  return Ok{};
}

}  // namespace probekit::scene
