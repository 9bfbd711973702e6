// JSON import and export of probe worlds: exact round trips, the shortcuts hand-made worlds use,
// and errors that name the field.
#include "probekit/io/world_json.h"

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "probekit/io/json_parse.h"
#include "probekit/runtime/world/probe_world.h"

namespace probekit::io {
namespace {

RadianceSh probe_of(float seed) {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i)
      sh.at(c, i) = seed * (i == 0 ? 1.0f : 0.1f * std::sin(static_cast<float>(9 * c + i) + seed));
  }
  return sh;
}

ProbeWorld sample_world() {
  ProbeWorld w;
  w.global_probe = probe_of(0.3f);
  w.settings.time_averaging_half_life = 0.15f;
  w.settings.validity_fade = 0.1f;
  w.settings.global_environment_map = 1;
  w.environment_maps = {{"env/tunnel.exr", {1.5f, 2, -3}}, {"env/sky.exr", {0, 100, 0}}};
  ProbeVolume a = make_probe_volume({{0.1f, 0.2f, 0.3f}, normalize(Quat{0.1f, 0.7f, 0.0f, 0.7f}), {4, 2, 3}}, {3, 2, 2},
                                    {1, 0.5f, 1});
  for (std::size_t k = 0; k < a.probes.size(); ++k) a.probes[k] = probe_of(1.0f + 0.37f * static_cast<float>(k));
  a.validity[5] = 0;
  a.name = "pit \"lane\" \xc3\xa9";
  a.priority = -3;
  a.environment_map = 0;
  a.overrides.directional.push_back({normalize(Vec3{1, 2, 3}), {2, 1, 0.5f}});
  a.overrides.ambient.push_back({{0.1f, 0.2f, 0.3f}});
  a.overrides.spheres.push_back({{1, 4, 0}, 0.25f, {9, 8, 7}});
  RectLightOverride r;
  r.centre = {0, 2, 0};
  r.half_u = {1, 0, 0};
  r.half_v = {0, 0, 0.5f};
  r.radiance = {3, 3, 3};
  r.two_sided = true;
  a.overrides.rectangles.push_back(r);
  ProbeVolume b = make_probe_volume({{8, 0, 0}, Quat{}, {1, 1, 1}}, {1, 1, 1}, {0.5f, 0.5f, 0.5f}, probe_of(2.5f));
  w.volumes = {a, b};
  EXPECT_TRUE(validate_world(w).ok());
  return w;
}

void expect_equal(const ProbeWorld& x, const ProbeWorld& y) {
  EXPECT_EQ(x.settings, y.settings);
  EXPECT_EQ(x.global_probe, y.global_probe);
  EXPECT_EQ(x.environment_maps, y.environment_maps);
  ASSERT_EQ(x.volumes.size(), y.volumes.size());
  for (std::size_t v = 0; v < x.volumes.size(); ++v) {
    EXPECT_EQ(x.volumes[v].name, y.volumes[v].name);
    EXPECT_EQ(x.volumes[v].box, y.volumes[v].box);
    EXPECT_EQ(x.volumes[v].density, y.volumes[v].density);
    EXPECT_EQ(x.volumes[v].fade_distance, y.volumes[v].fade_distance);
    EXPECT_EQ(x.volumes[v].priority, y.volumes[v].priority);
    EXPECT_EQ(x.volumes[v].environment_map, y.volumes[v].environment_map);
    EXPECT_EQ(x.volumes[v].probes, y.volumes[v].probes);
    EXPECT_EQ(x.volumes[v].validity, y.volumes[v].validity);
    EXPECT_EQ(x.volumes[v].overrides, y.volumes[v].overrides);
  }
}

TEST(WorldJson, RoundTripIsExact) {
  const ProbeWorld w = sample_world();
  const std::string text = world_to_json_text(w);
  const Result<ProbeWorld> back = parse_world_json(text, "w.json");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  expect_equal(w, *back);
  // And text -> world -> text is stable.
  EXPECT_EQ(world_to_json_text(*back), text);
}

