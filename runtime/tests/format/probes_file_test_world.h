// A small world that uses every feature of the file (three volumes of different shapes, invalid
// probes, a name, environment maps, every override kind), and a field-by-field comparison.
#pragma once

#include <gtest/gtest.h>

#include "probekit/runtime/world/probe_world.h"
#include "world/world_test_util.h"

namespace probekit::test {

inline ProbeWorld file_test_world() {
  Rng rng(42);
  ProbeWorld w;
  w.global_probe = random_probe(rng, 0.1f, 0.5f);
  w.settings.time_averaging_half_life = 0.25f;
  w.settings.validity_fade = 0.2f;
  w.settings.global_environment_map = 1;
  w.environment_maps = {{"env/tunnel.exr", {1, 2, 3}}, {"env/sky.exr", {0, 100, 0}}};
  ProbeVolume a =
      make_probe_volume({{0, 0, 0}, quat_from_axis_angle({0, 1, 0}, 0.3f), {4, 2, 3}}, {3, 2, 2}, {1, 0.5f, 1});
  for (auto& p : a.probes) p = plausible_probe(rng);
  a.validity[4] = 0;
  a.name = "pit lane";
  a.environment_map = 0;
  a.priority = 2;
  a.overrides.directional.push_back({normalize(Vec3{1, 2, 3}), {2, 1, 0.5f}});
  a.overrides.ambient.push_back({{0.1f, 0.2f, 0.3f}});
  ProbeVolume b = make_probe_volume({{6, 0, 0}, Quat{}, {3, 1, 1}}, {5, 1, 1}, {1, 1, 1});
  for (auto& p : b.probes) p = plausible_probe(rng);
  b.priority = -1;
  b.overrides.spheres.push_back({{6, 3, 0}, 0.5f, {5, 5, 4}});
  RectLightOverride r;
  r.centre = {5, 2, 0};
  r.half_u = {1, 0, 0};
  r.half_v = {0, 0, 0.5f};
  r.radiance = {3, 3, 3};
  r.two_sided = true;
  b.overrides.rectangles.push_back(r);
  ProbeVolume c =
      make_probe_volume({{-5, 1, 2}, Quat{}, {1, 1, 1}}, {1, 1, 1}, {0.5f, 0.5f, 0.5f}, plausible_probe(rng));
  w.volumes = {a, b, c};
  EXPECT_TRUE(validate_world(w).ok()) << validate_world(w).error().to_string();
  return w;
}

inline void expect_worlds_equal(const ProbeWorld& a, const ProbeWorld& b) {
  EXPECT_EQ(a.settings, b.settings);
  EXPECT_EQ(a.global_probe, b.global_probe);
  EXPECT_EQ(a.environment_maps, b.environment_maps);
  ASSERT_EQ(a.volumes.size(), b.volumes.size());
  for (std::size_t v = 0; v < a.volumes.size(); ++v) {
    const ProbeVolume& x = a.volumes[v];
    const ProbeVolume& y = b.volumes[v];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.box, y.box);
    EXPECT_EQ(x.density, y.density);
    EXPECT_EQ(x.fade_distance, y.fade_distance);
    EXPECT_EQ(x.priority, y.priority);
    EXPECT_EQ(x.environment_map, y.environment_map);
    EXPECT_EQ(x.probes, y.probes);
    EXPECT_EQ(x.validity, y.validity);
    EXPECT_EQ(x.overrides, y.overrides);
    EXPECT_EQ(x.visibility, y.visibility);
  }
}

// file_test_world() with occluder planes (random words, some octants clear) on its first and
// last volumes: the file then has the optional section VISB.
inline ProbeWorld file_test_world_with_visibility() {
  ProbeWorld w = file_test_world();
  Rng rng(7);
  for (const std::size_t v : {std::size_t{0}, std::size_t{2}}) {
    ProbeVolume& vol = w.volumes[v];
    vol.visibility.resize(vol.probe_count() * 8);
    for (std::uint32_t& word : vol.visibility) word = rng.next() % 3 == 0 ? 0u : static_cast<std::uint32_t>(rng.next());
  }
  EXPECT_TRUE(validate_world(w).ok());
  return w;
}

}  // namespace probekit::test
