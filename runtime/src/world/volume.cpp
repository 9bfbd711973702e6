// Probe placement in a volume (../shared/DESIGN.md) and the volume helpers.
#include "probekit/runtime/world/volume.h"

namespace probekit {

namespace {

// -h + 2h i / (n - 1), or 0 for a single slice.
float slice_position(float half_extent, std::uint32_t i, std::uint32_t n) {
  if (n <= 1) return 0.0f;
  return -half_extent + 2.0f * half_extent * static_cast<float>(i) / static_cast<float>(n - 1);
}

}  // namespace

Vec3 ProbeVolume::local_probe_position(std::uint32_t i, std::uint32_t j, std::uint32_t k) const {
  return {slice_position(box.half_extents.x, i, density.x), slice_position(box.half_extents.y, j, density.y),
          slice_position(box.half_extents.z, k, density.z)};
}

ProbeVolume make_probe_volume(const OrientedBox& box, const ProbeGridDims& density, const Vec3& fade_distance,
                              const RadianceSh& fill) {
  ProbeVolume v;
  v.box = box;
  v.density = density;
  v.fade_distance = fade_distance;
  const auto n = static_cast<std::size_t>(density.count());
  v.probes.assign(n, fill);
  v.validity.assign(n, 1);
  return v;
}

}  // namespace probekit
