// Box arithmetic the renderer's passes share (world-space axis-aligned boxes of runtime volume.h).
#pragma once

#include "probekit/runtime/world/volume.h"

namespace probekit::render {

// Whether two closed boxes share a point.
inline bool overlaps(const Aabb& a, const Aabb& b) {
  return a.min.x <= b.max.x && b.min.x <= a.max.x && a.min.y <= b.max.y && b.min.y <= a.max.y && a.min.z <= b.max.z &&
         b.min.z <= a.max.z;
}

}  // namespace probekit::render
