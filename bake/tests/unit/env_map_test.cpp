// Environment-map probes (env_map.h): the capture sees the closed-form radiance of a furnace and
// the sky of an open scene, is deterministic across thread counts, the EXR round-trips through
// io's readers (OpenEXR cube layout, every mip level), and the pipeline step writes the files and
// the world's references (and leaves the world alone when it fails or is cancelled).
#include "probekit/bake/env_map.h"

#include <atomic>
#include <cmath>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "bake_test_scenes.h"
#include "probekit/bake/rng.h"
#include "probekit/bake/traced_scene.h"
#include "probekit/io/environment_io.h"
#include "probekit/io/exr_mip.h"
#include "probekit/runtime/core/half.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/runtime/sh/cubemap.h"
#include "probekit/testing/shared_data.h"

namespace probekit::bake {
namespace {

using testing::add_box;
using testing::add_material;
using testing::add_quad;
using testing::finish;

scene::Scene furnace_scene(float albedo, float emission) {
  scene::Scene s;
  const auto m = add_material(s, {albedo, albedo, albedo}, {emission, emission, emission});
  add_box(s, m, {-1.0f, -1.0f, -1.0f}, {1.0f, 1.0f, 1.0f}, /*inward=*/true);
  finish(s);
  return s;
}

scene::Scene empty_scene() {
  scene::Scene s;
  finish(s);
  return s;
}

std::unique_ptr<TracedScene> traced(const scene::Scene& s, Sky sky = {}, unsigned bounces = 2) {
  PathSettings ps;
  ps.max_bounces = bounces;
  auto t = TracedScene::create(s, std::move(sky), ps);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().to_string());
  return std::move(t.value());
}

double mean_of(const io::EnvironmentImage& cube, int channel) {
  double sum = 0.0;
  for (std::size_t i = static_cast<std::size_t>(channel); i < cube.image.pixels.size(); i += 3)
    sum += cube.image.pixels[i];
  return sum / static_cast<double>(cube.image.pixels.size() / 3);
}

TEST(EnvMap, FurnaceCaptureSeesTheClosedFormRadiance) {
  // Every wall emits 1 and reflects half: with 2 bounces every direction sees 1 + 0.5 + 0.25.
  const auto s = furnace_scene(0.5f, 1.0f);
  const auto t = traced(s, {}, 2);
  RayCounts counts;
  const auto cube = capture_radiance_cube(t->paths(), {0.2f, -0.3f, 0.1f}, 8, 4, hash_key({1}), counts);
  ASSERT_EQ(cube.face_size(), 8);
  ASSERT_TRUE(cube.valid());
  EXPECT_GT(counts.intersect, 6u * 64u * 4u);
  // Texel noise comes from next-event estimation only (relative sd about 5 % per texel at 4
  // paths): the mean over 384 texels is within 1 %, every texel within 30 %.
  EXPECT_NEAR(mean_of(cube, 1) / 1.75, 1.0, 0.01);
  for (const float v : cube.image.pixels) ASSERT_NEAR(v / 1.75f, 1.0f, 0.3f);
  // Its prefiltered chain is as constant.
  auto chain = prefilter_ggx(cube, {});
  ASSERT_TRUE(chain.ok());
  for (const auto& level : *chain) EXPECT_NEAR(mean_of(level, 0) / 1.75, 1.0, 0.02);
}

TEST(EnvMap, OpenSceneCaptureIsTheSky) {
  const auto s = empty_scene();
  auto sky = Sky::uniform({0.5f, 1.0f, 2.0f});
  const auto t = traced(s, sky);
  RayCounts counts;
  const auto cube = capture_radiance_cube(t->paths(), {0, 0, 0}, 4, 1, hash_key({2}), counts);
  for (std::size_t i = 0; i < cube.image.pixels.size(); i += 3) {
    ASSERT_EQ(cube.image.pixels[i], 0.5f);
    ASSERT_EQ(cube.image.pixels[i + 1], 1.0f);
    ASSERT_EQ(cube.image.pixels[i + 2], 2.0f);
  }
  const auto sky_cube = render_sky_cube(sky, 4, 1, hash_key({2}));
  EXPECT_EQ(sky_cube.image.pixels, cube.image.pixels);
}

TEST(EnvMap, FloorUnderASkyDarkensOnlyTheLowerHemisphere) {
  scene::Scene s;
  const auto grey = add_material(s, {0.5f, 0.5f, 0.5f});
  add_quad(s, grey, {-50.0f, -1.0f, 50.0f}, {100.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -100.0f});  // faces +Y
  finish(s);
  const auto t = traced(s, Sky::uniform({1, 1, 1}), 1);
  RayCounts counts;
  const int n = 8;
  const auto cube = capture_radiance_cube(t->paths(), {0, 0, 0}, n, 4, hash_key({3}), counts);
  for (int face = 0; face < 6; ++face) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const Vec3 d = cube_texel_direction(CubeLayout::gl, face, x, y, n);
        const float v = cube.image.at(x, face * n + y).y;
        if (d.y > 0.2f) {
          EXPECT_EQ(v, 1.0f);
        } else if (d.y < -0.2f) {
          // The floor under a uniform sky of 1: a E / pi = 0.5 (an almost infinite floor).
          EXPECT_NEAR(v, 0.5f, 0.08f);
        }
      }
    }
  }
}

