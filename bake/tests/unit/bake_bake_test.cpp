// bake() as a whole: determinism across thread counts, cancellation, the memory limit, settings
// checks, the global probe sources, cubemap atlases and the bake log.
#include "probekit/bake/bake.h"

#include <atomic>
#include <cstring>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "bake_test_scenes.h"
#include "probekit/bake/atlas.h"
#include "probekit/bake/bake_log.h"
#include "probekit/runtime/core/half.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/runtime/sh/lights.h"
#include "probekit/testing/peak_memory.h"

namespace probekit::bake {
namespace {

using testing::finish;

// A room with a lamp, a block (so some probes are invalid and get repaired), a realtime light
// and a baked point light.
scene::Scene test_room() {
  scene::Scene s = testing::lamp_room(0.2f);
  scene::Light point;
  point.type = scene::LightType::point;
  point.intensity = 5.0f;
  point.position = {1.0f, 1.0f, 1.0f};
  scene::Light realtime = point;
  realtime.baked = false;
  s.lights = {point, realtime};
  finish(s);
  return s;
}

scene::VolumeDescription volume(const Vec3& centre, const Vec3& half, ProbeGridDims density) {
  return testing::grid_volume("v", centre, half, density);
}

BakeInputs inputs_for(const scene::Scene& s) {
  BakeInputs in;
  in.scene = &s;
  in.volumes = {volume({0, 0, 0}, {1.5f, 1.5f, 1.5f}, {3, 3, 3}), volume({0, -1, 0}, {1.0f, 0.5f, 1.0f}, {4, 1, 2})};
  return in;
}

BakeSettings fast() {
  BakeSettings s;
  s.capture.face_size = 6;
  s.capture.samples_per_texel = 2;
  s.path.max_bounces = 2;
  return s;
}

std::vector<std::uint8_t> world_bytes(const ProbeWorld& w) {
  auto bytes = write_probes(w);
  EXPECT_TRUE(bytes.ok()) << bytes.error().to_string();
  return bytes.ok() ? *bytes : std::vector<std::uint8_t>{};
}

TEST(Bake, IsByteIdenticalForOneAndTwoThreads) {
  const scene::Scene s = test_room();
  const BakeInputs in = inputs_for(s);
  BakeSettings settings = fast();
  settings.keep_cubemaps = true;
  std::vector<std::uint8_t> bytes[2];
  std::vector<std::uint16_t> cubes[2];
  for (int t = 0; t < 2; ++t) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(t + 1));
    auto r = bake(in, settings);
    ASSERT_TRUE(r.ok()) << r.error().to_string();
    EXPECT_EQ(r->report.threads, static_cast<unsigned>(t + 1));
    bytes[t] = world_bytes(r->world);
    cubes[t] = r->cubemaps[0].values;
    // The block at the centre makes the middle probe invalid, and it is repaired.
    EXPECT_EQ(r->report.volumes[0].inside_geometry, 1u);
    EXPECT_EQ(r->report.volumes[0].relocated, 1u);
  }
  ASSERT_FALSE(bytes[0].empty());
  EXPECT_EQ(bytes[0], bytes[1]);
  EXPECT_EQ(cubes[0], cubes[1]);
  // The explicit thread setting gives the same bytes too; another seed does not.
  settings.threads = 2;
  auto two = bake(in, settings);
  ASSERT_TRUE(two.ok());
  EXPECT_EQ(world_bytes(two->world), bytes[0]);
  settings.seed = 1;
  auto other = bake(in, settings);
  ASSERT_TRUE(other.ok());
  EXPECT_NE(world_bytes(other->world), bytes[0]);
}

TEST(Bake, CancellationReturnsTheCancelledError) {
  const scene::Scene s = test_room();
  const BakeInputs in = inputs_for(s);
  BakeControl before;
  before.cancel = true;
  auto r = bake(in, fast(), &before);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::cancelled);

  // Cancelled half way: from another thread once some probes are done.
  BakeSettings slow = fast();
  slow.capture.samples_per_texel = 64;
  slow.threads = 1;
  BakeControl control;
  std::thread canceller([&] {
    while (control.probes_done.load() < 2) std::this_thread::yield();
    control.cancel = true;
  });
  auto r2 = bake(in, slow, &control);
  canceller.join();
  ASSERT_FALSE(r2.ok());
  EXPECT_EQ(r2.error().kind, ErrorKind::cancelled);
  EXPECT_LT(control.probes_done.load(), control.probes_total.load());
}

TEST(Bake, RefusesABakeAboveTheMemoryLimit) {
  const scene::Scene s = test_room();
  BakeInputs in = inputs_for(s);
  BakeSettings settings = fast();
  const MemoryEstimate m = estimate_bake_memory(in, settings);
  EXPECT_GT(m.total(), 0u);
  EXPECT_GT(m.embree_bytes, 0u);
  EXPECT_GT(m.workspace_bytes, 0u);
  settings.memory_limit_bytes = m.total() - 1;
  auto r = bake(in, settings);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().element, "memory");
  EXPECT_EQ(r.error().kind, ErrorKind::limit);
  EXPECT_NE(r.error().message.find("--memory-limit"), std::string::npos);  // names the option
  settings.memory_limit_bytes = m.total();
  EXPECT_TRUE(bake(in, settings).ok());
  // Keeping cubemaps costs their halves (and one float atlas).
  settings.keep_cubemaps = true;
  EXPECT_EQ(estimate_bake_memory(in, settings).cubemap_bytes,
            (27u + 8u) * cubemap_value_count(6) * 2 + 27u * cubemap_value_count(6) * 4);
}

