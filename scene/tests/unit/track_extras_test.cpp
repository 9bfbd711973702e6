// The track description a .glb carries (scenes[0].extras.probekit_track, Scene::track): the
// procedural track records its centreline every ~4 m, export_glb writes any Scene's track, the
// importer reads it back bit for bit and refuses malformed extras naming the file and element.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probekit/scene/gltf_export.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/scene/track.h"
#include "probekit/scene/track_export.h"
#include "probekit/scene/volume_placement.h"

namespace probekit::scene {
namespace {

const TrackWorld& world() {
  static const TrackWorld w = [] {
    TrackSettings s;
    s.length_m = 500.0f;
    s.seed = 3;
    return std::move(generate_track(s).value());
  }();
  return w;
}

std::vector<std::uint8_t> track_glb() {
  const VolumePlacement placement = place_volumes(world()).value();
  Result<std::vector<std::uint8_t>> glb = export_track_glb(world(), placement);
  EXPECT_TRUE(glb.ok()) << (glb.ok() ? "" : glb.error().to_string());
  return glb.ok() ? std::move(*glb) : std::vector<std::uint8_t>{};
}

nlohmann::json json_chunk(const std::vector<std::uint8_t>& glb) {
  std::uint32_t n = 0;
  std::memcpy(&n, glb.data() + 12, 4);
  return nlohmann::json::parse(glb.begin() + 20, glb.begin() + 20 + n);
}

// One triangle with one material: a scene to hang a track on.
Scene small_scene() {
  Scene scene;
  scene.source = "small";
  scene.materials.emplace_back();
  scene.materials.back().name = "grey";
  Mesh mesh;
  mesh.name = "triangle";
  mesh.positions = {{0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -1.0f}};
  mesh.indices = {0, 1, 2};
  scene.meshes.push_back(std::move(mesh));
  update_bounds(scene);
  return scene;
}

float angle_between(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(dot(a, b), -1.0f, 1.0f)); }

TEST(TrackExtras, TheGeneratedSceneRecordsItsCentrelineEveryFourMetres) {
  const TrackWorld& w = world();
  ASSERT_TRUE(w.scene.track.has_value());
  const SceneTrack& t = *w.scene.track;
  EXPECT_EQ(t.centreline.length(), w.centreline.length());
  EXPECT_EQ(t.centreline.sample_count(),
            static_cast<std::size_t>(std::lround(w.centreline.length() / kTrackRecordSpacing)));
  EXPECT_NEAR(t.centreline.sample_spacing(), kTrackRecordSpacing, 0.05f);
  EXPECT_EQ(t.road_width, w.settings.road_width_m);
  ASSERT_EQ(t.tunnels.size(), w.tunnels.size());
  for (std::size_t i = 0; i < w.tunnels.size(); ++i) {
    EXPECT_EQ(t.tunnels[i].s_begin, w.tunnels[i].s_begin);
    EXPECT_EQ(t.tunnels[i].s_end, w.tunnels[i].s_end);
  }
  EXPECT_TRUE(validate_scene(w.scene).ok());
}

TEST(TrackExtras, RoundTripThroughTheGlbKeepsTheRoad) {
  const std::vector<std::uint8_t> glb = track_glb();
  ASSERT_FALSE(glb.empty());
  const nlohmann::json doc = json_chunk(glb);
  const nlohmann::json& extras = doc["scenes"][0]["extras"];
  ASSERT_TRUE(extras.contains("probekit_sky"));  // the sky is still there beside the track
  ASSERT_TRUE(extras.contains("probekit_track"));
  const std::string track_text = extras["probekit_track"].dump();
  // About 30 bytes per 4 m: the JSON stays small beside the meshes.
  EXPECT_LT(track_text.size(), 60u * world().scene.track->centreline.sample_count()) << track_text.size();

  Result<Scene> imported = import_gltf_from_memory(glb, "track.glb", no_resource_reader());
  ASSERT_TRUE(imported.ok()) << imported.error().to_string();
  ASSERT_TRUE(imported->track.has_value());
  // Every number is written in a form that reads back as the same float.
  EXPECT_EQ(*imported->track, *world().scene.track);

  // The recorded road stays close to the generator's 0.5 m centreline everywhere.
  const TrackCentreline& fine = world().centreline;
  const TrackCentreline& read = imported->track->centreline;
  float worst_position = 0.0f, worst_vertical = 0.0f, worst_tangent = 0.0f, worst_up = 0.0f, worst_bank = 0.0f;
  for (float s = 0.0f; s < fine.length(); s += 0.37f) {
    const TrackFrame a = fine.frame(s), b = read.frame(s);
    worst_position = std::max(worst_position, length(a.position - b.position));
    worst_vertical = std::max(worst_vertical, std::fabs(a.position.y - b.position.y));
    worst_tangent = std::max(worst_tangent, angle_between(a.tangent, b.tangent));
    worst_up = std::max(worst_up, angle_between(a.up, b.up));
    worst_bank = std::max(worst_bank, std::fabs(a.bank - b.bank));
  }
  // Chords of 4 m sag 4^2 / (8 R) = 2 / R metres inside a bend of radius R (about 7 cm on this
  // small lap's tightest bends); the tangents and banks are interpolated much closer.
  EXPECT_LT(worst_position, 0.1f);
  EXPECT_LT(worst_vertical, 0.02f);
  EXPECT_LT(worst_tangent, 0.02f);  // radians
  EXPECT_LT(worst_up, 0.01f);
  EXPECT_LT(worst_bank, 0.003f);
  RecordProperty("worst_position_m", std::to_string(worst_position));
  RecordProperty("worst_tangent_rad", std::to_string(worst_tangent));
  std::printf(
      "500 m track: %zu samples, spacing %.4f m, %zu bytes of JSON; worst position %.4f m (vertical %.4f m), "
      "tangent %.5f rad, up %.5f rad, bank %.6f rad\n",
      read.sample_count(), read.sample_spacing(), track_text.size(), worst_position, worst_vertical, worst_tangent,
      worst_up, worst_bank);
}

TEST(TrackExtras, AnySceneWithATrackRoundTripsAndOneWithoutHasNone) {
  Scene scene = small_scene();
  EXPECT_FALSE(scene.track.has_value());
  {
    Result<std::vector<std::uint8_t>> glb = export_glb(scene);
    ASSERT_TRUE(glb.ok()) << glb.error().to_string();
    EXPECT_FALSE(json_chunk(*glb)["scenes"][0].contains("extras"));
    Result<Scene> back = import_gltf_from_memory(*glb, "small.glb", no_resource_reader());
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_FALSE(back->track.has_value());
  }
  scene.track = world().scene.track;
  scene.track->tunnels.push_back({1.5f, 2.25f});
  Result<std::vector<std::uint8_t>> glb = export_glb(scene);
  ASSERT_TRUE(glb.ok()) << glb.error().to_string();
  Result<Scene> back = import_gltf_from_memory(*glb, "small.glb", no_resource_reader());
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  ASSERT_TRUE(back->track.has_value());
  EXPECT_EQ(*back->track, *scene.track);
  // Exported again, the imported scene writes the same track text.
  Result<std::vector<std::uint8_t>> again = export_glb(*back);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(json_chunk(*again)["scenes"][0]["extras"].dump(), json_chunk(*glb)["scenes"][0]["extras"].dump());

  // The Scene's track and a probekit_track in the option's extras would contradict each other.
  GltfExportOptions options;
  options.scene_extras_json = R"({"probekit_track":{}})";
  Result<std::vector<std::uint8_t>> both = export_glb(scene, options);
  ASSERT_FALSE(both.ok());
  EXPECT_NE(both.error().to_string().find("probekit_track"), std::string::npos);
}

TEST(TrackExtras, ValidateSceneChecksTheTrack) {
  Scene scene = small_scene();
  scene.track = world().scene.track;
  ASSERT_TRUE(validate_scene(scene).ok());
  scene.track->road_width = 0.0f;
  Status s = validate_scene(scene);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().element, "track.road_width");
  scene.track->road_width = 12.0f;
  scene.track->tunnels = {{10.0f, 5.0f}};
  s = validate_scene(scene);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().element, "track.tunnels[0]");
  scene.track->tunnels.clear();
  scene.track->centreline = TrackCentreline();
  s = validate_scene(scene);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().element, "track.points");
  // export_glb refuses what validate_scene refuses.
  EXPECT_FALSE(export_glb(scene).ok());
}

