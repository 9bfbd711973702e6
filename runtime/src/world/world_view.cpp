// Views of probe worlds (world/world_view.h).
#include "probekit/runtime/world/world_view.h"

#include <bit>
#include <cstring>
#include <string>

namespace probekit {

namespace {

std::pmr::memory_resource* or_default(std::pmr::memory_resource* m) {
  return m != nullptr ? m : std::pmr::get_default_resource();
}

}  // namespace

// RadianceSh in memory is the float32 encoding only where floats are little-endian: every
// platform probekit is built for. A big-endian port would give ProbeWorldView a little-endian
// copy of the probes.
static_assert(std::endian::native == std::endian::little, "ProbeWorld views need a little-endian host");

VolumeView view_of(const ProbeVolume& v) {
  static_assert(sizeof(RadianceSh) == kShFloat32Bytes, "RadianceSh is the float32 encoding's 27 floats");
  VolumeView out;
  out.name = v.name;
  out.box = v.box;
  out.density = v.density;
  out.fade_distance = v.fade_distance;
  out.priority = v.priority;
  out.environment_map = v.environment_map;
  out.encoding = ShEncoding::float32;
  out.probes = reinterpret_cast<const std::uint8_t*>(v.probes.data());
  out.validity = v.validity.data();
  out.validity_bits = false;
  out.overrides = v.overrides.empty() ? nullptr : &v.overrides;
  out.visibility = v.visibility.empty() ? nullptr : reinterpret_cast<const std::uint8_t*>(v.visibility.data());
  return out;
}

ProbeWorldView::ProbeWorldView(const ProbeWorld& world, std::pmr::memory_resource* memory)
    : volumes_(or_default(memory)), maps_(or_default(memory)) {
  volumes_.reserve(world.volumes.size());
  for (const ProbeVolume& v : world.volumes) volumes_.push_back(view_of(v));
  maps_.reserve(world.environment_maps.size());
  for (const EnvironmentMap& m : world.environment_maps) maps_.push_back({m.path, m.capture_position});
  view_.settings = world.settings;
  view_.global_probe = world.global_probe;
  view_.volumes = volumes_;
  view_.environment_maps = maps_;
}

ProbeWorld to_probe_world(const WorldView& view) {
  ProbeWorld world;
  world.settings = view.settings;
  world.global_probe = view.global_probe;
  world.environment_maps.reserve(view.environment_maps.size());
  for (const EnvironmentMapView& m : view.environment_maps) {
    world.environment_maps.push_back({std::string(m.path), m.capture_position});
  }
  world.volumes.resize(view.volumes.size());
  for (std::size_t k = 0; k < view.volumes.size(); ++k) {
    const VolumeView& v = view.volumes[k];
    ProbeVolume& out = world.volumes[k];
    out.name = std::string(v.name);
    out.box = v.box;
    out.density = v.density;
    out.fade_distance = v.fade_distance;
    out.priority = v.priority;
    out.environment_map = v.environment_map;
    const std::size_t count = v.probe_count();
    out.probes.resize(count);
    decode_sh_array(v.encoding, {v.probes, v.probe_bytes()}, out.probes);
    out.validity.resize(count);
    for (std::size_t p = 0; p < count; ++p) out.validity[p] = v.is_valid(p) ? 1 : 0;
    if (v.overrides != nullptr) out.overrides = *v.overrides;
    if (v.visibility != nullptr) {
      out.visibility.resize(count * kOctantsPerProbe);
      std::memcpy(out.visibility.data(), v.visibility, v.visibility_bytes());
    }
  }
  return world;
}

}  // namespace probekit
