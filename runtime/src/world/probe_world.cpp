// Invariants of the probe world data model (world/probe_world.h), checked for readers and tools.
#include "probekit/runtime/world/probe_world.h"

#include <cmath>
#include <string>

namespace probekit {

namespace {

bool finite(float v) { return std::isfinite(v); }
bool finite(const Vec3& v) { return is_finite(v); }
bool finite(const Quat& q) { return finite(q.x) && finite(q.y) && finite(q.z) && finite(q.w); }
bool finite(const RadianceSh& sh) {
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) {
      if (!std::isfinite(sh.at(c, i))) return false;
    }
  }
  return true;
}

bool within(const Vec3& v, float limit) {
  return std::fabs(v.x) <= limit && std::fabs(v.y) <= limit && std::fabs(v.z) <= limit;
}

std::string idx(const char* what, std::size_t i) { return std::string(what) + "[" + std::to_string(i) + "]"; }

Error fail(std::string_view file, std::string element, std::string message, ErrorKind kind = ErrorKind::malformed) {
  return Error{std::string(file), std::move(element), std::move(message), kind};
}

// A relative path: non-empty, not too long, no NUL, not absolute (no leading slash or
// backslash, no drive letter).
const char* path_problem(const std::string& path) {
  if (path.empty()) return "empty path";
  if (path.size() > kMaxPathBytes) return "path longer than 4096 bytes";
  if (path.find('\0') != std::string::npos) return "path contains a NUL byte";
  if (path[0] == '/' || path[0] == '\\') return "path is absolute (must be relative to the world file)";
  if (path.size() >= 2 && path[1] == ':') return "path has a drive letter (must be relative to the world file)";
  return nullptr;
}

Status check_overrides(const LightingOverrides& o, std::string_view file, const std::string& where) {
  if (o.size() > kMaxOverridesPerVolume) return fail(file, where, "more than 4096 override lights", ErrorKind::limit);
  for (std::size_t k = 0; k < o.directional.size(); ++k) {
    const auto& d = o.directional[k];
    const std::string e = where + "." + idx("directional", k);
    if (!finite(d.direction) || !finite(d.illuminance)) return fail(file, e, "non-finite value");
    if (std::fabs(length(d.direction) - 1.0f) > 1.0e-3f) return fail(file, e, "direction is not a unit vector");
  }
  for (std::size_t k = 0; k < o.ambient.size(); ++k) {
    if (!finite(o.ambient[k].radiance)) return fail(file, where + "." + idx("ambient", k), "non-finite value");
  }
  for (std::size_t k = 0; k < o.spheres.size(); ++k) {
    const auto& s = o.spheres[k];
    const std::string e = where + "." + idx("spheres", k);
    if (!finite(s.centre) || !finite(s.radius) || !finite(s.radiance)) return fail(file, e, "non-finite value");
    if (!within(s.centre, kMaxWorldCoordinate)) return fail(file, e, "centre further than 1e6 m from the origin");
    if (!(s.radius >= kMinHalfExtent && s.radius <= kMaxWorldCoordinate)) return fail(file, e, "radius out of range");
  }
  for (std::size_t k = 0; k < o.rectangles.size(); ++k) {
    const auto& r = o.rectangles[k];
    const std::string e = where + "." + idx("rectangles", k);
    if (!finite(r.centre) || !finite(r.half_u) || !finite(r.half_v) || !finite(r.radiance)) {
      return fail(file, e, "non-finite value");
    }
    if (!within(r.centre, kMaxWorldCoordinate)) return fail(file, e, "centre further than 1e6 m from the origin");
    const float lu = length(r.half_u), lv = length(r.half_v);
    if (!(lu >= kMinHalfExtent && lv >= kMinHalfExtent && lu <= kMaxWorldCoordinate && lv <= kMaxWorldCoordinate)) {
      return fail(file, e, "half axis length out of range");
    }
    if (std::fabs(dot(r.half_u, r.half_v)) > 1.0e-3f * lu * lv) return fail(file, e, "half axes are not perpendicular");
  }
  return Ok{};
}

bool names_environment_map(const ProbeWorld& world, std::int32_t m) {
  return m == kNoEnvironmentMap || (m >= 0 && m < static_cast<std::int64_t>(world.environment_maps.size()));
}

