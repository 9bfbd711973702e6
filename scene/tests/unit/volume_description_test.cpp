// Volume descriptions from the JSON sidecar (volume_description.h), and their conversion to the
// runtime's ProbeVolume.
#include "probekit/scene/volume_description.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "probekit/runtime/world/probe_world.h"
#include "probekit/testing/shared_data.h"

namespace probekit::scene {
namespace {

Result<std::vector<VolumeDescription>> parse(const std::string& text) {
  return read_volumes_json_from_memory({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()},
                                       "volumes.json");
}

TEST(DensityForSpacing, PutsProbesOnTheFaces) {
  EXPECT_EQ(density_for_spacing(5.0f, 1.0f), 11u);    // 10 m / 1 m + 1
  EXPECT_EQ(density_for_spacing(5.0f, 3.0f), 4u);     // round(3.33) + 1
  EXPECT_EQ(density_for_spacing(0.2f, 1.0f), 1u);     // smaller than one spacing: one slice
  EXPECT_EQ(density_for_spacing(1.0e6f, 0.01f), 0u);  // beyond kMaxDensityPerAxis
  EXPECT_EQ(density_for_spacing(1.0f, 0.0f), 0u);
}

TEST(VolumeSidecar, ReadsEveryField) {
  auto volumes = parse(R"({
    "version": 1,
    "volumes": [
      {"name": "atrium", "centre": [1, 2, 3], "half_extents": [4, 2, 1], "rotation": [0, 0.7071068, 0, 0.7071068],
       "density": [5, 3, 2], "fade": [1, 0.5, 0.25], "priority": -3, "environment_map": true,
       "environment_capture_point": [1, 2.5, 3],
       "overrides": {"ambient": [{"radiance": [0.1, 0.2, 0.3]}],
                     "directional": [{"direction": [0, 2, 0], "illuminance": [5, 5, 5]}],
                     "spheres": [{"centre": [1, 2, 3], "radius": 0.5, "radiance": [10, 9, 8]}],
                     "rectangles": [{"centre": [0, 3, 0], "half_u": [1, 0, 0], "half_v": [0, 0, 0.5],
                                     "radiance": [2, 2, 2], "two_sided": true}]}},
      {"centre": [0, 0, 0], "size": [10, 4, 6], "spacing": 2}
    ]})");
  ASSERT_TRUE(volumes.ok()) << volumes.error().to_string();
  ASSERT_EQ(volumes->size(), 2u);
  const VolumeDescription& a = (*volumes)[0];
  EXPECT_EQ(a.name, "atrium");
  EXPECT_EQ(a.source, "volumes.json: volumes[0]");
  EXPECT_EQ(a.box.centre, (Vec3{1, 2, 3}));
  EXPECT_EQ(a.box.half_extents, (Vec3{4, 2, 1}));
  EXPECT_NEAR(a.box.rotation.y, 0.7071068f, 1e-6f);
  EXPECT_EQ(a.density, (ProbeGridDims{5, 3, 2}));
  EXPECT_FALSE(a.spacing.has_value());
  EXPECT_EQ(a.fade_distance, (Vec3{1, 0.5f, 0.25f}));
  EXPECT_EQ(a.priority, -3);
  EXPECT_TRUE(a.environment_map);
  EXPECT_EQ(a.environment_capture_point, (Vec3{1, 2.5f, 3}));
  ASSERT_EQ(a.overrides.size(), 4u);
  EXPECT_EQ(a.overrides.directional[0].direction, (Vec3{0, 1, 0}));  // normalised
  EXPECT_FLOAT_EQ(a.overrides.spheres[0].radius, 0.5f);
  EXPECT_TRUE(a.overrides.rectangles[0].two_sided);
  const VolumeDescription& b = (*volumes)[1];
  EXPECT_EQ(b.box.half_extents, (Vec3{5, 2, 3}));
  EXPECT_EQ(b.density, (ProbeGridDims{6, 3, 4}));  // 10/2+1, 4/2+1, 6/2+1
  EXPECT_EQ(b.fade_distance, (Vec3{0.5f, 0.5f, 0.5f}));
  EXPECT_EQ(b.environment_capture_point, (Vec3{0, 0, 0}));
  EXPECT_EQ(b.box.rotation, Quat{});
}

TEST(VolumeSidecar, DefaultsToOneMetreSpacingAndClampsTheDefaultFade) {
  auto volumes = parse(R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [3, 0.25, 1]}]})");
  ASSERT_TRUE(volumes.ok()) << volumes.error().to_string();
  EXPECT_EQ((*volumes)[0].density, (ProbeGridDims{7, 2, 3}));  // round(0.5) + 1 = 2 on y
  EXPECT_EQ((*volumes)[0].fade_distance, (Vec3{0.5f, 0.25f, 0.5f}));
}

TEST(VolumeSidecar, AcceptsOverridesGivenAsAString) {
  auto volumes = parse(R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1],
                           "overrides": "{\"ambient\": [{\"radiance\": [1, 1, 1]}]}"}]})");
  ASSERT_TRUE(volumes.ok()) << volumes.error().to_string();
  EXPECT_EQ((*volumes)[0].overrides.ambient.size(), 1u);
}

struct BadSidecar {
  const char* text;
  const char* element;
  ErrorKind kind;
};

