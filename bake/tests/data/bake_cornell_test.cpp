// The Cornell box (../shared/data/scenes/cornell-box): probes captured at test quality agree
// with a high-sample reference, probes inside the tall block are found and repaired, and the
// bake is byte-identical on one and two threads.
#include <cmath>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "../unit/bake_test_scenes.h"
#include "probekit/bake/bake.h"
#include "probekit/bake/capture.h"
#include "probekit/bake/rng.h"
#include "probekit/bake/sampling.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/testing/shared_data.h"

namespace probekit::bake {
namespace {

constexpr const char* kCornell = "data/scenes/cornell-box/CornellBox-Original.gltf";

scene::Scene load_cornell() {
  auto s = scene::import_gltf(::probekit::testing::shared_path(kCornell));
  EXPECT_TRUE(s.ok()) << s.error().to_string();
  return s.ok() ? std::move(*s) : scene::Scene{};
}

scene::VolumeDescription volume(const Vec3& centre, const Vec3& half, ProbeGridDims density) {
  return testing::grid_volume("cornell", centre, half, density);
}

const Vec3 kNormals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

TEST(Cornell, ProbesAgreeWithAHighSampleReference) {
  PROBEKIT_REQUIRE_SHARED(kCornell);
  const scene::Scene s = load_cornell();
  PathSettings ps;  // the defaults: 3 bounces
  testing::TraceRig rig(s, ps);
  // The room's centre, and a point above the short block near the green wall, lit mostly by
  // the ceiling's bounce light (so noisier). Tolerances are 5 standard deviations of the test
  // capture's irradiance over 40 seeds, as a fraction of the probe's mean irradiance over the
  // six normals: at most 1.2 % at the centre and 3.1 % at the side point (the reference has a
  // quarter of that noise, and the mean of the test capture lies within 0.9 % of it).
  struct Case {
    Vec3 p;
    double tolerance;
  };
  for (const Case c : {Case{{0.0f, 1.0f, 0.0f}, 0.06}, Case{{0.6f, 1.4f, 0.5f}, 0.16}}) {
    const Vec3 p = c.p;
    CaptureWorkspace ws;
    CaptureSettings reference;
    reference.face_size = 16;
    reference.samples_per_texel = 64;  // 16 times the test capture's paths, 4 times finer texels
    const ProbeCapture ref = capture_probe(*rig.paths, p, reference, hash_key({1, 2}), ws);
    CaptureSettings test;
    test.face_size = 8;
    test.samples_per_texel = 16;
    const ProbeCapture got = capture_probe(*rig.paths, p, test, hash_key({3, 4}), ws);
    double mean = 0.0;
    for (const Vec3& n : kNormals) mean += luminance(testing::irradiance(ref.sh, n)) / 6.0;
    ASSERT_GT(mean, 0.1);
    for (const Vec3& n : kNormals) {
      const float e_ref = luminance(testing::irradiance(ref.sh, n));
      const float e = luminance(testing::irradiance(got.sh, n));
      EXPECT_NEAR(e, e_ref, c.tolerance * mean) << "probe (" << p.x << ", " << p.y << ", " << p.z << "), normal ("
                                                << n.x << ", " << n.y << ", " << n.z << ")";
    }
    EXPECT_EQ(got.stats.back_hits, 0u);  // open space
  }
}

TEST(Cornell, ProbesInsideTheTallBlockAreFoundAndRepaired) {
  PROBEKIT_REQUIRE_SHARED(kCornell);
  const scene::Scene s = load_cornell();
  // A 3 x 3 x 3 grid whose middle column passes through the tall block (x -0.71..0.04,
  // z -0.67..0.09, up to 1.2 m): probes at y = 0.7 and 1.1 are inside it, y = 1.5 above it.
  // Every other probe is in open space (above the short block, which ends at 0.6 m).
  BakeInputs in;
  in.scene = &s;
  in.volumes = {volume({-0.33f, 1.1f, -0.29f}, {0.55f, 0.4f, 0.55f}, {3, 3, 3})};
  BakeSettings st;
  st.capture.face_size = 8;
  st.capture.samples_per_texel = 1;
  st.path.max_bounces = 2;
  auto r = bake(in, st);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const ProbeVolume& v = r->world.volumes[0];
  const VolumeReport& vr = r->report.volumes[0];
  EXPECT_EQ(vr.inside_geometry, 2u);
  EXPECT_EQ(vr.outside_world, 0u);
  // Relocation (at most 45 % of the cell: 0.25 m across, 0.18 m up) gets both out: the upper
  // one through the block's top 0.1 m above it, the lower one past an edge of the block.
  EXPECT_EQ(vr.relocated, 2u);
  EXPECT_EQ(vr.filled, 0u);
  EXPECT_EQ(vr.valid, 27u);
  const std::size_t low = v.probe_index(1, 0, 1), high = v.probe_index(1, 1, 1);
  EXPECT_EQ(v.validity[low], 1);
  EXPECT_EQ(v.validity[high], 1);
  for (const std::uint32_t j : {0u, 1u}) {
    // Repaired light is light of the room, not the black inside of the block: within the
    // range of its grid neighbours (which span a shadowed corner and the lamp's light).
    float lo = 1e30f, hi = 0.0f;
    const int offsets[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    for (const auto& o : offsets) {
      const int ni = 1 + o[0], nj = static_cast<int>(j) + o[1], nk = 1 + o[2];
      if (nj < 0 || nj > 2) continue;
      const float c = v.probes[v.probe_index(static_cast<std::uint32_t>(ni), static_cast<std::uint32_t>(nj),
                                             static_cast<std::uint32_t>(nk))]
                          .ch[1][0];
      lo = std::min(lo, c);
      hi = std::max(hi, c);
    }
    const float c0 = v.probes[v.probe_index(1, j, 1)].ch[1][0];
    EXPECT_GT(c0, 0.5f * lo) << "probe (1, " << j << ", 1)";
    EXPECT_LT(c0, 1.5f * hi) << "probe (1, " << j << ", 1)";
  }
  // Without repair the two are black and flagged.
  st.validity.relocate = false;
  st.validity.fill = false;
  auto raw = bake(in, st);
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(raw->world.volumes[0].validity[low], 0);
  EXPECT_EQ(raw->world.volumes[0].validity[high], 0);
  EXPECT_NEAR(raw->world.volumes[0].probes[low].ch[1][0], 0.0f, 1e-6f);
}

TEST(Cornell, BakeIsByteIdenticalOnOneAndTwoThreads) {
  PROBEKIT_REQUIRE_SHARED(kCornell);
  const scene::Scene s = load_cornell();
  BakeInputs in;
  in.scene = &s;
  in.volumes = {volume({0.0f, 1.0f, 0.0f}, {0.9f, 0.9f, 0.9f}, {3, 3, 3})};
  BakeSettings st;
  st.capture.face_size = 8;
  st.capture.samples_per_texel = 2;
  st.seed = 12345;
  std::vector<std::uint8_t> bytes[2];
  for (int t = 0; t < 2; ++t) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(t + 1));
    auto r = bake(in, st);
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    auto b = write_probes(r->world);
    ASSERT_TRUE(b.ok());
    bytes[t] = std::move(*b);
  }
  EXPECT_EQ(bytes[0], bytes[1]);
  // The world reads back with the probes in it.
  auto back = read_probes(bytes[0]);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(back->volumes.size(), 1u);
  EXPECT_EQ(back->volumes[0].probe_count(), 27u);
}

}  // namespace
}  // namespace probekit::bake
