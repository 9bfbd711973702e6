// Automatic volume placement: the whole drivable road lies in inner boxes, neighbours overlap
// by their fades, tunnels carry environment maps, and the 1D/2D/point volumes are there.
#include "probekit/scene/volume_placement.h"

#include <cmath>

#include <gtest/gtest.h>

#include "probekit/runtime/world/probe_world.h"
#include "probekit/scene/track.h"

namespace probekit::scene {
namespace {

struct Placed {
  TrackWorld world;
  VolumePlacement placement;
};

const Placed& shared() {
  static const Placed p = [] {
    TrackSettings s;
    s.length_m = 400.0f;
    s.seed = 11;
    Placed out;
    out.world = std::move(generate_track(s).value());
    out.placement = std::move(place_volumes(out.world).value());
    return out;
  }();
  return p;
}

TEST(VolumePlacement, EveryRoadPointIsInAnInnerBox) {
  const Placed& p = shared();
  const TrackCentreline& line = p.world.centreline;
  const float half = 0.5f * p.world.settings.road_width_m;
  std::size_t checked = 0;
  for (float s = 0.0f; s < line.length(); s += 0.5f) {
    for (float x = -half; x <= half + 1e-3f; x += 0.5f) {
      const Vec3 road = line.surface_point(s, x);
      // The road surface itself and the height of a car's roof above it.
      for (const Vec3& q : {road, road + line.frame(s).up * 1.5f}) {
        bool inside = false;
        for (std::size_t v = 0; v < p.placement.volumes.size() && !inside; ++v) {
          const PlacedVolumeKind k = p.placement.kinds[v];
          if (k == PlacedVolumeKind::road || k == PlacedVolumeKind::tunnel)
            inside = inside_inner_box(p.placement.volumes[v], q);
        }
        EXPECT_TRUE(inside) << "s = " << s << ", x = " << x;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 35000u);
}

TEST(VolumePlacement, TheCoverageCheckCanFail) {
  // Without a volume the points it covered alone are uncovered: the check above is not vacuous.
  const Placed& p = shared();
  const VolumeDescription& first = p.placement.volumes[3];
  const Vec3 centre = first.box.centre;
  std::size_t others = 0;
  for (std::size_t v = 0; v < p.placement.volumes.size(); ++v) {
    if (v != 3 && inside_inner_box(p.placement.volumes[v], centre)) ++others;
  }
  EXPECT_EQ(others, 0u);
  EXPECT_TRUE(inside_inner_box(first, centre));
}

TEST(VolumePlacement, NeighboursOverlapByTheirFade) {
  const Placed& p = shared();
  const VolumePlacementSettings st;
  std::size_t chain = 0;
  for (std::size_t v = 0; v < p.placement.volumes.size(); ++v) {
    const PlacedVolumeKind k = p.placement.kinds[v];
    if (k != PlacedVolumeKind::road && k != PlacedVolumeKind::tunnel) continue;
    ++chain;
    const VolumeDescription& a = p.placement.volumes[v];
    EXPECT_EQ(a.fade_distance.z, st.fade_along_m);
    // The point fade/2 past this segment's end, on the road, is in this volume's outer box
    // (weight > 0) and in the next volume's inner box.
    const float s_end =
        v + 1 < p.placement.segment_starts.size() ? p.placement.segment_starts[v + 1] : p.world.centreline.length();
    const Vec3 q = p.world.centreline.frame(s_end + 0.5f * st.fade_along_m).position + Vec3{0, 1, 0};
    const Vec3 l = world_to_local(a.box, q);
    EXPECT_GT(volume_fade_weight(l, a.box.half_extents, a.fade_distance), 0.0f) << a.name;
    const VolumeDescription& b = p.placement.volumes[(v + 1) % p.placement.segment_starts.size()];
    EXPECT_TRUE(inside_inner_box(b, q)) << b.name;
  }
  EXPECT_EQ(chain, p.placement.segment_starts.size());
  EXPECT_GE(chain, 8u);
}

TEST(VolumePlacement, BoxesFollowTheRoad) {
  const Placed& p = shared();
  for (std::size_t v = 0; v < p.placement.segment_starts.size(); ++v) {
    const VolumeDescription& vol = p.placement.volumes[v];
    const Vec3 h = vol.box.half_extents;
    EXPECT_GT(h.z, 2.0f * h.x) << vol.name;  // long and thin
    // Barrier to barrier plus margin and fade, widened by the bend of a 40 m segment on this
    // small loop (sagitta 40^2 / (8 R), about 4 m at R = 50 m).
    EXPECT_LT(h.x, 0.5f * p.world.settings.road_width_m + p.world.settings.shoulder_m + 1.5f + 5.0f);
    // Rotated to the road: the box's z axis is close to the tangent.
    const Vec3 z = to_mat3(vol.box.rotation).column(2);
    const TrackFrame f = p.world.centreline.frame(p.placement.segment_starts[v]);
    EXPECT_GT(std::fabs(dot(z, f.tangent)), 0.8f);
    ASSERT_TRUE(vol.spacing.has_value());
    EXPECT_EQ(vol.density.z, density_for_spacing(h.z, vol.spacing->z));
  }
}

TEST(VolumePlacement, TunnelsHaveEnvironmentMapsAndPriority) {
  const Placed& p = shared();
  ASSERT_GT(p.placement.count(PlacedVolumeKind::tunnel), 0u);
  for (std::size_t v = 0; v < p.placement.volumes.size(); ++v) {
    const bool tunnel = p.placement.kinds[v] == PlacedVolumeKind::tunnel;
    EXPECT_EQ(p.placement.volumes[v].environment_map, tunnel);
    if (tunnel) {
      EXPECT_EQ(p.placement.volumes[v].priority, 1);
      const float s = p.placement.segment_starts[v] + 1.0f;
      EXPECT_TRUE(p.world.in_tunnel(s));
    }
  }
}

TEST(VolumePlacement, LinesSheetsAndPoints) {
  const Placed& p = shared();
  EXPECT_EQ(p.placement.count(PlacedVolumeKind::overpass_line), 3u);
  EXPECT_EQ(p.placement.count(PlacedVolumeKind::paddock_sheet), 1u);
  EXPECT_EQ(p.placement.count(PlacedVolumeKind::garage_point), 1u);
  for (std::size_t v = 0; v < p.placement.volumes.size(); ++v) {
    const ProbeGridDims d = p.placement.volumes[v].density;
    switch (p.placement.kinds[v]) {
      case PlacedVolumeKind::overpass_line:
        EXPECT_TRUE(d.x == 1 && d.y == 1 && d.z > 1);
        // Over the deck's middle, a car's height above it, is in the deck line.
        if (p.placement.volumes[v].name == "overpass deck") {
          EXPECT_TRUE(inside_inner_box(p.placement.volumes[v], p.world.overpass.centre + Vec3{0, 1, 0}));
        }
        break;
      case PlacedVolumeKind::paddock_sheet: EXPECT_TRUE(d.x > 1 && d.y == 1 && d.z > 1); break;
      case PlacedVolumeKind::garage_point:
        EXPECT_EQ(d.count(), 1u);
        EXPECT_TRUE(inside_inner_box(p.placement.volumes[v], p.world.paddock.garage.centre));
        break;
      default: EXPECT_GT(d.y, 1u); break;
    }
  }
}

TEST(VolumePlacement, MakesAValidWorld) {
  const Placed& p = shared();
  ProbeWorld world;
  world.global_probe = p.placement.global_probe;
  for (const VolumeDescription& v : p.placement.volumes) world.volumes.push_back(to_probe_volume(v));
  const Status s = validate_world(world);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().to_string());
  EXPECT_EQ(world.probe_count(), p.placement.probe_count());
}

TEST(VolumePlacement, SettingsAreCheckedAndUsed) {
  VolumePlacementSettings st;
  st.spacing_along_m = 0.0f;
  Result<VolumePlacement> r = place_volumes(shared().world, st);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().element, "spacing_along_m");
  st = {};
  st.spacing_along_m = 2.0f;
  st.overpass_lines = false;
  r = place_volumes(shared().world, st);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->count(PlacedVolumeKind::overpass_line), 0u);
  EXPECT_GT(r->probe_count(), shared().placement.probe_count());
}

}  // namespace
}  // namespace probekit::scene
