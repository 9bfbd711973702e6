// GPU packing: texel placement and packing, blocks that never touch, and the shader reference
// against the CPU lookup (exact with RGBA32F, within half precision with RGBA16F).
#include "probekit/runtime/world/gpu_pack.h"

#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/world/lookup.h"
#include "probekit/runtime/world/visibility.h"
#include "world/world_test_util.h"

namespace probekit {
namespace {

using test::Rng;

ProbeWorld gpu_world(std::uint64_t seed, int volumes) {
  Rng rng(seed);
  ProbeWorld w;
  w.global_probe = test::plausible_probe(rng);
  w.settings.validity_fade = 0.2f;
  for (int k = 0; k < volumes; ++k) {
    const Vec3 h = rng.vec(1, 4);
    ProbeVolume v = make_probe_volume(
        {rng.vec(-6, 6), rng.rotation(), h},
        {1 + static_cast<std::uint32_t>(rng.next() % 6), 1 + static_cast<std::uint32_t>(rng.next() % 6),
         1 + static_cast<std::uint32_t>(rng.next() % 6)},
        h * rng.uniform(0.2f, 0.8f));
    for (auto& p : v.probes) p = test::plausible_probe(rng);
    for (auto& b : v.validity) b = rng.next() % 5 == 0 ? 0 : 1;
    v.priority = static_cast<std::int32_t>(rng.next() % 3);
    if (k % 3 == 0) v.overrides.ambient.push_back({rng.vec(0, 0.3f)});
    if (k % 4 == 0) v.overrides.directional.push_back({normalize(rng.vec(-1, 1)), rng.vec(0, 2)});
    w.volumes.push_back(std::move(v));
  }
  EXPECT_TRUE(validate_world(w).ok());
  return w;
}

TEST(GpuPack, TexelsHoldPremultipliedCoefficientsWhereTheLayoutSays) {
  const ProbeWorld w = gpu_world(1, 5);
  GpuPackSettings s;
  s.format = GpuTexelFormat::rgba32f;
  const auto atlas = pack_volumes_for_gpu(w, s);
  ASSERT_TRUE(atlas.ok()) << atlas.error().to_string();
  EXPECT_EQ(atlas->size[2], 7 * atlas->slab_depth);
  EXPECT_EQ(atlas->texels.size(), std::size_t{atlas->size[0]} * atlas->size[1] * atlas->size[2] * 16);
  for (std::uint32_t v = 0; v < w.volumes.size(); ++v) {
    const ProbeVolume& vol = w.volumes[v];
    const auto b = atlas->blocks[v];
    for (std::uint32_t k = 0; k < vol.density.z; ++k) {
      for (std::uint32_t j = 0; j < vol.density.y; ++j) {
        for (std::uint32_t i = 0; i < vol.density.x; ++i) {
          const std::size_t p = vol.probe_index(i, j, k);
          const float valid = vol.is_valid(p) ? 1.0f : 0.0f;
          const auto f = gpu_coefficients(convolve_cosine(vol.probes[p]));
          for (std::uint32_t t = 0; t < 7; ++t) {
            for (int c = 0; c < 4; ++c) {
              const std::size_t idx = 4 * t + static_cast<std::size_t>(c);
              const float expect = idx < 27 ? f[idx] * valid : valid;
              ASSERT_EQ(atlas->texel(b[0] + i, b[1] + j, b[2] + k + t * atlas->slab_depth, c), expect);
            }
          }
        }
      }
    }
    // Constants: the probe (0,0,0) texel centre and the grid scale.
    EXPECT_EQ(atlas->volumes[v].atlas_origin[0], static_cast<float>(b[0]) + 0.5f);
    EXPECT_EQ(atlas->volumes[v].grid_scale[1], 0.5f * static_cast<float>(vol.density.y - 1));
    EXPECT_EQ(atlas->volumes[v].info[0], vol.priority);
  }
}

TEST(GpuPack, BlocksNeverTouch) {
  const ProbeWorld w = gpu_world(2, 40);
  const auto atlas = pack_volumes_for_gpu(w);
  ASSERT_TRUE(atlas.ok());
  // Every texel belongs to at most one block grown by the one-texel gap on each side... checked
  // as: no two blocks grown by one texel overlap with the other block itself.
  for (std::size_t a = 0; a < w.volumes.size(); ++a) {
    for (std::size_t b = 0; b < w.volumes.size(); ++b) {
      if (a == b) continue;
      bool apart = false;
      for (int ax = 0; ax < 3; ++ax) {
        const auto axu = static_cast<std::size_t>(ax);
        const std::int64_t a0 = atlas->blocks[a][axu] - 1, a1 = atlas->blocks[a][axu] + w.volumes[a].density[ax] + 1;
        const std::int64_t b0 = atlas->blocks[b][axu], b1 = atlas->blocks[b][axu] + w.volumes[b].density[ax];
        apart = apart || a1 <= b0 || b1 <= a0;
      }
      ASSERT_TRUE(apart) << a << " and " << b;
    }
    for (int ax = 0; ax < 3; ++ax) {
      const auto axu = static_cast<std::size_t>(ax);
      EXPECT_GE(atlas->blocks[a][axu], 1u);
      const std::uint32_t limit = ax == 2 ? atlas->slab_depth : atlas->size[axu];
      EXPECT_LT(atlas->blocks[a][axu] + w.volumes[a].density[ax], limit + (ax == 2 ? 0u : 1u));
    }
  }
}

float max_diff(const std::array<float, 27>& a, const std::array<float, 27>& b) {
  float m = 0;
  for (std::size_t k = 0; k < 27; ++k) m = std::max(m, std::fabs(a[k] - b[k]));
  return m;
}

TEST(GpuPack, ShaderReferenceReproducesTheCpuLookup) {
  const ProbeWorld w = gpu_world(3, 12);
  const WorldLookup lk(w);
  for (const GpuTexelFormat format : {GpuTexelFormat::rgba32f, GpuTexelFormat::rgba16f}) {
    GpuPackSettings s;
    s.format = format;
    const auto atlas = pack_volumes_for_gpu(w, s);
    ASSERT_TRUE(atlas.ok());
    Rng rng(4);
    float worst = 0, worst8 = 0;
    int inside = 0;
    for (int k = 0; k < 3000; ++k) {
      const Vec3 p = rng.vec(-9, 9);
      const auto cpu = gpu_coefficients(convolve_cosine(lk.sample(p).sh));
      const auto gpu = gpu_reference_sample(*atlas, p);
      const float scale = std::max(1.0f, *std::max_element(cpu.begin(), cpu.end()));
      worst = std::max(worst, max_diff(cpu, gpu) / scale);
      worst8 = std::max(worst8, max_diff(cpu, gpu_reference_sample(*atlas, p, GpuFilterModel{8})) / scale);
      inside += lk.explain(p).volumes.empty() ? 0 : 1;
    }
    EXPECT_GT(inside, 400);
    if (format == GpuTexelFormat::rgba32f) {
      EXPECT_LT(worst, 2e-5f);
    } else {
      EXPECT_LT(worst, 3e-3f);  // half texels: 2^-11 relative per value
    }
    // 8-bit filter weights move a sample by up to 1/512 of a cell: a small, bounded change.
    EXPECT_LT(worst8, 0.05f);
    EXPECT_GT(worst8, worst);  // the model is not a no-op
  }
}

// gpu_world() with occluder planes on every other volume: random walls through the cells.
ProbeWorld gpu_world_with_walls(std::uint64_t seed, int volumes) {
  ProbeWorld w = gpu_world(seed, volumes);
  Rng rng(seed + 100);
  for (std::size_t v = 0; v < w.volumes.size(); v += 2) test::add_random_walls(w.volumes[v], rng, 2, 0.0f, 0.7f);
  EXPECT_TRUE(validate_world(w).ok());
  return w;
}

TEST(GpuPack, ShaderReferenceReproducesTheCpuLookupWithVisibility) {
  const ProbeWorld w = gpu_world_with_walls(5, 12);
  const ProbeWorld open = gpu_world(5, 12);
  const WorldLookup lk(w), open_lk(open);
  for (const GpuTexelFormat format : {GpuTexelFormat::rgba32f, GpuTexelFormat::rgba16f}) {
    GpuPackSettings s;
    s.format = format;
    const auto atlas = pack_volumes_for_gpu(w, s);
    ASSERT_TRUE(atlas.ok());
    ASSERT_EQ(atlas->visibility.size(), std::size_t{atlas->size[0]} * atlas->size[1] * atlas->slab_depth * 8);
    // Word o of probe (i, j, k) at (block + (i, j, k + o D)).
    const ProbeVolume& v0 = w.volumes[0];
    const auto& b = atlas->blocks[0];
    const std::size_t p = v0.probe_index(v0.density.x - 1, 0, v0.density.z - 1);
    const std::size_t z = b[2] + v0.density.z - 1 + 5 * atlas->slab_depth;
    EXPECT_EQ(atlas->visibility[(z * atlas->size[1] + b[1]) * atlas->size[0] + b[0] + v0.density.x - 1],
              v0.visibility[p * kOctantsPerProbe + 5]);
    Rng rng(6);
    float worst = 0;
    int changed = 0;
    for (int k = 0; k < 3000; ++k) {
      const Vec3 q = rng.vec(-9, 9);
      const auto cpu = gpu_coefficients(convolve_cosine(lk.sample(q).sh));
      const auto gpu = gpu_reference_sample(*atlas, q);
      const float scale = std::max(1.0f, *std::max_element(cpu.begin(), cpu.end()));
      worst = std::max(worst, max_diff(cpu, gpu) / scale);
      changed += max_diff(cpu, gpu_coefficients(convolve_cosine(open_lk.sample(q).sh))) > 1e-3f * scale ? 1 : 0;
    }
    EXPECT_GT(changed, 40);  // the walls hide corners at many of the points inside volumes
    EXPECT_LT(worst, format == GpuTexelFormat::rgba32f ? 5e-5f : 3e-3f);  // sums in another order
  }
}

TEST(GpuPack, TheVisibilityTexturesEightSlabsMustFitTheDepthLimit) {
  const ProbeWorld open = gpu_world(7, 1);
  const ProbeWorld walled = gpu_world_with_walls(7, 1);
  const auto big = pack_volumes_for_gpu(open);
  ASSERT_TRUE(big.ok());
  GpuPackSettings s;
  s.max_texture_size = big->slab_depth * 8 - 1;  // holds 7 slabs, not 8
  if (s.max_texture_size < std::max(big->size[0], big->size[1])) GTEST_SKIP() << "the block is wider than deep";
  EXPECT_TRUE(pack_volumes_for_gpu(open, s).ok());
  const auto refused = pack_volumes_for_gpu(walled, s);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().kind, ErrorKind::limit);
  EXPECT_NE(refused.error().message.find("8 slabs"), std::string::npos) << refused.error().message;
}

TEST(GpuPack, RadianceContentAndEmptyWorld) {
  const ProbeWorld w = gpu_world(5, 3);
  GpuPackSettings s;
  s.format = GpuTexelFormat::rgba32f;
  s.content = GpuShContent::radiance;
  const auto atlas = pack_volumes_for_gpu(w, s);
  ASSERT_TRUE(atlas.ok());
  const WorldLookup lk(w);
  Rng rng(6);
  for (int k = 0; k < 500; ++k) {
    const Vec3 p = rng.vec(-8, 8);
    EXPECT_LT(max_diff(gpu_coefficients(lk.sample(p).sh), gpu_reference_sample(*atlas, p)), 3e-5f);
  }
  ProbeWorld empty;
  empty.global_probe = test::ambient_probe(1);
  const auto e = pack_volumes_for_gpu(empty);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(gpu_reference_sample(*e, {1, 2, 3})[0], convolve_cosine(empty.global_probe).at(0, 0));
}

TEST(GpuPack, RefusesWhatDoesNotFit) {
  ProbeWorld w;
  w.volumes.push_back(make_probe_volume({{0, 0, 0}, Quat{}, {100, 1, 1}}, {300, 2, 2}, {1, 1, 1}));
  GpuPackSettings s;
  s.max_texture_size = 256;
  const auto r = pack_volumes_for_gpu(w, s);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().element, "volumes[0]");
  EXPECT_EQ(r.error().kind, ErrorKind::limit);
  // Depth: 7 slabs of (40 + 2) exceed 256.
  ProbeWorld d;
  d.volumes.push_back(make_probe_volume({{0, 0, 0}, Quat{}, {1, 1, 10}}, {2, 2, 40}, {1, 1, 1}));
  const auto r2 = pack_volumes_for_gpu(d, s);
  ASSERT_FALSE(r2.ok());
  EXPECT_EQ(r2.error().element, "atlas");
  EXPECT_EQ(r2.error().kind, ErrorKind::limit);
}

}  // namespace
}  // namespace probekit
