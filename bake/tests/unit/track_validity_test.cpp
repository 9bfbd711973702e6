// "No valid probe lies inside geometry", on a baked procedural track: every probe the
// bake keeps valid at its grid point passes an independent, finer back-face survey; the probes
// relocation saves are exactly the extra valid ones; and the invalid ones are where the design
// says they are (the road chain's layer under the asphalt holds most of them).
#include <gtest/gtest.h>

#include "probekit/bake/bake.h"
#include "probekit/bake/capture.h"
#include "probekit/bake/hemisphere_sky.h"
#include "probekit/bake/traced_scene.h"
#include "probekit/scene/track.h"
#include "probekit/scene/volume_placement.h"

namespace probekit::bake {
namespace {

struct TrackBake {
  scene::TrackWorld track;
  scene::VolumePlacement placement;
};

const TrackBake& short_track() {
  static const TrackBake t = [] {
    scene::TrackSettings ts;
    ts.length_m = 300.0f;
    ts.seed = 5;
    TrackBake b{scene::generate_track(ts).value(), {}};
    b.placement = scene::place_volumes(b.track).value();
    return b;
  }();
  return t;
}

BakeResult bake_track(bool relocate) {
  const TrackBake& t = short_track();
  BakeInputs inputs;
  inputs.scene = &t.track.scene;
  inputs.volumes = t.placement.volumes;
  inputs.sky = track_sky(t.track.sky);
  BakeSettings s;
  s.capture.face_size = 6;
  s.capture.samples_per_texel = 1;
  s.path.max_bounces = 0;
  s.validity.relocate = relocate;
  s.seed = 11;
  auto r = bake(inputs, s);
  EXPECT_TRUE(r.ok()) << r.error().to_string();
  return std::move(r).value();
}

TEST(TrackValidity, NoValidProbeLiesInsideGeometry) {
  const TrackBake& t = short_track();
  const BakeResult fixed = bake_track(/*relocate=*/false);
  auto traced = TracedScene::create(t.track.scene, track_sky(t.track.sky), PathSettings{});
  ASSERT_TRUE(traced.ok());
  const Tracer& tracer = (*traced)->tracer();
  RayCounts counts;
  std::uint64_t valid = 0, invalid = 0, checked_invalid_inside = 0;
  for (std::size_t v = 0; v < fixed.world.volumes.size(); ++v) {
    const ProbeVolume& pv = fixed.world.volumes[v];
    for (std::uint32_t k = 0; k < pv.density.z; ++k) {
      for (std::uint32_t j = 0; j < pv.density.y; ++j) {
        for (std::uint32_t i = 0; i < pv.density.x; ++i) {
          const Vec3 p = pv.probe_position(i, j, k);
          // 6 * 24^2 rays, keyed apart from the bake's: an independent look at the same point.
          const CaptureStats s =
              survey_probe(tracer, p, 24, kInfinity, 0x5eed0000u + v * 100000 + pv.probe_index(i, j, k), counts);
          if (pv.is_valid(pv.probe_index(i, j, k))) {
            ++valid;
            // Margin for the bake's coarser, differently jittered survey near the threshold.
            EXPECT_LE(s.back_face_ratio(), kDefaultBackFaceThreshold + 0.1f)
                << "valid probe inside geometry: volume " << v << " (" << pv.name << ") probe " << i << "," << j << ","
                << k;
          } else {
            ++invalid;
            if (s.back_face_ratio() > kDefaultBackFaceThreshold) ++checked_invalid_inside;
          }
        }
      }
    }
  }
  EXPECT_GT(valid, 0u);
  EXPECT_GT(invalid, 0u);
  // The track is open to the sky: invalid probes are inside geometry, not outside the world.
  EXPECT_GE(checked_invalid_inside * 10, invalid * 9);

  // Relocation saves some of them, and only those become valid.
  const BakeResult moved = bake_track(/*relocate=*/true);
  std::uint64_t extra = 0, lost = 0, relocated = 0;
  for (std::size_t v = 0; v < moved.world.volumes.size(); ++v) {
    const ProbeVolume& a = fixed.world.volumes[v];
    const ProbeVolume& b = moved.world.volumes[v];
    for (std::size_t p = 0; p < a.probe_count(); ++p) {
      if (!a.is_valid(p) && b.is_valid(p)) ++extra;
      if (a.is_valid(p) && !b.is_valid(p)) ++lost;
    }
    relocated += moved.report.volumes[v].relocated;
  }
  EXPECT_EQ(lost, 0u);
  EXPECT_EQ(extra, relocated);
}

TEST(TrackValidity, TheRoadChainsInvalidProbesAreUnderTheRoad) {
  const TrackBake& t = short_track();
  const BakeResult r = bake_track(/*relocate=*/false);
  std::uint64_t bottom = 0, above = 0, bottom_total = 0;
  for (std::size_t v = 0; v < r.world.volumes.size(); ++v) {
    if (t.placement.kinds[v] != scene::PlacedVolumeKind::road) continue;
    const ProbeVolume& pv = r.world.volumes[v];
    for (std::uint32_t k = 0; k < pv.density.z; ++k) {
      for (std::uint32_t j = 0; j < pv.density.y; ++j) {
        for (std::uint32_t i = 0; i < pv.density.x; ++i) {
          const bool invalid = !pv.is_valid(pv.probe_index(i, j, k));
          if (j == 0) {
            ++bottom_total;
            bottom += invalid ? 1 : 0;
          } else {
            above += invalid ? 1 : 0;
          }
        }
      }
    }
  }
  ASSERT_GT(bottom_total, 0u);
  // The bottom layer sits 1.5 m under the asphalt: nearly all of it is in the ground; above it
  // only probes in barriers, props or the terrain's cuttings are.
  EXPECT_GE(bottom * 10, bottom_total * 8);
  EXPECT_LT(above, bottom);
}

}  // namespace
}  // namespace probekit::bake
