// shaders/probe_lookup.glsl against the C++ it mirrors: gpu_reference_sample (world/gpu_pack.h,
// the shader's math with the texture unit modelled) and the CPU lookup (world/lookup.h). A
// compute shader runs pk_probe_world_sh, the function the scene's fragment shader calls, at
// random points of random worlds (rotated overlapping volumes of three priorities, invalid
// probes, constant overrides, points inside, in fade bands and outside) and writes the 27
// coefficients to a storage buffer.
//
// Tolerances, stated against the largest coefficient (at least 1):
//  - against gpu_reference_sample: 2e-4, with exact filter weights or with the 8-bit weights
//    most GPUs use (GL leaves the precision to the implementation; llvmpipe 22.3.6 filters
//    float textures with exact weights and agrees to 5.5e-6).
//  - against the CPU lookup: 2e-4 with RGBA32F, 4e-3 with RGBA16F (half-precision texels,
//    2^-11 relative per value; llvmpipe measures 4.1e-4), and 0.05 where the texture unit uses
//    8-bit weights (a sample moves by up to 1/512 of a cell).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include "blocks.h"
#include "gl/gl_test_util.h"
#include "probekit/render/probe_lighting.h"
#include "probekit/render/shader.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/lights.h"
#include "probekit/runtime/world/lookup.h"
#include "probekit/runtime/world/visibility.h"

namespace probekit::render {
namespace {

const char* kTwinShader = R"(#version 450 core
layout(local_size_x = 64) in;
#include "blocks.h"
#include "probe_lookup.glsl"
// Bindings 5 to 7 stay clear of the storage buffers blocks.h assigns.
layout(std430, binding = 5) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 6) writeonly buffer Results { vec4 results[]; };
layout(std430, binding = 7) readonly buffer Ranges { uvec2 ranges[]; };
uniform uint point_count;
uniform bool use_ranges;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= point_count) return;
  vec4 sh[7];
  uvec2 range = use_ranges ? ranges[i] : uvec2(0u, probe_atlas.counts.x);
  pk_probe_world_sh(points[i].xyz, range.x, range.y, sh);
  for (int k = 0; k < 7; ++k) results[7u * i + uint(k)] = sh[k];
}
)";

// A small deterministic generator (splitmix64).
struct Rng {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float uniform(float a, float b) { return a + (b - a) * static_cast<float>(next() >> 40) * 0x1p-24f; }
  Vec3 vec(float a, float b) { return {uniform(a, b), uniform(a, b), uniform(a, b)}; }
  Quat rotation() {
    for (;;) {
      const Quat q{uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};
      const float n = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
      if (n > 0.01f && n <= 1.0f) return normalize(q);
    }
  }
  RadianceSh probe() {
    RadianceSh sh = sh_hemisphere_light({0, 1, 0}, vec(0.2f, 1.0f), vec(0.0f, 0.3f));
    sh += sh_directional_light(normalize(vec(-1, 1)), vec(0, 2));
    return sh;
  }
};

ProbeWorld random_world(std::uint64_t seed, int volumes) {
  Rng rng{seed};
  ProbeWorld w;
  w.global_probe = rng.probe();
  w.settings.validity_fade = 0.2f;
  for (int k = 0; k < volumes; ++k) {
    const Vec3 h = rng.vec(1, 4);
    const auto n = [&] { return 1 + static_cast<std::uint32_t>(rng.next() % 6); };
    ProbeVolume v =
        make_probe_volume({rng.vec(-6, 6), rng.rotation(), h}, {n(), n(), n()}, h * rng.uniform(0.2f, 0.8f));
    for (auto& p : v.probes) p = rng.probe();
    for (auto& b : v.validity) b = rng.next() % 5 == 0 ? 0 : 1;
    v.priority = static_cast<std::int32_t>(rng.next() % 3);
    if (k % 3 == 0) v.overrides.ambient.push_back({rng.vec(0, 0.3f)});
    if (k % 4 == 0) v.overrides.directional.push_back({normalize(rng.vec(-1, 1)), rng.vec(0, 2)});
    w.volumes.push_back(std::move(v));
  }
  return w;
}

// Occluder planes on every other volume: random walls through its cells (world/visibility.h).
void add_walls(ProbeWorld& w, std::uint64_t seed) {
  Rng rng{seed};
  for (std::size_t v = 0; v < w.volumes.size(); v += 2) {
    ProbeVolume& vol = w.volumes[v];
    const float diagonal = cell_diagonal(vol);
    vol.visibility.resize(vol.probe_count() * kOctantsPerProbe);
    for (std::uint32_t& word : vol.visibility) {
      word = rng.next() % 2 == 0
                 ? kClearOctant
                 : encode_occluder_plane({normalize(rng.vec(-1, 1)), rng.uniform(0.0f, 0.7f) * diagonal}, diagonal);
    }
  }
}

// Per point, the volumes of a list (first entry, count) in `lists`; empty: every volume.
struct VolumeLists {
  std::vector<std::uint32_t> entries;
  std::vector<std::uint32_t> ranges;  // first, count per point
};

