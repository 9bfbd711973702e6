// Invariants of the probe world data model (world/probe_world.h), checked for readers and tools,
// on a WorldView (world/world_view.h): a ProbeWorld is checked through its view.
#include "probekit/runtime/world/probe_world.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "probekit/runtime/world/world_view.h"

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
const char* path_problem(std::string_view path) {
  if (path.empty()) return "empty path";
  if (path.size() > kMaxPathBytes) return "path longer than 4096 bytes";
  if (path.find('\0') != std::string_view::npos) return "path contains a NUL byte";
  if (path[0] == '/' || path[0] == '\\') return "path is absolute (must be relative to the world file)";
  if (path.size() >= 2 && path[1] == ':') return "path has a drive letter (must be relative to the world file)";
  return nullptr;
}

// `where` names the volume's overrides ("volumes[3].overrides"); element names are built only
// for a failure, so a passing check allocates nothing.
Status check_overrides(const LightingOverrides& o, std::string_view file, const std::string& volume) {
  auto at = [&](const char* kind, std::size_t k) { return volume + ".overrides." + idx(kind, k); };
  if (o.size() > kMaxOverridesPerVolume) {
    return fail(file, volume + ".overrides", "more than 4096 override lights", ErrorKind::limit);
  }
  for (std::size_t k = 0; k < o.directional.size(); ++k) {
    const auto& d = o.directional[k];
    if (!finite(d.direction) || !finite(d.illuminance)) return fail(file, at("directional", k), "non-finite value");
    if (std::fabs(length(d.direction) - 1.0f) > 1.0e-3f) {
      return fail(file, at("directional", k), "direction is not a unit vector");
    }
  }
  for (std::size_t k = 0; k < o.ambient.size(); ++k) {
    if (!finite(o.ambient[k].radiance)) return fail(file, at("ambient", k), "non-finite value");
  }
  for (std::size_t k = 0; k < o.spheres.size(); ++k) {
    const auto& s = o.spheres[k];
    if (!finite(s.centre) || !finite(s.radius) || !finite(s.radiance)) {
      return fail(file, at("spheres", k), "non-finite value");
    }
    if (!within(s.centre, kMaxWorldCoordinate)) {
      return fail(file, at("spheres", k), "centre further than 1e6 m from the origin");
    }
    if (!(s.radius >= kMinHalfExtent && s.radius <= kMaxWorldCoordinate)) {
      return fail(file, at("spheres", k), "radius out of range");
    }
  }
  for (std::size_t k = 0; k < o.rectangles.size(); ++k) {
    const auto& r = o.rectangles[k];
    if (!finite(r.centre) || !finite(r.half_u) || !finite(r.half_v) || !finite(r.radiance)) {
      return fail(file, at("rectangles", k), "non-finite value");
    }
    if (!within(r.centre, kMaxWorldCoordinate)) {
      return fail(file, at("rectangles", k), "centre further than 1e6 m from the origin");
    }
    const float lu = length(r.half_u), lv = length(r.half_v);
    if (!(lu >= kMinHalfExtent && lv >= kMinHalfExtent && lu <= kMaxWorldCoordinate && lv <= kMaxWorldCoordinate)) {
      return fail(file, at("rectangles", k), "half axis length out of range");
    }
    if (std::fabs(dot(r.half_u, r.half_v)) > 1.0e-3f * lu * lv) {
      return fail(file, at("rectangles", k), "half axes are not perpendicular");
    }
  }
  return Ok{};
}

bool names_environment_map(std::size_t map_count, std::int32_t m) {
  return m == kNoEnvironmentMap || (m >= 0 && m < static_cast<std::int64_t>(map_count));
}

