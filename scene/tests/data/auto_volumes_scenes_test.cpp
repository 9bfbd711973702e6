// Automatic volume placement on the real scenes of ../shared/data/scenes (each PROVENANCE.md
// says what they hold): placement succeeds in seconds, covers at least 95 % of the walkable
// up-facing surface with full-weight regions, puts interior volumes where the scene is roofed,
// and places a sane number of probes. docs/auto-volumes.md lists the figures.
#include <chrono>
#include <cstdio>

#include <gtest/gtest.h>

#include "probekit/scene/auto_volumes.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/testing/shared_data.h"

namespace probekit::scene {
namespace {

struct Case {
  const char* file;
  std::uint64_t min_probes, max_probes;
  bool roofed;  // the scene has roofed floors: interior volumes expected
};

void expect_placement(const Case& c, const AutoVolumeSettings& settings, double min_coverage) {
  auto imported = import_gltf(probekit::testing::shared_path(c.file));
  ASSERT_TRUE(imported.ok()) << imported.error().to_string();
  const auto t0 = std::chrono::steady_clock::now();
  Result<AutoVolumePlacement> placed = auto_place_volumes(*imported, settings);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(placed.ok()) << placed.error().to_string();
  const AutoVolumePlacement& p = *placed;
  std::printf("%s: %zu volumes (%zu interior, %zu road), %llu probes, coverage %.2f %% of %.1f m^2, %.2f s\n", c.file,
              p.volumes.size(), p.count(AutoVolumeKind::interior), p.count(AutoVolumeKind::road),
              static_cast<unsigned long long>(p.probe_count()), 100.0 * p.report.coverage(), p.report.target_area_m2,
              seconds);
  EXPECT_GE(p.report.coverage(), min_coverage) << c.file;
  EXPECT_GE(p.probe_count(), c.min_probes) << c.file;
  EXPECT_LE(p.probe_count(), c.max_probes) << c.file;
  EXPECT_LT(seconds, 20.0) << c.file;  // a few seconds on a shared 2-core machine
  if (c.roofed) {
    EXPECT_GT(p.count(AutoVolumeKind::interior), 0u) << c.file;
  }
}

class AutoVolumesScenes : public ::testing::TestWithParam<Case> {};

TEST_P(AutoVolumesScenes, CoverTheWalkableSurface) {
  PROBEKIT_REQUIRE_SHARED(GetParam().file);
  expect_placement(GetParam(), {}, 0.95);
}

INSTANTIATE_TEST_SUITE_P(Scenes, AutoVolumesScenes,
                         ::testing::Values(Case{"data/scenes/living-room/living_room.glb", 500, 50000, true},
                                           Case{"data/scenes/zdm2/zdm2.glb", 5000, 500000, true},
                                           Case{"data/scenes/hotel-room/hotel-room-decoded.glb", 200, 50000, true},
                                           Case{"data/scenes/japanese-bridge-garden/japanese-bridge-garden-decoded.glb",
                                                200, 50000, false},
                                           Case{"data/scenes/truck-town/truck-town-png.glb", 50000, 2000000, true}));

TEST(AutoVolumesTruckTown, FollowsTheRaisedRaceTrack) {
  const Case c{"data/scenes/truck-town/truck-town-png.glb", 1000, 100000, false};
  PROBEKIT_REQUIRE_SHARED(c.file);
  AutoVolumeSettings settings;
  settings.follow = {"RacetrackMesh"};
  expect_placement(c, settings, 0.99);
}

}  // namespace
}  // namespace probekit::scene