TEST(TrackExtras, ResampleKeepsTheCurveAndTheLength) {
  const TrackCentreline& fine = world().centreline;
  const TrackCentreline coarse = resample_centreline(fine, 10.0f);
  EXPECT_EQ(coarse.length(), fine.length());
  EXPECT_EQ(coarse.sample_count(), static_cast<std::size_t>(std::lround(fine.length() / 10.0f)));
  for (std::size_t i = 0; i < coarse.sample_count(); ++i) {
    const float s = coarse.sample_spacing() * static_cast<float>(i);
    EXPECT_LT(length(coarse.points()[i] - fine.frame(s).position), 1e-3f) << i;
  }
  // Never fewer than four samples.
  EXPECT_EQ(resample_centreline(fine, 1e6f).sample_count(), 4u);
  EXPECT_TRUE(validate_centreline(coarse.points(), coarse.banks(), coarse.length()).ok());
}

// ---- untrusted extras -------------------------------------------------------------------------

// A valid probekit_track: 16 points on a circle of radius 20 m with a slight slope and bank.
nlohmann::ordered_json circle_track() {
  nlohmann::ordered_json points = nlohmann::ordered_json::array(), banks = nlohmann::ordered_json::array();
  const int n = 16;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPiD * i / n;
    points.push_back({20.0 * std::cos(a), 0.5 * std::sin(a), -20.0 * std::sin(a)});
    banks.push_back(0.05);
  }
  return {{"plan_length", 2.0 * kPiD * 20.0},
          {"road_width", 10},
          {"points", points},
          {"banks", banks},
          {"tunnels", {{10, 20}}}};
}

