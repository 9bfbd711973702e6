// Continuity of the world lookup: moving a point across any volume face, fade boundary, probe
// slice (where validity changes) or overlap never makes the lighting jump.
//
// Method: along a line, every parameter where the line crosses one of those planes of any
// volume is found analytically; around each crossing the line is sampled in 1 micrometre steps
// and the largest change between neighbouring samples is compared with the signal (the largest
// coefficient seen on the line). A smooth function changes by slope * 1e-6 per step (well under
// 1e-4 of the signal for the slopes of these worlds); a jump changes by a sizeable fraction of
// the signal in one step. A control with a hard edge checks that the detector sees jumps.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/world/lookup.h"
#include "world/world_test_util.h"

namespace probekit {
namespace {

using test::constant_probe;
using test::max_abs;
using test::max_abs_diff;
using test::Rng;

constexpr float kStep = 1.0e-6f;
constexpr int kHalfWindow = 400;  // samples each side of a crossing

// Parameters s where a + s d crosses a face, inner-box face or probe slice of any volume.
std::vector<float> crossings(const ProbeWorld& w, const Vec3& a, const Vec3& d, float s_max) {
  std::vector<float> out;
  for (const ProbeVolume& v : w.volumes) {
    const Vec3 la = world_to_local(v.box, a);
    const Vec3 ld = transpose(to_mat3(v.box.rotation)) * d;
    for (int ax = 0; ax < 3; ++ax) {
      if (std::fabs(ld[ax]) < 1e-6f) continue;
      const float h = v.box.half_extents[ax], f = v.fade_distance[ax];
      std::vector<float> planes = {-h, h, -(h - f), h - f};
      const std::uint32_t n = v.density[ax];
      for (std::uint32_t i = 0; n > 1 && i < n; ++i)
        planes.push_back(-h + 2 * h * static_cast<float>(i) / static_cast<float>(n - 1));
      for (const float c : planes) {
        const float s = (c - la[ax]) / ld[ax];
        if (s > 0 && s < s_max) out.push_back(s);
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

struct LineResult {
  float max_jump = 0;      // largest SH change between neighbouring samples
  float max_env_jump = 0;  // the same for environment-map weights
  float signal = 0;
  int crossings = 0;
};

float env_jump(const EnvBlend& x, const EnvBlend& y) {
  float m = 0;
  for (std::int32_t map = -1; map < 8; ++map) m = std::max(m, std::fabs(x.weight_of(map) - y.weight_of(map)));
  return m;
}

LineResult walk(const ProbeWorld& w, const WorldLookup& lk, const Vec3& a, const Vec3& dir, float s_max) {
  const Vec3 d = normalize(dir);
  LineResult r;
  for (float s = 0; s < s_max; s += 0.01f) r.signal = std::max(r.signal, max_abs(lk.sample(a + d * s).sh));
  for (const float c : crossings(w, a, d, s_max)) {
    ++r.crossings;
    LightingSample prev = lk.sample(a + d * (c - kStep * kHalfWindow));
    for (int k = -kHalfWindow + 1; k <= kHalfWindow; ++k) {
      const LightingSample cur = lk.sample(a + d * (c + kStep * static_cast<float>(k)));
      r.max_jump = std::max(r.max_jump, max_abs_diff(cur.sh, prev.sh));
      r.max_env_jump = std::max(r.max_env_jump, env_jump(cur.environment, prev.environment));
      prev = cur;
    }
  }
  return r;
}

void expect_continuous(const ProbeWorld& w, const Vec3& a, const Vec3& dir, float s_max, const char* what) {
  const WorldLookup lk(w);
  const LineResult r = walk(w, lk, a, dir, s_max);
  ASSERT_GT(r.crossings, 0) << what;
  ASSERT_GT(r.signal, 0.1f) << what;
  EXPECT_LT(r.max_jump, 1e-4f * r.signal) << what << ": jump " << r.max_jump << " of " << r.signal;
  EXPECT_LT(r.max_env_jump, 1e-4f) << what;
}

ProbeVolume volume(const OrientedBox& box, ProbeGridDims dims, const Vec3& fade, Rng& rng) {
  ProbeVolume v = make_probe_volume(box, dims, fade);
  for (auto& p : v.probes) p = test::random_probe(rng, 0.2f, 1.2f);
  return v;
}

TEST(WorldContinuity, DetectorSeesAHardEdge) {
  // Control: a fade of 10 micrometres is (nearly) a hard edge; the same walk must report a jump.
  Rng rng(1);
  ProbeWorld w;
  w.global_probe = constant_probe(0.1f);
  w.volumes.push_back(volume(test::axis_box({0, 0, 0}, {2, 2, 2}), {3, 3, 3}, {1e-5f, 1e-5f, 1e-5f}, rng));
  const WorldLookup lk(w);
  const LineResult r = walk(w, lk, {-3, 0.1f, 0.2f}, {1, 0, 0}, 6);
  EXPECT_GT(r.max_jump, 1e-2f * r.signal);
}

TEST(WorldContinuity, AcrossFacesAndFadeBoundariesOfOneVolume) {
  Rng rng(2);
  ProbeWorld w;
  w.global_probe = constant_probe(0.1f);
  w.environment_maps = {{"a.exr", {}}};
  w.volumes.push_back(
      volume({{0.5f, 0, 0}, quat_from_axis_angle({1, 1, 0}, 0.6f), {3, 2, 2.5f}}, {4, 3, 5}, {1, 0.6f, 0.8f}, rng));
  w.volumes[0].environment_map = 0;
  expect_continuous(w, {-5, 0.2f, 0.1f}, {1, 0, 0}, 11, "along x");
  expect_continuous(w, {0.3f, -5, 0.4f}, {0.1f, 1, 0.05f}, 11, "along y");
  expect_continuous(w, {-4, -4, -4}, {1, 1, 1}, 14, "through a corner");
  expect_continuous(w, {-5, 3, -1}, {1, -0.6f, 0.3f}, 12, "oblique");
}

TEST(WorldContinuity, ThinVolumes) {
  Rng rng(3);
  for (const ProbeGridDims dims : {ProbeGridDims{1, 1, 1}, ProbeGridDims{5, 1, 1}, ProbeGridDims{4, 1, 3}}) {
    ProbeWorld w;
    w.global_probe = constant_probe(0.1f);
    w.volumes.push_back(
        volume({{0, 0, 0}, quat_from_axis_angle({0, 1, 0}, 0.3f), {3, 0.5f, 2}}, dims, {1, 0.3f, 0.7f}, rng));
    expect_continuous(w, {-4, 0.05f, 0.2f}, {1, 0.02f, 0.1f}, 8, "along");
    expect_continuous(w, {0.3f, -2, 0.2f}, {0, 1, 0.05f}, 4, "through the sheet");
  }
}

TEST(WorldContinuity, OverlapsOfDifferentAndEqualPriorities) {
  Rng rng(4);
  ProbeWorld w;
  w.global_probe = constant_probe(0.1f);
  w.environment_maps = {{"a.exr", {}}, {"b.exr", {}}};
  w.settings.global_environment_map = 1;
  w.volumes.push_back(volume({{0, 0, 0}, quat_from_axis_angle({0, 1, 0}, 0.2f), {4, 3, 3}}, {5, 4, 4}, {1, 1, 1}, rng));
  w.volumes.push_back(
      volume({{2.5f, 0.5f, 0}, quat_from_axis_angle({0, 0, 1}, 0.5f), {2, 2, 2}}, {3, 3, 3}, {0.7f, 0.7f, 0.7f}, rng));
  w.volumes.push_back(volume({{-2, -0.5f, 0.5f}, quat_from_axis_angle({1, 0, 0}, 0.9f), {2.5f, 1.5f, 2}}, {4, 2, 3},
                             {0.8f, 0.5f, 0.6f}, rng));
  w.volumes.push_back(volume({{-1, 0, -1}, Quat{}, {1.5f, 1.5f, 1.5f}}, {2, 2, 2}, {0.5f, 0.5f, 0.5f}, rng));
  w.volumes[1].priority = 2;
  w.volumes[2].priority = 1;
  w.volumes[3].priority = 1;  // equal to volume 2: they blend by weight where they overlap
  w.volumes[0].environment_map = 0;
  w.volumes[2].environment_map = 1;
  ASSERT_TRUE(validate_world(w).ok());
  expect_continuous(w, {-6, 0.1f, 0.05f}, {1, 0.05f, 0.02f}, 12, "along x");
  expect_continuous(w, {-5, -4, -3}, {1, 0.8f, 0.6f}, 12, "diagonal");
  expect_continuous(w, {-1.2f, -5, -0.8f}, {0.05f, 1, 0.1f}, 10, "through the equal-priority pair");
}

TEST(WorldContinuity, InvalidProbesFadeInsteadOfSnapping) {
  Rng rng(5);
  ProbeWorld w;
  w.global_probe = constant_probe(0.1f);
  ProbeVolume v = volume({{0, 0, 0}, quat_from_axis_angle({0, 1, 1}, 0.4f), {4, 3, 3}}, {6, 5, 5}, {1, 1, 1}, rng);
  // A wall of invalid probes (a slice inside geometry), an all-invalid cell, scattered invalid probes.
  for (std::uint32_t k = 0; k < 5; ++k) {
    for (std::uint32_t j = 0; j < 5; ++j) v.validity[v.probe_index(3, j, k)] = 0;
  }
  for (std::uint32_t c = 0; c < 8; ++c) v.validity[v.probe_index(c & 1, 1 + ((c >> 1) & 1), 1 + ((c >> 2) & 1))] = 0;
  for (std::size_t k = 0; k < v.validity.size(); ++k) {
    if (rng.next() % 6 == 0) v.validity[k] = 0;
  }
  w.volumes.push_back(v);
  // Something beneath, so the fading volume uncovers different lighting.
  w.volumes.push_back(volume({{0, 0, 0}, Quat{}, {8, 8, 8}}, {2, 2, 2}, {2, 2, 2}, rng));
  w.volumes[0].priority = 1;
  for (const float vf : {0.1f, 0.5f, 1.0f}) {
    w.settings.validity_fade = vf;
    expect_continuous(w, {-5, 0.1f, 0.2f}, {1, 0.1f, 0.05f}, 10, "through the invalid wall");
    expect_continuous(w, {-5, -0.5f, -0.4f}, {1, 0.05f, 0.02f}, 10, "through the invalid cell");
    expect_continuous(w, {-4, -4, -4}, {1, 1, 1}, 14, "diagonal");
  }
}

TEST(WorldContinuity, OverridesFadeWithTheirVolume) {
  Rng rng(6);
  ProbeWorld w;
  w.global_probe = constant_probe(0.1f);
  ProbeVolume v = volume({{0, 0, 0}, quat_from_axis_angle({0, 1, 0}, 0.7f), {3, 3, 3}}, {3, 3, 3}, {1, 1, 1}, rng);
  v.overrides.directional.push_back({normalize(Vec3{1, 2, 3}), {3, 2, 1}});
  v.overrides.ambient.push_back({{0.2f, 0.2f, 0.3f}});
  v.overrides.spheres.push_back({{0.5f, 2.0f, 0.3f}, 0.4f, {2, 2, 1}});
  RectLightOverride r;
  r.centre = {-0.5f, -2.0f, 1.0f};
  r.half_u = {0.8f, 0, 0};
  r.half_v = {0, 0, 0.5f};  // faces down, away from the line: only its edge-on view changes
  r.radiance = {1, 2, 3};
  r.two_sided = true;
  v.overrides.rectangles.push_back(r);
  w.volumes.push_back(v);
  expect_continuous(w, {-5, 0.3f, 0.1f}, {1, 0.05f, 0.1f}, 10, "directional, ambient, sphere and rectangle");
  expect_continuous(w, {0.4f, -5, 0.2f}, {0.02f, 1, 0.01f}, 10, "past the sphere light");
}

TEST(WorldContinuity, RandomWorldsRandomLines) {
  Rng rng(7);
  for (int trial = 0; trial < 4; ++trial) {
    ProbeWorld w;
    w.global_probe = test::random_probe(rng, 0.2f, 1.2f);
    w.environment_maps = {{"a.exr", {}}, {"b.exr", {}}, {"c.exr", {}}};
    w.settings.global_environment_map = 2;
    for (int k = 0; k < 8; ++k) {
      const Vec3 h = rng.vec(1.0f, 3.0f);
      ProbeVolume v =
          volume({rng.vec(-3, 3), rng.rotation(), h},
                 {1 + static_cast<std::uint32_t>(rng.next() % 4), 1 + static_cast<std::uint32_t>(rng.next() % 4),
                  1 + static_cast<std::uint32_t>(rng.next() % 4)},
                 h * rng.uniform(0.3f, 0.8f), rng);
      for (auto& b : v.validity) b = rng.next() % 4 == 0 ? 0 : 1;
      v.priority = static_cast<std::int32_t>(rng.next() % 3);
      v.environment_map = static_cast<std::int32_t>(rng.next() % 4) - 1;
      w.volumes.push_back(std::move(v));
    }
    ASSERT_TRUE(validate_world(w).ok());
    for (int line = 0; line < 3; ++line) {
      const Vec3 a = rng.vec(-7, 7);
      expect_continuous(w, a, normalize(rng.vec(-1, 1)), 14, "random line");
    }
  }
}

}  // namespace
}  // namespace probekit