// Runs the shader at `points`; returns 28 floats a point (27 coefficients, then 0).
std::vector<float> run_twin(const GpuProbeWorld& world, const std::vector<Vec3>& points,
                            const VolumeLists& lists = {}) {
  ShaderSources sources = ShaderSources::embedded();
  sources.add("probe_twin.comp", kTwinShader);
  const ShaderFile files[] = {{ShaderStage::compute, "probe_twin.comp"}};
  Result<ShaderProgram> program = build_program(files, sources);
  EXPECT_TRUE(program.ok()) << program.error().to_string();
  if (!program) return {};
  std::vector<float> xyzw;
  for (const Vec3& p : points) xyzw.insert(xyzw.end(), {p.x, p.y, p.z, 1.0f});
  GlObject in = create_buffer(), out = create_buffer();
  glNamedBufferStorage(in.get(), static_cast<GLsizeiptr>(xyzw.size() * 4), xyzw.data(), 0);
  glNamedBufferStorage(out.get(), static_cast<GLsizeiptr>(points.size() * 28 * 4), nullptr, GL_MAP_READ_BIT);
  glUseProgram(program->id());
  world.bind();
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, in.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, out.get());
  glUniform1ui(glGetUniformLocation(program->id(), "point_count"), static_cast<GLuint>(points.size()));
  const bool use_ranges = !lists.ranges.empty();
  glUniform1i(glGetUniformLocation(program->id(), "use_ranges"), use_ranges ? 1 : 0);
  GlObject entries = create_buffer(), ranges = create_buffer();
  if (use_ranges) {
    const std::vector<std::uint32_t> e = lists.entries.empty() ? std::vector<std::uint32_t>{0} : lists.entries;
    glNamedBufferStorage(entries.get(), static_cast<GLsizeiptr>(e.size() * 4), e.data(), 0);
    glNamedBufferStorage(ranges.get(), static_cast<GLsizeiptr>(lists.ranges.size() * 4), lists.ranges.data(), 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, PK_STORAGE_VOLUME_LIST, entries.get());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, ranges.get());
  }
  glDispatchCompute(static_cast<GLuint>((points.size() + 63) / 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<float> result(points.size() * 28);
  glGetNamedBufferSubData(out.get(), 0, static_cast<GLsizeiptr>(result.size() * 4), result.data());
  return result;
}

struct Comparison {
  float worst_relative = 0.0f;
  int inside = 0;  // points inside at least one volume
};

template <typename Expected>
Comparison compare(const std::vector<float>& gpu, const std::vector<Vec3>& points, Expected expected) {
  Comparison c;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::array<float, 27> e = expected(points[i]);
    float scale = 1.0f, diff = 0.0f;
    for (std::size_t k = 0; k < 27; ++k) {
      scale = std::max(scale, std::fabs(e[k]));
      diff = std::max(diff, std::fabs(e[k] - gpu[28 * i + k]));
    }
    c.worst_relative = std::max(c.worst_relative, diff / scale);
  }
  return c;
}

std::vector<Vec3> random_points(std::uint64_t seed, int n) {
  Rng rng{seed};
  std::vector<Vec3> p;
  for (int k = 0; k < n; ++k) p.push_back(rng.vec(-9, 9));
  return p;
}

TEST(ProbeLookupTwin, MatchesTheShaderReferenceAndTheCpuLookup) {
  PROBEKIT_REQUIRE_GL();
  for (const bool walls : {false, true}) {
    ProbeWorld world = random_world(3, 12);
    if (walls) add_walls(world, 9);
    ASSERT_TRUE(validate_world(world).ok());
    const WorldLookup lookup(world);
    const std::vector<Vec3> points = random_points(4, 3000);
    int inside = 0;
    for (const Vec3& p : points) inside += lookup.explain(p).volumes.empty() ? 0 : 1;
    EXPECT_GT(inside, 400);  // the test exercises volumes, not only the global probe

    for (const GpuTexelFormat format : {GpuTexelFormat::rgba32f, GpuTexelFormat::rgba16f}) {
      GpuPackSettings settings;
      settings.format = format;
      const Result<GpuVolumeAtlas> atlas = pack_volumes_for_gpu(world, settings);
      ASSERT_TRUE(atlas.ok()) << atlas.error().to_string();
      const Result<GpuProbeWorld> gpu_world = GpuProbeWorld::upload(*atlas);
      ASSERT_TRUE(gpu_world.ok()) << gpu_world.error().to_string();
      EXPECT_EQ(gpu_world->volume_count(), world.volumes.size());
      const std::vector<float> gpu = run_twin(*gpu_world, points);
      ASSERT_EQ(gpu.size(), points.size() * 28);

      const Comparison vs_reference =
          compare(gpu, points, [&](const Vec3& p) { return gpu_reference_sample(*atlas, p); });
      const Comparison vs_reference8 =
          compare(gpu, points, [&](const Vec3& p) { return gpu_reference_sample(*atlas, p, GpuFilterModel{8}); });
      const Comparison vs_cpu =
          compare(gpu, points, [&](const Vec3& p) { return gpu_coefficients(convolve_cosine(lookup.sample(p).sh)); });
      std::printf("%s%s: GLSL vs reference %.3g (8-bit weights model %.3g), vs CPU lookup %.3g\n",
                  format == GpuTexelFormat::rgba32f ? "rgba32f" : "rgba16f", walls ? " with visibility" : "",
                  static_cast<double>(vs_reference.worst_relative), static_cast<double>(vs_reference8.worst_relative),
                  static_cast<double>(vs_cpu.worst_relative));
      const bool exact_weights = vs_reference.worst_relative < 2e-4f;
      EXPECT_TRUE(exact_weights || vs_reference8.worst_relative < 2e-4f) << "matches neither filter model";
      // 8-bit weights move a sample by up to 1/512 of a cell (gpu_pack_test bounds that by 0.05).
      const float cpu_tolerance = !exact_weights ? 0.05f : format == GpuTexelFormat::rgba32f ? 2e-4f : 4e-3f;
      EXPECT_LT(vs_cpu.worst_relative, cpu_tolerance);
    }
  }
}