TEST(EnvMap, CaptureIsDeterministicAcrossThreadCounts) {
  const auto s = furnace_scene(0.7f, 1.0f);
  const auto t = traced(s, {}, 3);
  std::vector<float> one, two;
  RayCounts c1, c2;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = capture_radiance_cube(t->paths(), {0.1f, 0.1f, 0.1f}, 8, 2, 42, c1).image.pixels;
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = capture_radiance_cube(t->paths(), {0.1f, 0.1f, 0.1f}, 8, 2, 42, c2).image.pixels;
  }
  EXPECT_EQ(one, two);
  EXPECT_EQ(c1.total(), c2.total());
  RayCounts c3;
  EXPECT_NE(capture_radiance_cube(t->paths(), {0.1f, 0.1f, 0.1f}, 8, 2, 43, c3).image.pixels, one);  // the key matters
}

io::EnvironmentImage pattern_cube(int n) {
  io::EnvironmentImage cube;
  cube.layout = io::EnvironmentLayout::cube;
  cube.image = io::ImageRgb(n, 6 * n);
  for (int face = 0; face < 6; ++face) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        const Vec3 d = cube_texel_direction(CubeLayout::gl, face, x, y, n);
        cube.image.set(x, face * n + y, {1.0f + d.x, 2.0f + d.y * d.y, 0.5f + 0.25f * static_cast<float>(face)});
      }
    }
  }
  return cube;
}

TEST(EnvMap, FileRoundTripThroughIoReaders) {
  ::probekit::testing::ScratchDir dir("probekit-envmap");
  const auto cube = pattern_cube(16);
  GgxPrefilterSettings pf;
  pf.samples = 16;
  auto chain = prefilter_ggx(cube, pf);
  ASSERT_TRUE(chain.ok());
  for (const io::ExrPixelType type : {io::ExrPixelType::float32, io::ExrPixelType::half}) {
    EnvMapSettings settings;
    settings.pixel_type = type;
    const auto path = dir / (type == io::ExrPixelType::half ? "half.exr" : "float.exr");
    auto info = write_environment_map_exr(path, *chain, settings);
    ASSERT_TRUE(info.ok()) << info.error().to_string();
    EXPECT_EQ(info->saturated_values, 0u);
    EXPECT_EQ(info->bytes, std::filesystem::file_size(path));

    // Every level, through the mip reader and back into our layout.
    auto back = read_environment_map_exr(path);
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    ASSERT_EQ(back->size(), chain->size());
    for (std::size_t k = 0; k < chain->size(); ++k) {
      const auto& want = (*chain)[k].image.pixels;
      const auto& got = (*back)[k].image.pixels;
      ASSERT_EQ(got.size(), want.size());
      for (std::size_t i = 0; i < want.size(); ++i) {
        const float expected = type == io::ExrPixelType::half ? half_to_float(float_to_half(want[i])) : want[i];
        ASSERT_EQ(got[i], expected) << "level " << k << " value " << i;
      }
    }
    // The raw file: an OpenEXR cube map, mip-mapped down to 1 x 1, 16 x 96 at level 0.
    auto raw = io::read_exr_mip_levels(path);
    ASSERT_TRUE(raw.ok());
    EXPECT_EQ(raw->info.envmap, io::ExrEnvmap::cube);
    EXPECT_EQ(raw->levels.size(), 7u);  // 16x96 8x48 4x24 2x12 1x6 1x3 1x1
    EXPECT_NE(raw->info.comments.find("roughness"), std::string::npos);
    // io's environment reader recognises the cube layout and gives level 0 in our layout.
    auto env = io::read_environment(path);
    ASSERT_TRUE(env.ok()) << env.error().to_string();
    EXPECT_EQ(env->source_layout, io::SourceLayout::openexr_cube);
    EXPECT_EQ(env->environment.image.pixels, (*back)[0].image.pixels);
  }
}