TEST(WorldJson, TextIsShortAndReadable) {
  ProbeWorld w = sample_world();
  w.settings.validity_fade = 0.1f;
  const std::string text = world_to_json_text(w);
  EXPECT_NE(text.find("\"validity_fade\": 0.1"), std::string::npos);
  EXPECT_EQ(text.find("0.10000000149"), std::string::npos);
  EXPECT_EQ(text.rfind("{\n  \"format\": \"probekit.world\",\n  \"version\": 1,", 0), 0u);
  // A probe is one line of 9 triples.
  EXPECT_NE(text.find("\"global_probe\": [[0.3, 0.3, 0.3], ["), std::string::npos);
  // Only the volume with an invalid probe lists validity.
  EXPECT_EQ(text.find("\"validity\""), text.rfind("\"validity\""));
}

TEST(WorldJson, HandMadeShortcuts) {
  const std::string text = R"({
    "format": "probekit.world", "version": 1,
    "global_probe": [[1,1,1],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]],
    "volumes": [{"centre": [0, 0, 0], "half_extents": [2, 2, 2], "density": [3, 2, 2.0], "fade_distance": [1, 1, 1],
                 "probes": {"fill": [[2,2,2],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]}}]
  })";
  const Result<ProbeWorld> w = parse_world_json(text, "hand.json");
  ASSERT_TRUE(w.ok()) << w.error().to_string();
  ASSERT_EQ(w->volumes.size(), 1u);
  const ProbeVolume& v = w->volumes[0];
  EXPECT_EQ(v.probes.size(), 12u);
  EXPECT_EQ(v.probes[11].at(2, 0), 2.0f);
  EXPECT_EQ(v.validity, std::vector<std::uint8_t>(12, 1));
  EXPECT_EQ(v.box.rotation, Quat{});
  EXPECT_EQ(v.priority, 0);
  EXPECT_EQ(v.environment_map, kNoEnvironmentMap);
  EXPECT_EQ(w->settings, WorldSettings{});
}

std::string with_volume(const std::string& volume_fields) {
  return R"({"format": "probekit.world", "version": 1,
    "global_probe": [[1,1,1],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]],
    "volumes": [{"centre": [0, 0, 0], "half_extents": [2, 2, 2], "fade_distance": [1, 1, 1], )" +
         volume_fields + "}]}";
}
const std::string kFill =
    R"("probes": {"fill": [[1,1,1],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]})";

// A volume whose centre is beyond a float.
std::string far_volume() {
  std::string text = with_volume(R"("density": [1, 1, 1], )" + kFill);
  const std::string centre = R"("centre": [0, 0, 0])";
  return text.replace(text.find(centre), centre.size(), R"("centre": [0, 0, 1e39])");
}

TEST(WorldJson, ErrorsNameTheField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{", ""},
      {R"({"format": "probekit.world", "version": 1, "global_probe": 1e400})", ""},  // over a double
      {R"({"format": "other", "version": 1})", "format"},
      {R"({"format": "probekit.world", "version": 2})", "version"},
      {R"({"format": "probekit.world", "version": 1})", "global_probe"},
      {R"({"format": "probekit.world", "version": 1, "global_probe": [1, 2], "volumes": []})", "global_probe"},
      {R"({"format": "probekit.world", "version": 1, "colour": 3})", "colour"},
      {with_volume(R"("density": [2, 2, 2], )" + kFill + R"(, "extra": 1)"), "volumes[0].extra"},
      {with_volume(R"("density": [2, 2.5, 2], )" + kFill), "volumes[0].density[1]"},
      {with_volume(R"("density": [2, 0, 2], )" + kFill), "volumes[0].density[1]"},
      {with_volume(R"("density": [2, 2, 99999999999999999999], )" + kFill), "volumes[0].density[2]"},
      {with_volume(R"("density": [2, 2, "2"], )" + kFill), "volumes[0].density[2]"},
      {with_volume(R"("density": [4096, 4096, 4096], )" + kFill), "volumes[0].density"},
      {with_volume(R"("density": [2, 2, 2], "probes": [])"), "volumes[0].probes"},
      {with_volume(R"("density": [1, 1, 1], "probes": [[[1,1,1]]])"), "volumes[0].probes[0]"},
      {with_volume(R"("density": [1, 1, 1], )" + kFill + R"(, "validity": [2])"), "volumes[0].validity[0]"},
      {with_volume(R"("density": [1, 1, 1], )" + kFill + R"(, "priority": 1.5)"), "volumes[0].priority"},
      {with_volume(R"("density": [1, 1, 1], )" + kFill + R"(, "environment_map": 3)"), "volumes[0].environment_map"},
      {far_volume(), "volumes[0].centre[2]"},
      {with_volume(R"("density": [1, 1, 1], "rotation": [0, 0, 0, 3], )" + kFill), "volumes[0].box.rotation"},
      {with_volume(R"("density": [1, 1, 1], )" + kFill +
                   R"(, "overrides": {"spheres": [{"centre": [0,0,0], "radius": -1, "radiance": [1,1,1]}]})"),
       "volumes[0].overrides.spheres[0]"},
      {with_volume(R"("density": [1, 1, 1], )" + kFill + R"(, "overrides": {"lasers": []})"),
       "volumes[0].overrides.lasers"},
      // A key twice in one object: the first value would have been dropped without a word.
      {R"({"format": "probekit.world", "format": "probekit.world", "version": 1})", "format"},
      {with_volume(R"("density": [2, 2, 2], "density": [3, 3, 3], )" + kFill), "volumes[0].density"},
  };
  for (const auto& [text, element] : cases) {
    const Result<ProbeWorld> r = parse_world_json(text, "bad.json");
    ASSERT_FALSE(r.ok()) << element;
    EXPECT_EQ(r.error().file, "bad.json");
    EXPECT_EQ(r.error().element, element) << r.error().to_string();
    // A version this reader does not know is unsupported, a density over the probe budget a
    // limit; the others are malformed.
    const ErrorKind kind = element == "version"                                   ? ErrorKind::unsupported
                           : text.find("[4096, 4096, 4096]") != std::string::npos ? ErrorKind::limit
                                                                                  : ErrorKind::malformed;
    EXPECT_EQ(r.error().kind, kind) << element;
  }
  // The fill budget is the reader's limit on probes.
  WorldJsonReadOptions tight;
  tight.max_probes = 7;
  const Result<ProbeWorld> over = parse_world_json(with_volume(R"("density": [2, 2, 2], )" + kFill), "x", tight);
  ASSERT_FALSE(over.ok());
  EXPECT_EQ(over.error().kind, ErrorKind::limit);
  EXPECT_EQ(over.error().element, "volumes[0].density");
  EXPECT_TRUE(parse_world_json(with_volume(R"("density": [2, 2, 2], )" + kFill), "x").ok());
}