std::string gltf_with_track(const std::string& track) {
  return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[],"extras":{"probekit_track":)" + track + "}}]}";
}

Result<Scene> import_text(const std::string& text) {
  const std::vector<std::uint8_t> bytes(text.begin(), text.end());
  return import_gltf_from_memory(bytes, "road.gltf", no_resource_reader());
}

TEST(TrackExtras, AHandWrittenTrackIsRead) {
  const Result<Scene> r = import_text(gltf_with_track(circle_track().dump()));
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  ASSERT_TRUE(r->track.has_value());
  EXPECT_EQ(r->track->centreline.sample_count(), 16u);
  EXPECT_EQ(r->track->road_width, 10.0f);
  ASSERT_EQ(r->track->tunnels.size(), 1u);
  EXPECT_EQ(r->track->tunnels[0], (SceneTrack::Tunnel{10.0f, 20.0f}));
  // Without "tunnels" the track has none.
  nlohmann::ordered_json t = circle_track();
  t.erase("tunnels");
  const Result<Scene> no_tunnels = import_text(gltf_with_track(t.dump()));
  ASSERT_TRUE(no_tunnels.ok()) << no_tunnels.error().to_string();
  EXPECT_TRUE(no_tunnels->track->tunnels.empty());
}

TEST(TrackExtras, MalformedExtrasFailNamingTheFileAndElement) {
  using Edit = void (*)(nlohmann::ordered_json&);
  struct Case {
    const char* element;  // expected in the message, after "road.gltf: scenes[0].extras.probekit_track"
    Edit edit;
  };
  const Case cases[] = {
      {"probekit_track: must be an object", [](nlohmann::ordered_json& t) { t = "circle"; }},
      {"probekit_track: has no \"points\"", [](nlohmann::ordered_json& t) { t.erase("points"); }},
      {"probekit_track: has no \"road_width\"", [](nlohmann::ordered_json& t) { t.erase("road_width"); }},
      {"probekit_track.plan_length: expected a number", [](nlohmann::ordered_json& t) { t["plan_length"] = "far"; }},
      {"probekit_track.plan_length: must be", [](nlohmann::ordered_json& t) { t["plan_length"] = 0; }},
      {"probekit_track.plan_length: must be", [](nlohmann::ordered_json& t) { t["plan_length"] = 2e5; }},
      // Huge numbers would become infinity (and NaN in the frame) as floats.
      {"probekit_track.plan_length: number", [](nlohmann::ordered_json& t) { t["plan_length"] = 1e39; }},
      {"probekit_track.points[3][1]: number", [](nlohmann::ordered_json& t) { t["points"][3][1] = 1e300; }},
      {"probekit_track.plan_length: is ", [](nlohmann::ordered_json& t) { t["plan_length"] = 1000; }},
      {"probekit_track.road_width: must be", [](nlohmann::ordered_json& t) { t["road_width"] = -2; }},
      {"probekit_track.road_width: expected a number", [](nlohmann::ordered_json& t) { t["road_width"] = nullptr; }},
      {"probekit_track.points: expected an array",
       [](nlohmann::ordered_json& t) {
         t["points"] = {{"x", 1}};
       }},
      {"probekit_track.points[3]: expected an array of 3 numbers",
       [](nlohmann::ordered_json& t) {
         t["points"][3] = {1, 2};
       }},
      {"probekit_track.points[3][1]: expected a number", [](nlohmann::ordered_json& t) { t["points"][3][1] = "up"; }},
      {"probekit_track.points[5]: must be finite and within",
       [](nlohmann::ordered_json& t) { t["points"][5][2] = 2e6; }},
      {"probekit_track.points: a centreline needs at least 4 points",
       [](nlohmann::ordered_json& t) {
         t["points"] = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}};
         t["banks"] = {0, 0, 0};
       }},
      {"probekit_track.banks: has 15 entries for 16 points", [](nlohmann::ordered_json& t) { t["banks"].erase(0); }},
      {"probekit_track.banks[2]: a bank must be", [](nlohmann::ordered_json& t) { t["banks"][2] = 2.0; }},
      {"probekit_track.banks[2]: expected a number", [](nlohmann::ordered_json& t) { t["banks"][2] = true; }},
      {"probekit_track.points[4]: the centreline is steeper",
       [](nlohmann::ordered_json& t) { t["points"][5] = t["points"][3]; }},
      {"probekit_track.points[7]: the centreline is steeper",
       [](nlohmann::ordered_json& t) { t["points"][8][1] = 50; }},
      {"probekit_track.points[4]: the centreline turns by 90 degrees",
       [](nlohmann::ordered_json& t) { t["points"][6] = t["points"][3]; }},
      {"probekit_track.tunnels: expected an array", [](nlohmann::ordered_json& t) { t["tunnels"] = 3; }},
      {"probekit_track.tunnels[0]: expected an array of 2", [](nlohmann::ordered_json& t) { t["tunnels"][0] = {1}; }},
      {"probekit_track.tunnels[0]: a tunnel needs",
       [](nlohmann::ordered_json& t) {
         t["tunnels"][0] = {20, 10};
       }},
      {"probekit_track.tunnels[0]: a tunnel needs",
       [](nlohmann::ordered_json& t) {
         t["tunnels"][0] = {10, 500};
       }},
  };
  for (const Case& c : cases) {
    nlohmann::ordered_json t = circle_track();
    c.edit(t);
    const Result<Scene> r = import_text(gltf_with_track(t.dump()));
    ASSERT_FALSE(r.ok()) << c.element;
    const std::string message = r.error().to_string();
    EXPECT_EQ(message.rfind("road.gltf: scenes[0].extras.probekit_track", 0), 0u) << message;
    EXPECT_NE(message.find(c.element), std::string::npos) << "expected '" << c.element << "' in: " << message;
  }
  // A number too large for a double is refused by the JSON parser, still naming the file.
  std::string text = gltf_with_track(circle_track().dump());
  text.replace(text.find("\"road_width\":10"), 15, "\"road_width\":1e400");
  const Result<Scene> r = import_text(text);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, "road.gltf");
}

}  // namespace
}  // namespace probekit::scene