using ::probekit::testing::peak_rss_bytes;

// The estimate is checked before anything it counts is allocated: one volume of 2^24 probes
// (1.8 GiB of SH alone) under a 100 MiB limit is refused without the process growing.
TEST(Bake, RefusesAVolumeOverTheLimitBeforeAllocatingIt) {
  const scene::Scene s = test_room();
  BakeInputs in = inputs_for(s);
  in.volumes.resize(1);
  in.volumes[0].density = {256, 256, 256};
  BakeSettings settings = fast();
  settings.memory_limit_bytes = std::uint64_t{100} << 20;
  const std::uint64_t before = peak_rss_bytes();
  auto r = bake(in, settings);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::limit);
  EXPECT_NE(r.error().message.find("more than the limit of 100.0 MiB"), std::string::npos) << r.error().message;
  EXPECT_LT(peak_rss_bytes() - before, std::uint64_t{64} << 20);
}

// The per-thread scratch does not grow with the lights (shadow rays are traced in batches), and
// the scene's decoded textures are part of the estimate.
TEST(Bake, TheEstimateCountsTexturesAndNotLights) {
  scene::Scene s = test_room();
  BakeInputs in = inputs_for(s);
  const MemoryEstimate base = estimate_bake_memory(in, fast());
  EXPECT_EQ(base.scene_bytes, s.memory_bytes());
  for (int i = 0; i < 20000; ++i) {
    scene::Light light;
    light.type = scene::LightType::point;
    light.position = {0.5f, 0.5f, 0.5f};
    s.lights.push_back(light);
  }
  scene::TextureImage texture;
  texture.image.width = texture.image.height = 512;
  texture.image.pixels.resize(512 * 512 * 4);
  s.textures.push_back(texture);
  const MemoryEstimate more = estimate_bake_memory(in, fast());
  EXPECT_EQ(more.workspace_bytes, base.workspace_bytes);
  EXPECT_EQ(more.scene_bytes, base.scene_bytes + 512 * 512 * 4);
}

TEST(Bake, ChecksSettingsAndVolumes) {
  const scene::Scene s = test_room();
  BakeInputs in = inputs_for(s);
  const auto fails = [&](BakeSettings st, const std::string& element, ErrorKind kind = ErrorKind::invalid_argument) {
    auto r = bake(in, st);
    ASSERT_FALSE(r.ok()) << element;
    EXPECT_EQ(r.error().element, element) << r.error().to_string();
    EXPECT_EQ(r.error().kind, kind) << r.error().to_string();
  };
  BakeSettings st = fast();
  st.capture.face_size = 0;
  fails(st, "face size");
  st = fast();
  st.capture.samples_per_texel = 0;
  fails(st, "samples");
  st = fast();
  st.path.max_bounces = kMaxBounces + 1;
  fails(st, "bounces");
  st = fast();
  st.validity.back_face_threshold = 0.0f;
  fails(st, "back-face threshold");
  st = fast();
  st.validity.max_relocation = 0.5f;
  fails(st, "relocation");
  st = fast();
  st.validity.reach = -1.0f;
  fails(st, "reach");
  st = fast();
  st.global.source = GlobalProbeSource::point;
  st.global.point = {NAN, 0, 0};
  fails(st, "global probe point");
  EXPECT_FALSE(bake(BakeInputs{}, fast()).ok());
}

// Without volumes the world is the global probe alone: what lights everything.
TEST(Bake, WithoutVolumesTheWorldHoldsTheGlobalProbeOnly) {
  const scene::Scene s = test_room();
  BakeInputs in = inputs_for(s);
  in.volumes.clear();
  in.sky = Sky::uniform({0.25f, 0.5f, 1.0f});
  auto r = bake(in, fast());
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_TRUE(r->world.volumes.empty());
  EXPECT_EQ(r->report.probes, 0u);
  EXPECT_EQ(r->world.global_probe, in.sky.radiance_sh());
}

