// validate_world: every invariant of the data model, each violation named.
#include <cmath>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "format/probes_file_test_world.h"
#include "probekit/runtime/world/probe_world.h"

namespace probekit {
namespace {

TEST(WorldValidate, AcceptsAWellFormedWorld) { EXPECT_TRUE(validate_world(test::file_test_world()).ok()); }

struct Violation {
  std::function<void(ProbeWorld&)> damage;
  std::string element;
  ErrorKind kind = ErrorKind::malformed;
};

TEST(WorldValidate, NamesEachViolation) {
  const float nan = std::nanf("");
  const std::vector<Violation> cases = {
      {[](ProbeWorld& w) { w.settings.validity_fade = 0; }, "settings.validity_fade"},
      {[](ProbeWorld& w) { w.settings.time_averaging_half_life = -1; }, "settings.time_averaging_half_life"},
      {[](ProbeWorld& w) { w.settings.global_environment_map = 5; }, "settings.global_environment_map"},
      {[nan](ProbeWorld& w) { w.global_probe.at(1, 3) = nan; }, "global_probe"},
      {[](ProbeWorld& w) { w.environment_maps[0].path = "/abs/path.exr"; }, "environment_maps[0].path"},
      {[](ProbeWorld& w) { w.environment_maps[1].path = "C:/x.exr"; }, "environment_maps[1].path"},
      {[](ProbeWorld& w) { w.environment_maps[1].path = ""; }, "environment_maps[1].path"},
      {[](ProbeWorld& w) { w.environment_maps[0].path = std::string("a\0b", 3); }, "environment_maps[0].path"},
      {[nan](ProbeWorld& w) { w.volumes[1].box.centre.y = nan; }, "volumes[1].box.centre"},
      {[](ProbeWorld& w) { w.volumes[1].box.centre.y = 2e6f; }, "volumes[1].box.centre"},
      {[](ProbeWorld& w) {
         w.volumes[0].box.rotation = {0, 0, 0, 2};
       },
       "volumes[0].box.rotation"},
      {[](ProbeWorld& w) { w.volumes[2].box.half_extents.z = 0; }, "volumes[2].box.half_extents"},
      {[](ProbeWorld& w) { w.volumes[0].density.x = 0; }, "volumes[0].density"},
      {[](ProbeWorld& w) {
         w.volumes[0].density = {4096, 4096, 2};
       },
       "volumes[0].density", ErrorKind::limit},
      {[](ProbeWorld& w) { w.volumes[0].density.x = 5000; }, "volumes[0].density", ErrorKind::limit},
      {[](ProbeWorld& w) { w.volumes[1].fade_distance.x = 0; }, "volumes[1].fade_distance"},
      {[](ProbeWorld& w) { w.volumes[1].fade_distance.x = 100; }, "volumes[1].fade_distance"},
      {[](ProbeWorld& w) { w.volumes[1].environment_map = 2; }, "volumes[1].environment_map"},
      {[](ProbeWorld& w) { w.volumes[1].environment_map = -2; }, "volumes[1].environment_map"},
      {[](ProbeWorld& w) { w.volumes[0].probes.pop_back(); }, "volumes[0].probes"},
      {[](ProbeWorld& w) { w.volumes[0].validity.push_back(1); }, "volumes[0].validity"},
      {[](ProbeWorld& w) { w.volumes[0].validity[2] = 7; }, "volumes[0].validity[2]"},
      {[](ProbeWorld& w) { w.volumes[0].probes[3].at(2, 8) = INFINITY; }, "volumes[0].probes[3]"},
      {[](ProbeWorld& w) { w.volumes[0].name = std::string(5000, 'x'); }, "volumes[0].name", ErrorKind::limit},
      {[](ProbeWorld& w) { w.environment_maps[0].path = std::string(5000, 'x'); }, "environment_maps[0].path",
       ErrorKind::limit},
      {[](ProbeWorld& w) {
         w.volumes[0].overrides.directional[0].direction = {0, 2, 0};
       },
       "volumes[0].overrides.directional[0]"},
      {[nan](ProbeWorld& w) { w.volumes[0].overrides.ambient[0].radiance.x = nan; }, "volumes[0].overrides.ambient[0]"},
      {[](ProbeWorld& w) { w.volumes[1].overrides.spheres[0].radius = 0; }, "volumes[1].overrides.spheres[0]"},
      {[](ProbeWorld& w) {
         w.volumes[1].overrides.rectangles[0].half_v = {1, 0, 0};
       },
       "volumes[1].overrides.rectangles[0]"},
      {[](ProbeWorld& w) { w.volumes[1].overrides.rectangles[0].half_u = {}; }, "volumes[1].overrides.rectangles[0]"},
  };
  for (const auto& [damage, element, kind] : cases) {
    ProbeWorld w = test::file_test_world();
    damage(w);
    const Status st = validate_world(w, "world.json");
    ASSERT_FALSE(st.ok()) << element;
    EXPECT_EQ(st.error().file, "world.json");
    EXPECT_EQ(st.error().element, element) << st.error().to_string();
    EXPECT_EQ(st.error().kind, kind) << st.error().to_string();
    EXPECT_FALSE(st.error().message.empty());
  }
}

}  // namespace
}  // namespace probekit