// The lists a renderer builds per draw (the volumes touching a box around the points) give the
// same bits as walking every volume: a volume whose box misses the points cannot reach them.
TEST(ProbeLookupTwin, VolumeListsOfNearbyVolumesGiveTheSameBits) {
  PROBEKIT_REQUIRE_GL();
  const ProbeWorld world = random_world(5, 16);
  const Result<GpuVolumeAtlas> atlas = pack_volumes_for_gpu(world);
  ASSERT_TRUE(atlas.ok());
  const Result<GpuProbeWorld> gpu_world = GpuProbeWorld::upload(*atlas);
  ASSERT_TRUE(gpu_world.ok());
  const std::vector<Vec3> points = random_points(6, 2000);
  VolumeLists lists;
  std::size_t total = 0;
  for (const Vec3& p : points) {
    // The 3 m grid cell around the point, as a draw's bounds.
    const Vec3 lo{std::floor(p.x / 3) * 3, std::floor(p.y / 3) * 3, std::floor(p.z / 3) * 3};
    const auto first = static_cast<std::uint32_t>(lists.entries.size());
    gpu_world->volumes_touching({lo, lo + Vec3{3, 3, 3}}, lists.entries);
    const auto count = static_cast<std::uint32_t>(lists.entries.size()) - first;
    lists.ranges.insert(lists.ranges.end(), {first, count});
    total += count;
  }
  EXPECT_LT(total, points.size() * world.volumes.size() / 2);  // the lists are short
  const std::vector<float> all = run_twin(*gpu_world, points);
  const std::vector<float> listed = run_twin(*gpu_world, points, lists);
  ASSERT_EQ(all.size(), listed.size());
  for (std::size_t k = 0; k < all.size(); ++k) ASSERT_EQ(all[k], listed[k]) << "value " << k;
}

TEST(ProbeLookupTwin, AWorldWithoutVolumesGivesTheGlobalProbe) {
  PROBEKIT_REQUIRE_GL();
  ProbeWorld world;
  world.global_probe = Rng{9}.probe();
  const Result<GpuVolumeAtlas> atlas = pack_volumes_for_gpu(world);
  ASSERT_TRUE(atlas.ok());
  const Result<GpuProbeWorld> gpu_world = GpuProbeWorld::upload(*atlas);
  ASSERT_TRUE(gpu_world.ok());
  const std::vector<Vec3> points = {{0, 0, 0}, {100, -3, 7}};
  const std::vector<float> gpu = run_twin(*gpu_world, points);
  ASSERT_EQ(gpu.size(), 56u);
  const std::array<float, 27> expected = gpu_coefficients(convolve_cosine(world.global_probe));
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t k = 0; k < 27; ++k) EXPECT_FLOAT_EQ(gpu[28 * i + k], expected[k]) << i << " " << k;
  }
}

// The twin would pass trivially if the volumes never mattered: moving one volume's probes must
// change the shader's answer where that volume is.
TEST(ProbeLookupTwin, TheShaderReadsTheAtlas) {
  PROBEKIT_REQUIRE_GL();
  ProbeWorld world = random_world(11, 1);
  world.volumes[0].overrides = {};
  std::fill(world.volumes[0].validity.begin(), world.volumes[0].validity.end(), std::uint8_t{1});
  const Vec3 centre = world.volumes[0].box.centre;
  auto value_at_centre = [&](const ProbeWorld& w) {
    const Result<GpuVolumeAtlas> atlas = pack_volumes_for_gpu(w);
    EXPECT_TRUE(atlas.ok());
    const Result<GpuProbeWorld> gpu_world = GpuProbeWorld::upload(*atlas);
    EXPECT_TRUE(gpu_world.ok());
    return run_twin(*gpu_world, {centre})[0];
  };
  const float before = value_at_centre(world);
  for (auto& p : world.volumes[0].probes) p *= 2.0f;
  const float after = value_at_centre(world);
  EXPECT_NEAR(after, 2.0f * before, 4e-3f * std::fabs(after)) << before << " " << after;
}

}  // namespace
}  // namespace probekit::render