TEST(EnvMap, HalfOutputSaturatesInsteadOfWritingInf) {
  ::probekit::testing::ScratchDir dir("probekit-envmap");
  auto cube = pattern_cube(2);
  cube.image.pixels[4] = 1e6f;
  std::vector<io::EnvironmentImage> chain = {cube, pattern_cube(1)};
  auto info = write_environment_map_exr(dir / "hot.exr", chain, {});
  ASSERT_TRUE(info.ok()) << info.error().to_string();
  EXPECT_EQ(info->saturated_values, 1u);
  auto back = read_environment_map_exr(dir / "hot.exr");
  ASSERT_TRUE(back.ok());
  float peak = 0.0f;
  for (const float v : (*back)[0].image.pixels) peak = std::max(peak, v);
  EXPECT_EQ(peak, 65504.0f);
}

TEST(EnvMap, BadChainsAndFilesAreErrors) {
  ::probekit::testing::ScratchDir dir("probekit-envmap");
  const std::vector<io::EnvironmentImage> short_chain = {pattern_cube(4)};
  auto e = write_environment_map_exr(dir / "x.exr", short_chain, {});
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().file, (dir / "x.exr").string());
  EXPECT_FALSE(std::filesystem::exists(dir / "x.exr"));
  // A plain (not mip-mapped, not cube) EXR is not an environment map.
  ASSERT_TRUE(io::write_exr(dir / "plain.exr", io::ImageRgb(4, 24)).ok());
  auto r = read_environment_map_exr(dir / "plain.exr");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, (dir / "plain.exr").string());
  EXPECT_FALSE(read_environment_map_exr(dir / "missing.exr").ok());
  EnvMapSettings bad;
  bad.face_size = 24;
  EXPECT_FALSE(validate_env_map_settings(bad).ok());
}

// A world of two volumes baked from two descriptions, the second asking for a map.
struct PipelineCase {
  std::vector<scene::VolumeDescription> volumes;
  ProbeWorld world;
};
PipelineCase pipeline_case() {
  PipelineCase c;
  c.volumes.push_back(testing::single_probe_volume({0.0f, 0.0f, 0.0f}, "plain"));
  c.volumes.push_back(testing::single_probe_volume({0.3f, 0.2f, 0.1f}, "mirror"));
  c.volumes[1].environment_map = true;
  c.volumes[1].environment_capture_point = {0.3f, 0.25f, 0.1f};
  for (const auto& d : c.volumes) c.world.volumes.push_back(scene::to_probe_volume(d));
  return c;
}

TEST(EnvMap, PipelineWritesMapsAndReferences) {
  ::probekit::testing::ScratchDir dir("probekit-envmap");
  const auto s = furnace_scene(0.5f, 1.0f);
  const auto t = traced(s, Sky::uniform({3, 3, 3}), 1);
  PipelineCase c = pipeline_case();
  EnvMapBakeSettings settings;
  settings.map.face_size = 4;
  settings.map.samples_per_texel = 1;
  settings.map.prefilter.samples = 8;
  settings.global = GlobalEnvMapSource::sky;
  const auto world_file = dir / "level.probes";
  auto report = capture_environment_maps(t->paths(), c.volumes, c.world, world_file, settings);
  ASSERT_TRUE(report.ok()) << report.error().to_string();
  ASSERT_EQ(report->maps.size(), 2u);
  ASSERT_EQ(c.world.environment_maps.size(), 2u);
  EXPECT_EQ(c.world.environment_maps[0].path, "level.env0.exr");
  EXPECT_EQ(c.world.environment_maps[0].capture_position, (Vec3{0.3f, 0.25f, 0.1f}));
  EXPECT_EQ(c.world.environment_maps[1].path, "level.env1.exr");
  EXPECT_EQ(c.world.volumes[0].environment_map, kNoEnvironmentMap);
  EXPECT_EQ(c.world.volumes[1].environment_map, 0);
  EXPECT_EQ(c.world.settings.global_environment_map, 1);
  EXPECT_EQ(report->maps[0].volume, 1);
  EXPECT_EQ(report->maps[1].volume, -1);
  EXPECT_GT(report->rays.total(), 0u);
  EXPECT_EQ(report->maps[1].rays.total(), 0u);  // the sky map traces nothing

  // The volume's map shows the furnace (1.5), the global one the sky (3).
  auto inside = read_environment_map_exr(dir / "level.env0.exr");
  auto global = read_environment_map_exr(dir / "level.env1.exr");
  ASSERT_TRUE(inside.ok() && global.ok());
  EXPECT_NEAR(mean_of((*inside)[0], 1), 1.5, 0.1);
  EXPECT_NEAR(mean_of((*global)[0], 1), 3.0, 1e-3);

  // The world file carries the references.
  ASSERT_TRUE(validate_world(c.world).ok());
  ASSERT_TRUE(write_probes_file(world_file, c.world).ok());
  auto read = read_probes_file(world_file);
  ASSERT_TRUE(read.ok()) << read.error().to_string();
  EXPECT_EQ(read->environment_maps, c.world.environment_maps);
  EXPECT_EQ(read->settings.global_environment_map, 1);
}

