// Occluder planes of probe visibility (world/visibility.h): packing and the per-corner rule.
// Octahedral normal encoding: Cigolle et al., "A Survey of Efficient Representations for
// Independent Unit Vectors", JCGT 2014.
#include "probekit/runtime/world/visibility.h"

#include <algorithm>
#include <cmath>

namespace probekit {

namespace {

constexpr std::uint32_t kNormalSteps = 1023;  // 10 bits a component
constexpr std::uint32_t kOffsetSteps = 4094;  // codes 1..4095; 0 is kClearOctant's

float sign_not_zero(float v) { return v < 0.0f ? -1.0f : 1.0f; }

std::uint32_t quantize(float v, float lo, float hi, std::uint32_t steps) {
  const float t = std::clamp((v - lo) / (hi - lo), 0.0f, 1.0f);
  return static_cast<std::uint32_t>(std::lround(t * static_cast<float>(steps)));
}

}  // namespace

Vec3 probe_spacing(const ProbeVolume& volume) {
  Vec3 s;
  for (int a = 0; a < 3; ++a) {
    const std::uint32_t n = volume.density[a];
    const float h = volume.box.half_extents[a];
    s[a] = n > 1 ? 2.0f * h / static_cast<float>(n - 1) : 2.0f * h;
  }
  return s;
}

float cell_diagonal(const OrientedBox& box, const ProbeGridDims& density) {
  ProbeVolume shape;
  shape.box = box;
  shape.density = density;
  return length(probe_spacing(shape));
}

float cell_diagonal(const ProbeVolume& volume) { return length(probe_spacing(volume)); }

std::uint32_t encode_occluder_plane(const OccluderPlane& plane, float cell_diagonal) {
  const Vec3& n = plane.normal;
  const float l1 = std::fabs(n.x) + std::fabs(n.y) + std::fabs(n.z);
  float x = l1 > 0.0f ? n.x / l1 : 0.0f;
  float y = l1 > 0.0f ? n.y / l1 : 0.0f;
  if (l1 > 0.0f && n.z < 0.0f) {
    const float fx = (1.0f - std::fabs(y)) * sign_not_zero(x);
    const float fy = (1.0f - std::fabs(x)) * sign_not_zero(y);
    x = fx;
    y = fy;
  }
  const std::uint32_t qx = quantize(x, -1.0f, 1.0f, kNormalSteps);
  const std::uint32_t qy = quantize(y, -1.0f, 1.0f, kNormalSteps);
  const std::uint32_t qo = 1 + quantize(plane.offset, -cell_diagonal, cell_diagonal, kOffsetSteps);
  return qx | qy << 10 | qo << 20;
}

OccluderPlane decode_occluder_plane(std::uint32_t word, float cell_diagonal) {
  const float x = static_cast<float>(word & 0x3ffu) * (2.0f / kNormalSteps) - 1.0f;
  const float y = static_cast<float>((word >> 10) & 0x3ffu) * (2.0f / kNormalSteps) - 1.0f;
  const float z = 1.0f - std::fabs(x) - std::fabs(y);
  const float t = std::max(-z, 0.0f);
  const Vec3 n{x - t * sign_not_zero(x), y - t * sign_not_zero(y), z};
  const float q = static_cast<float>(word >> 20);
  OccluderPlane plane;
  plane.normal = normalize(n);
  plane.offset = cell_diagonal * ((q - 1.0f) * (2.0f / kOffsetSteps) - 1.0f);
  return plane;
}

float occluder_visibility(std::uint32_t word, const Vec3& offset_local, float cell_diagonal) {
  if (word == kClearOctant) return 1.0f;
  const OccluderPlane plane = decode_occluder_plane(word, cell_diagonal);
  const float s = dot(plane.normal, offset_local) + plane.offset;
  return std::clamp(1.0f + s / (kVisibilityBand * cell_diagonal), 0.0f, 1.0f);
}

}  // namespace probekit