// The world settings, the global probe and the environment maps.
Status validate_world_settings(const ProbeWorld& world, std::string_view file) {
  const WorldSettings& s = world.settings;
  if (!(finite(s.time_averaging_half_life) && s.time_averaging_half_life >= 0.0f &&
        s.time_averaging_half_life <= 3600.0f)) {
    return fail(file, "settings.time_averaging_half_life", "must be a number of seconds in [0, 3600]");
  }
  if (!(finite(s.validity_fade) && s.validity_fade > 0.0f && s.validity_fade <= 1.0f)) {
    return fail(file, "settings.validity_fade", "must be in (0, 1]");
  }
  if (world.environment_maps.size() > kMaxEnvironmentMaps) {
    return fail(file, "environment_maps", "more than 65536 environment maps", ErrorKind::limit);
  }
  if (!names_environment_map(world, s.global_environment_map)) {
    return fail(file, "settings.global_environment_map",
                "index " + std::to_string(s.global_environment_map) + " does not name an environment map");
  }
  if (!finite(world.global_probe)) return fail(file, "global_probe", "non-finite coefficient");
  for (std::size_t k = 0; k < world.environment_maps.size(); ++k) {
    const EnvironmentMap& m = world.environment_maps[k];
    const std::string e = idx("environment_maps", k);
    if (const char* problem = path_problem(m.path)) {
      return fail(file, e + ".path", problem, m.path.size() > kMaxPathBytes ? ErrorKind::limit : ErrorKind::malformed);
    }
    if (!finite(m.capture_position) || !within(m.capture_position, kMaxWorldCoordinate)) {
      return fail(file, e + ".capture_position", "not finite or further than 1e6 m from the origin");
    }
  }
  return Ok{};
}

// Volume `e` (its element name); total_probes sums the probes of the volumes checked so far.
Status validate_volume(const ProbeWorld& world, const ProbeVolume& v, const std::string& e, std::string_view file,
                       std::uint64_t& total_probes) {
  if (v.name.size() > kMaxPathBytes) return fail(file, e + ".name", "longer than 4096 bytes", ErrorKind::limit);
  if (v.name.find('\0') != std::string::npos) return fail(file, e + ".name", "contains a NUL byte");
  const OrientedBox& b = v.box;
  if (!finite(b.centre) || !within(b.centre, kMaxWorldCoordinate)) {
    return fail(file, e + ".box.centre", "not finite or further than 1e6 m from the origin");
  }
  if (!finite(b.rotation)) return fail(file, e + ".box.rotation", "non-finite value");
  const float qn = std::sqrt(b.rotation.x * b.rotation.x + b.rotation.y * b.rotation.y + b.rotation.z * b.rotation.z +
                             b.rotation.w * b.rotation.w);
  if (std::fabs(qn - 1.0f) > 1.0e-3f) return fail(file, e + ".box.rotation", "not a unit quaternion");
  for (int a = 0; a < 3; ++a) {
    if (!(b.half_extents[a] >= kMinHalfExtent && b.half_extents[a] <= kMaxWorldCoordinate)) {
      return fail(file, e + ".box.half_extents", "each half extent must be in [1e-4, 1e6] m");
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (!(v.density[a] >= 1 && v.density[a] <= kMaxDensityPerAxis)) {
      return fail(file, e + ".density", "each density must be in [1, 4096]",
                  v.density[a] < 1 ? ErrorKind::malformed : ErrorKind::limit);
    }
  }
  const std::uint64_t count = v.density.count();
  if (count > kMaxProbesPerVolume) {
    return fail(file, e + ".density", "more than 2^24 probes in one volume", ErrorKind::limit);
  }
  total_probes += count;
  if (total_probes > kMaxWorldProbes) return fail(file, e, "the world has more than 2^28 probes", ErrorKind::limit);
  for (int a = 0; a < 3; ++a) {
    // Zero width would be a hard edge: the lighting would jump there.
    if (!(finite(v.fade_distance[a]) && v.fade_distance[a] > 0.0f && v.fade_distance[a] <= b.half_extents[a])) {
      return fail(file, e + ".fade_distance", "each fade distance must be in (0, half extent]");
    }
  }
  if (!names_environment_map(world, v.environment_map)) {
    return fail(file, e + ".environment_map",
                "index " + std::to_string(v.environment_map) + " does not name an environment map");
  }
  if (v.probes.size() != count) {
    return fail(file, e + ".probes",
                "holds " + std::to_string(v.probes.size()) + " probes, the density needs " + std::to_string(count));
  }
  if (v.validity.size() != count) {
    return fail(file, e + ".validity",
                "holds " + std::to_string(v.validity.size()) + " flags, the density needs " + std::to_string(count));
  }
  for (std::size_t p = 0; p < v.probes.size(); ++p) {
    if (!finite(v.probes[p])) return fail(file, e + "." + idx("probes", p), "non-finite coefficient");
    if (v.validity[p] > 1) return fail(file, e + "." + idx("validity", p), "must be 0 or 1");
  }
  if (Status st = check_overrides(v.overrides, file, e + ".overrides"); !st) return st;
  return Ok{};
}

}  // namespace

std::size_t ProbeWorld::probe_count() const {
  std::size_t n = 0;
  for (const auto& v : volumes) n += v.probes.size();
  return n;
}

Status validate_world(const ProbeWorld& world, std::string_view file) {
  if (Status st = validate_world_settings(world, file); !st) return st;
  if (world.volumes.size() > kMaxVolumes) return fail(file, "volumes", "more than 65536 volumes", ErrorKind::limit);
  std::uint64_t total_probes = 0;
  for (std::size_t vi = 0; vi < world.volumes.size(); ++vi) {
    if (Status st = validate_volume(world, world.volumes[vi], idx("volumes", vi), file, total_probes); !st) return st;
  }
  return Ok{};
}

}  // namespace probekit