TEST(VolumeSidecar, RefusesBadFilesNamingTheElement) {
  const BadSidecar cases[] = {
      {"not json", "", ErrorKind::malformed},
      {"[]", "", ErrorKind::malformed},
      {R"({"volume": []})", "volume", ErrorKind::malformed},
      {R"({"version": 2, "volumes": []})", "version", ErrorKind::unsupported},
      {R"({})", "", ErrorKind::malformed},
      {R"({"volumes": {}})", "volumes", ErrorKind::malformed},
      {R"({"volumes": [3]})", "volumes[0]", ErrorKind::malformed},
      {R"({"volumes": [{"half_extents": [1, 1, 1]}]})", "volumes[0]", ErrorKind::malformed},
      {R"({"volumes": [{"center": [0, 0, 0], "half_extents": [1, 1, 1]}]})", "volumes[0].center", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0], "half_extents": [1, 1, 1]}]})", "volumes[0].centre", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0]}]})", "volumes[0]", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "size": [2, 2, 2]}]})", "volumes[0]",
       ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 0, 1]}]})", "volumes[0]", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [2e6, 0, 0], "half_extents": [1, 1, 1]}]})", "volumes[0]", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "rotation": [0, 0, 0, 2]}]})",
       "volumes[0].rotation", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "density": 2, "spacing": 1}]})", "volumes[0]",
       ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "density": 2.5}]})", "volumes[0].density",
       ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "spacing": -1}]})", "volumes[0].spacing",
       ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1000, 1, 1], "spacing": 0.1}]})", "volumes[0]",
       ErrorKind::limit},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "fade": 0}]})", "volumes[0].fade",
       ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "fade": [0.5, 1.5, 0.5]}]})", "volumes[0]",
       ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "priority": "high"}]})", "volumes[0].priority",
       ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "environment_map": "yes"}]})",
       "volumes[0].environment_map", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "name": 7}]})", "volumes[0].name",
       ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "environment_capture_point": [0, 1e19, 0]}]})",
       "volumes[0].environment_capture_point", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "environment_capture_point": [0, 0, -2e6]}]})",
       "volumes[0].environment_capture_point", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "overrides": {"point": []}}]})",
       "volumes[0].overrides.point", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "overrides": {"ambient": [{}]}}]})",
       "volumes[0].overrides.ambient[0]", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "overrides": {"directional": [{"direction": [0, 0, 0], "illuminance": [1, 1, 1]}]}}]})",
       "volumes[0].overrides.directional[0].direction", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "overrides": {"spheres": [{"centre": [0, 0, 0], "radius": 0, "radiance": [1, 1, 1]}]}}]})",
       "volumes[0].overrides.spheres[0].radius", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "overrides": {"rectangles": [{"centre": [0, 0, 0], "half_u": [1, 0, 0], "half_v": [1, 1, 0], "radiance": [1, 1, 1]}]}}]})",
       "volumes[0].overrides.rectangles[0]", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "overrides": "{broken"}]})",
       "volumes[0].overrides", ErrorKind::malformed},
      // A key twice in one object (nlohmann would keep the last without a word), also in
      // overrides given as a string.
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "spacing": 0.5, "spacing": 2}]})",
       "volumes[0].spacing", ErrorKind::malformed},
      {R"({"volumes": [], "volumes": []})", "volumes", ErrorKind::malformed},
      {R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1],
                        "overrides": "{\"ambient\": [{\"radiance\": [1, 1, 1], \"radiance\": [2, 2, 2]}]}"}]})",
       "volumes[0].overrides.ambient[0].radiance", ErrorKind::malformed},
  };
  for (const BadSidecar& c : cases) {
    auto r = parse(c.text);
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.error().file, "volumes.json") << c.text;
    EXPECT_EQ(r.error().element, c.element) << c.text << " -> " << r.error().to_string();
    EXPECT_EQ(r.error().kind, c.kind) << c.text << " -> " << r.error().to_string();
  }
}

TEST(VolumeSidecar, RefusesHostileNesting) {
  const std::string deep = R"({"volumes": )" + std::string(5000, '[') + std::string(5000, ']') + "}";
  auto r = parse(deep);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::limit);
}

TEST(VolumeSidecar, ReadsFilesAndRefusesFolders) {
  probekit::testing::ScratchDir dir("probekit-volumes");
  {
    std::ofstream out(dir / "v.json");
    out << R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "density": 2}]})";
  }
  auto ok = read_volumes_json(dir / "v.json");
  ASSERT_TRUE(ok.ok()) << ok.error().to_string();
  EXPECT_EQ(ok->size(), 1u);
  EXPECT_FALSE(read_volumes_json(dir.path()).ok());
  auto missing = read_volumes_json(dir / "none.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().file, (dir / "none.json").string());
}

TEST(VolumeSidecar, ConvertsToARuntimeVolumeThatValidates) {
  auto volumes =
      parse(R"({"volumes": [{"name": "a", "centre": [0, 1, 0], "half_extents": [2, 1, 1], "density": [3, 2, 2],
                           "priority": 4, "overrides": {"ambient": [{"radiance": [1, 1, 1]}]}}]})");
  ASSERT_TRUE(volumes.ok());
  ProbeWorld world;
  world.volumes.push_back(to_probe_volume((*volumes)[0]));
  const ProbeVolume& v = world.volumes[0];
  EXPECT_EQ(v.name, "a");
  EXPECT_EQ(v.priority, 4);
  EXPECT_EQ(v.probe_count(), 12u);
  EXPECT_EQ(v.validity.size(), 12u);
  EXPECT_EQ(v.environment_map, kNoEnvironmentMap);
  EXPECT_EQ(v.overrides.ambient.size(), 1u);
  auto valid = validate_world(world);
  EXPECT_TRUE(valid.ok()) << valid.error().to_string();
}

}  // namespace
}  // namespace probekit::scene