// The world settings, the global probe and the environment maps.
template <class MapAt>
Status validate_world_settings(const WorldSettings& s, const RadianceSh& global_probe, std::size_t map_count,
                               MapAt map_at, std::string_view file) {
  if (!(finite(s.time_averaging_half_life) && s.time_averaging_half_life >= 0.0f &&
        s.time_averaging_half_life <= 3600.0f)) {
    return fail(file, "settings.time_averaging_half_life", "must be a number of seconds in [0, 3600]");
  }
  if (!(finite(s.validity_fade) && s.validity_fade > 0.0f && s.validity_fade <= 1.0f)) {
    return fail(file, "settings.validity_fade", "must be in (0, 1]");
  }
  if (map_count > kMaxEnvironmentMaps) {
    return fail(file, "environment_maps", "more than 65536 environment maps", ErrorKind::limit);
  }
  if (!names_environment_map(map_count, s.global_environment_map)) {
    return fail(file, "settings.global_environment_map",
                "index " + std::to_string(s.global_environment_map) + " does not name an environment map");
  }
  if (!finite(global_probe)) return fail(file, "global_probe", "non-finite coefficient");
  for (std::size_t k = 0; k < map_count; ++k) {
    const EnvironmentMapView m = map_at(k);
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

// Every coefficient of a volume's probes, decoded a block at a time (the batch decoders are
// several times faster than one probe at a time).
Status check_probes_finite(const VolumeView& v, const std::string& e, std::string_view file) {
  if (v.encoding == ShEncoding::float32 && std::endian::native == std::endian::little &&
      reinterpret_cast<std::uintptr_t>(v.probes) % alignof(RadianceSh) == 0) {
    // Float32 probes in place (a ProbeWorld's own): checked where they lie, no copy.
    const auto* sh = reinterpret_cast<const RadianceSh*>(v.probes);
    for (std::size_t p = 0; p < v.probe_count(); ++p) {
      if (!finite(sh[p])) return fail(file, e + "." + idx("probes", p), "non-finite coefficient");
    }
    return Ok{};
  }
  constexpr std::size_t kBlock = 32;
  std::array<RadianceSh, kBlock> block;
  const std::size_t stride = sh_encoded_size(v.encoding);
  for (std::size_t first = 0; first < v.probe_count(); first += kBlock) {
    const std::size_t n = std::min(kBlock, v.probe_count() - first);
    decode_sh_array(v.encoding, {v.probes + first * stride, n * stride}, std::span(block).first(n));
    for (std::size_t k = 0; k < n; ++k) {
      if (!finite(block[k])) return fail(file, e + "." + idx("probes", first + k), "non-finite coefficient");
    }
  }
  return Ok{};
}

// Volume `e` (its element name); total_probes sums the probes of the volumes checked so far.
Status validate_volume(std::size_t map_count, const VolumeView& v, const std::string& e, std::string_view file,
                       std::uint64_t& total_probes) {
  if (v.name.size() > kMaxPathBytes) return fail(file, e + ".name", "longer than 4096 bytes", ErrorKind::limit);
  if (v.name.find('\0') != std::string_view::npos) return fail(file, e + ".name", "contains a NUL byte");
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
  if (!names_environment_map(map_count, v.environment_map)) {
    return fail(file, e + ".environment_map",
                "index " + std::to_string(v.environment_map) + " does not name an environment map");
  }
  if (Status st = check_probes_finite(v, e, file); !st) return st;
  for (std::size_t p = 0; p < v.probe_count() && !v.validity_bits; ++p) {
    if (v.validity[p] > 1) return fail(file, e + "." + idx("validity", p), "must be 0 or 1");
  }
  if (v.overrides != nullptr) {
    if (Status st = check_overrides(*v.overrides, file, e); !st) return st;
  }
  return Ok{};
}

bool density_in_range(const ProbeGridDims& d) {
  for (int a = 0; a < 3; ++a) {
    if (d[a] < 1 || d[a] > kMaxDensityPerAxis) return false;
  }
  return d.count() <= kMaxProbesPerVolume;
}

// What a view cannot see: the vectors' lengths, which the view's pointers rely on. (A volume
// whose density is out of range is left to the view's checks, which report the density.)
Status check_vector_sizes(const ProbeWorld& world, std::string_view file) {
  for (std::size_t vi = 0; vi < world.volumes.size() && vi < kMaxVolumes; ++vi) {
    const ProbeVolume& v = world.volumes[vi];
    if (!density_in_range(v.density)) continue;
    const std::uint64_t count = v.density.count();
    const std::string e = idx("volumes", vi);
    if (v.probes.size() != count) {
      return fail(file, e + ".probes",
                  "holds " + std::to_string(v.probes.size()) + " probes, the density needs " + std::to_string(count));
    }
    if (v.validity.size() != count) {
      return fail(file, e + ".validity",
                  "holds " + std::to_string(v.validity.size()) + " flags, the density needs " + std::to_string(count));
    }
    if (!v.visibility.empty() && v.visibility.size() != count * kOctantsPerProbe) {
      return fail(file, e + ".visibility",
                  "holds " + std::to_string(v.visibility.size()) + " words, the density needs " +
                      std::to_string(count * kOctantsPerProbe) + " (8 a probe) or none");
    }
  }
  return Ok{};
}

// Settings, maps and volumes; map_at(k) and volume_at(k) give views, so a ProbeWorld is checked
// without building an array of them (validate_world allocates nothing when it passes).
template <class MapAt, class VolumeAt>
Status validate_parts(const WorldSettings& settings, const RadianceSh& global_probe, std::size_t map_count,
                      MapAt map_at, std::size_t volume_count, VolumeAt volume_at, std::string_view file) {
  if (Status st = validate_world_settings(settings, global_probe, map_count, map_at, file); !st) return st;
  if (volume_count > kMaxVolumes) return fail(file, "volumes", "more than 65536 volumes", ErrorKind::limit);
  std::uint64_t total_probes = 0;
  for (std::size_t vi = 0; vi < volume_count; ++vi) {
    if (Status st = validate_volume(map_count, volume_at(vi), idx("volumes", vi), file, total_probes); !st) return st;
  }
  return Ok{};
}

}  // namespace

std::size_t ProbeWorld::probe_count() const {
  std::size_t n = 0;
  for (const auto& v : volumes) n += v.probes.size();
  return n;
}

std::size_t WorldView::probe_count() const {
  std::size_t n = 0;
  for (const auto& v : volumes) n += v.probe_count();
  return n;
}

Status validate_world(const ProbeWorld& world, std::string_view file) {
  if (Status st = check_vector_sizes(world, file); !st) return st;
  return validate_parts(
      world.settings, world.global_probe, world.environment_maps.size(),
      [&](std::size_t k) {
        return EnvironmentMapView{world.environment_maps[k].path, world.environment_maps[k].capture_position};
      },
      world.volumes.size(), [&](std::size_t k) { return view_of(world.volumes[k]); }, file);
}

Status validate_world(const WorldView& world, std::string_view file) {
  return validate_parts(
      world.settings, world.global_probe, world.environment_maps.size(),
      [&](std::size_t k) { return world.environment_maps[k]; }, world.volumes.size(),
      [&](std::size_t k) { return world.volumes[k]; }, file);
}

}  // namespace probekit