TEST(EnvMap, PipelineIsDeterministic) {
  ::probekit::testing::ScratchDir dir("probekit-envmap");
  const auto s = furnace_scene(0.5f, 1.0f);
  const auto t = traced(s, {}, 2);
  EnvMapBakeSettings settings;
  settings.map.face_size = 4;
  settings.map.samples_per_texel = 2;
  settings.global = GlobalEnvMapSource::point;
  settings.global_point = {0.5f, 0.5f, 0.5f};
  settings.seed = 9;
  std::vector<std::uint8_t> first;
  for (int run = 0; run < 2; ++run) {
    PipelineCase c = pipeline_case();
    const auto world_file = dir / ("run" + std::to_string(run) + ".probes");
    auto report = capture_environment_maps(t->paths(), c.volumes, c.world, world_file, settings);
    ASSERT_TRUE(report.ok()) << report.error().to_string();
    const auto bytes = ::probekit::testing::read_file_bytes(dir / ("run" + std::to_string(run) + ".env1.exr"));
    ASSERT_FALSE(bytes.empty());
    if (run == 0)
      first.assign(bytes.begin(), bytes.end());
    else
      EXPECT_EQ(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), first);
  }
}

TEST(EnvMap, PipelineFailuresLeaveTheWorldUnchanged) {
  ::probekit::testing::ScratchDir dir("probekit-envmap");
  const auto s = furnace_scene(0.5f, 1.0f);
  const auto t = traced(s);
  EnvMapBakeSettings settings;
  settings.map.face_size = 4;
  settings.map.samples_per_texel = 1;

  PipelineCase c = pipeline_case();
  const ProbeWorld before = c.world;
  std::atomic<bool> cancel{true};
  auto cancelled = capture_environment_maps(t->paths(), c.volumes, c.world, dir / "w.probes", settings, &cancel);
  ASSERT_FALSE(cancelled.ok());
  EXPECT_EQ(cancelled.error().kind, ErrorKind::cancelled);
  EXPECT_TRUE(c.world.environment_maps.empty());
  EXPECT_EQ(c.world.volumes[1].environment_map, kNoEnvironmentMap);

  // Descriptions that do not match the world's volumes.
  auto mismatch =
      capture_environment_maps(t->paths(), std::span(c.volumes).first(1), c.world, dir / "w.probes", settings);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_EQ(mismatch.error().file, (dir / "w.probes").string());

  // A folder that does not exist: the write fails, the world keeps no reference.
  auto unwritable =
      capture_environment_maps(t->paths(), c.volumes, c.world, dir / "no" / "such" / "w.probes", settings);
  ASSERT_FALSE(unwritable.ok());
  EXPECT_TRUE(c.world.environment_maps.empty());
  EXPECT_EQ(c.world.settings.global_environment_map, before.settings.global_environment_map);

  EnvMapSettings bad = settings.map;
  bad.face_size = 3;
  settings.map = bad;
  EXPECT_FALSE(capture_environment_maps(t->paths(), c.volumes, c.world, dir / "w.probes", settings).ok());
}

}  // namespace
}  // namespace probekit::bake