TEST(WorldJson, DuplicateKeysAreNamed) {
  const Result<ProbeWorld> r =
      parse_world_json(with_volume(R"("density": [2, 2, 2], "fade_distance": [0, 0, 0], )" + kFill), "dup.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().to_string().find("dup.json"), 0u) << r.error().to_string();
  EXPECT_EQ(r.error().element, "volumes[0].fade_distance");
  EXPECT_EQ(r.error().message, "duplicate key 'fade_distance'");
}

// The parser's paths: members, array elements, nested objects; equal keys in different
// objects are fine.
TEST(JsonUniqueKeys, FindsTheRepeatedMemberAndItsPath) {
  EXPECT_NO_THROW(parse_json_unique_keys(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 1}, {"x": 2}]})"));
  const std::pair<std::string, std::string> cases[] = {
      {R"({"a": 1, "a": 2})", "a"},
      {R"({"a": {"b": [0, {"c": 1}, {"d": 1, "d": 2}]}})", "a.b[2].d"},
      {R"([1, [2, 3], {"k": 1, "k": 1}])", "[2].k"},
      {R"({"a": [[], [{"x": {}, "x": []}]]})", "a[1][0].x"},
  };
  for (const auto& [text, element] : cases) {
    try {
      parse_json_unique_keys(text);
      ADD_FAILURE() << text << " was accepted";
    } catch (const DuplicateJsonKey& e) {
      EXPECT_EQ(e.element(), element) << text;
    }
  }
  EXPECT_THROW(parse_json_unique_keys("{\"a\": "), nlohmann::json::exception);
}

TEST(WorldJson, FileRoundTrip) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "probekit_world_json_test";
  std::filesystem::create_directories(dir);
  const ProbeWorld w = sample_world();
  ASSERT_TRUE(write_world_json(dir / "w.json", w).ok());
  const Result<ProbeWorld> back = read_world_json(dir / "w.json");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  expect_equal(w, *back);
  ProbeWorld bad = w;
  bad.volumes[0].fade_distance.y = -1;
  EXPECT_FALSE(write_world_json(dir / "bad.json", bad).ok());
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.json"));
  const Result<ProbeWorld> missing = read_world_json(dir / "missing.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().file, (dir / "missing.json").string());
  EXPECT_EQ(missing.error().kind, ErrorKind::io);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace probekit::io