TEST(Bake, GlobalProbeComesFromTheChosenSource) {
  const scene::Scene s = test_room();
  BakeInputs in = inputs_for(s);
  in.sky = Sky::uniform({0.25f, 0.5f, 1.0f});
  BakeSettings st = fast();
  auto sky = bake(in, st);
  ASSERT_TRUE(sky.ok());
  EXPECT_EQ(sky->world.global_probe, in.sky.radiance_sh());  // no directional lights here

  st.global.source = GlobalProbeSource::light_rig;
  st.global.rig = sh_ambient_light({3, 3, 3});
  auto rig = bake(in, st);
  ASSERT_TRUE(rig.ok());
  EXPECT_EQ(rig->world.global_probe, st.global.rig);

  // Captured at a point: the same capture a probe there would get (with the global key).
  st.global.source = GlobalProbeSource::point;
  st.global.point = {0.5f, 0.5f, 1.5f};
  auto point = bake(in, st);
  ASSERT_TRUE(point.ok());
  testing::TraceRig trace(s, st.path, in.sky);
  CaptureWorkspace ws;
  CaptureSettings cs = st.capture;
  cs.reach = kInfinity;
  const ProbeCapture c =
      capture_probe(*trace.paths, st.global.point, cs, probe_key(st.seed, kGlobalProbeVolume, 0, 0), ws);
  // (The bake traces with denormals flushed to zero, this test thread does not: allow for the
  // last bits.)
  for (int ch = 0; ch < 3; ++ch) {
    for (int i = 0; i < kShCoeffCount; ++i) {
      EXPECT_NEAR(point->world.global_probe.at(ch, i), c.sh.at(ch, i), 1e-5f * c.sh.at(ch, 0));
    }
  }
  EXPECT_GT(point->world.global_probe.ch[0][0], 0.0f);
}

TEST(Bake, ReportAndLogDescribeTheBake) {
  const scene::Scene s = test_room();
  const BakeInputs in = inputs_for(s);
  auto r = bake(in, fast());
  ASSERT_TRUE(r.ok());
  const BakeReport& rep = r->report;
  EXPECT_EQ(rep.probes, 35u);
  EXPECT_EQ(rep.realtime_lights_skipped, 1u);
  EXPECT_EQ(rep.punctual_lights, 1u);
  EXPECT_EQ(rep.emissive_triangles, 2u);
  EXPECT_GE(rep.captures, 35u);
  EXPECT_GT(rep.rays.intersect, 35u * 6u * 36u * 2u - 1u);
  EXPECT_GT(rep.rays.occlusion, 0u);
  ASSERT_EQ(rep.volumes.size(), 2u);
  // The world's validity flags agree with the report.
  for (std::size_t v = 0; v < 2; ++v) {
    std::uint64_t valid = 0;
    for (const auto f : r->world.volumes[v].validity) valid += f;
    EXPECT_EQ(valid, rep.volumes[v].valid);
  }
  BakeLogContext ctx;
  ctx.scene = "room.gltf";
  ctx.world = "room.probes";
  ctx.atlases = {"a.exr"};
  const auto j = nlohmann::json::parse(bake_log_json(rep, fast(), ctx));
  EXPECT_EQ(j["format"], kBakeLogFormat);
  EXPECT_EQ(j["settings"]["face_size"], 6);
  EXPECT_EQ(j["settings"]["bounces"], 2);
  EXPECT_EQ(j["rays"]["total"], rep.rays.total());
  EXPECT_GT(j["rays"]["per_second"].get<double>(), 0.0);
  EXPECT_EQ(j["probes"]["total"], 35);
  EXPECT_EQ(j["volumes"].size(), 2u);
  EXPECT_EQ(j["volumes"][0]["invalid"]["inside_geometry"], rep.volumes[0].inside_geometry);
  EXPECT_EQ(j["volumes"][0]["relocated"], rep.volumes[0].relocated);
  EXPECT_TRUE(j["volumes_file"].is_null());
  EXPECT_EQ(j["atlases"][0], "a.exr");
}

TEST(Bake, AtlasLaysOutEveryProbesFaces) {
  const scene::Scene s = test_room();
  BakeInputs in;
  in.scene = &s;
  in.volumes = {volume({0, -1, 0}, {1.0f, 0.5f, 1.0f}, {4, 1, 2})};
  BakeSettings st = fast();
  st.keep_cubemaps = true;
  auto r = bake(in, st);
  ASSERT_TRUE(r.ok());
  const VolumeCubemaps& c = r->cubemaps[0];
  auto atlas = cubemap_atlas_image(c);
  ASSERT_TRUE(atlas.ok()) << atlas.error().to_string();
  const int n = 6;
  EXPECT_EQ(atlas->width, 6 * n * 4);
  EXPECT_EQ(atlas->height, n * 1 * 2);
  // Probe (i, j, k) = (3, 0, 1), face -Y (3), texel (2, 5).
  const std::size_t probe = 3 + 4 * (0 + 1 * 1);
  const std::size_t value = probe * cubemap_value_count(n) + ((3 * n + 5) * n + 2) * 3;
  const Vec3 pixel = atlas->at(6 * n * 3 + 3 * n + 2, n * (0 + 1 * 1) + 5);
  EXPECT_EQ(pixel.x, half_to_float(c.values[value]));
  EXPECT_EQ(pixel.z, half_to_float(c.values[value + 2]));
  // The floor is below: the -Y face of a probe 0.5 m above the floor sees lit floor.
  EXPECT_GT(pixel.y, 0.0f);
  VolumeCubemaps bad = c;
  bad.values.pop_back();
  EXPECT_FALSE(cubemap_atlas_image(bad).ok());
}

}  // namespace
}  // namespace probekit::bake
