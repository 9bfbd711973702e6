// The automatic placement on the procedural track, following its asphalt: every centreline
// point (and the space a car takes above it) is at full weight in some volume, the boxes lie
// along the road, and roofed pieces are tunnels where the track has tunnels.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "probekit/scene/auto_volumes.h"
#include "probekit/scene/track.h"
#include "probekit/scene/volume_placement.h"

namespace probekit::scene {
namespace {

TEST(AutoVolumesOnTheTrack, FollowingTheAsphaltCoversTheRoad) {
  TrackSettings ts;
  ts.length_m = 400.0f;
  ts.seed = 11;
  const TrackWorld world = std::move(generate_track(ts).value());
  AutoVolumeSettings settings;
  settings.follow = {"asphalt"};
  Result<AutoVolumePlacement> placed = auto_place_volumes(world.scene, settings);
  ASSERT_TRUE(placed.ok()) << placed.error().to_string();
  const AutoVolumePlacement& p = *placed;
  EXPECT_GT(p.report.coverage(), 0.97);
  std::size_t points = 0, covered = 0, along = 0;
  for (float s = 0.0f; s < world.centreline.length(); s += 1.0f) {
    for (const float up : {0.0f, 1.5f}) {
      const Vec3 q = world.centreline.surface_point(s, 0.0f) + Vec3{0.0f, up, 0.0f};
      ++points;
      for (const VolumeDescription& v : p.volumes) {
        if (!inside_inner_box(v, q)) continue;
        ++covered;
        const Vec3 z = to_mat3(v.box.rotation).column(2);
        const TrackFrame f = world.centreline.frame(s);
        along += std::fabs(dot(z, normalize(cross(f.right, f.up)))) > 0.8f ? 1 : 0;
        break;
      }
    }
  }
  EXPECT_GT(static_cast<double>(covered), 0.97 * static_cast<double>(points));
  EXPECT_GT(static_cast<double>(along), 0.8 * static_cast<double>(covered));  // bends widen a few pieces
  if (!world.tunnels.empty()) {
    EXPECT_GT(p.count(AutoVolumeKind::tunnel), 0u);
  }
  const VolumePlacement own = std::move(place_volumes(world).value());
  std::printf(
      "track 400 m, %zu tunnels: auto %zu volumes (%zu tunnel), %llu probes; track placement %zu volumes, %llu "
      "probes\n",
      world.tunnels.size(), p.volumes.size(), p.count(AutoVolumeKind::tunnel),
      static_cast<unsigned long long>(p.probe_count()), own.volumes.size(),
      static_cast<unsigned long long>(own.probe_count()));
}

}  // namespace
}  // namespace probekit::scene
