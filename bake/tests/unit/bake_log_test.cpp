// The bake log's lighting record (written, then read back as the tools after a bake read it) and
// its list of import warnings, counted by kind.
#include "probekit/bake/bake_log.h"

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probekit/testing/shared_data.h"

namespace probekit::bake {
namespace {

void write_text(const std::filesystem::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(BakeLog, TheLightingRecordReadsBackAsWritten) {
  probekit::testing::ScratchDir dir("probekit-bake-log");
  BakeLighting lighting;
  lighting.sky = "file";
  lighting.sky_file = "/skies/noon.exr";
  lighting.sky_intensity = 2.5f;
  lighting.sky_rotation_degrees = 90.0f;
  lighting.analytic.sun_elevation_degrees = 20.0f;
  lighting.analytic.turbidity = 6.0f;
  BakeSettings settings;
  settings.path.max_bounces = 5;
  settings.path.sample_emitters = false;
  settings.capture.include_direct = false;
  BakeLogContext context;
  context.lighting = &lighting;
  const std::filesystem::path log = dir / "w.bake.json";
  ASSERT_TRUE(write_bake_log(log, BakeReport{}, settings, context).ok());
  EXPECT_EQ(bake_log_path(dir / "w.probes"), log);

  auto read = read_bake_lighting(log);
  ASSERT_TRUE(read.ok()) << read.error().to_string();
  EXPECT_EQ(read->sky, "file");
  EXPECT_EQ(read->sky_file, "/skies/noon.exr");
  EXPECT_EQ(read->sky_intensity, 2.5f);
  EXPECT_EQ(read->analytic.sky_intensity, 2.5f);
  EXPECT_EQ(read->sky_rotation_degrees, 90.0f);
  EXPECT_EQ(read->analytic.sun_elevation_degrees, 20.0f);
  EXPECT_EQ(read->analytic.turbidity, 6.0f);
  EXPECT_EQ(read->analytic.sun_illuminance, AnalyticSkyParams{}.sun_illuminance);
  EXPECT_EQ(read->bounces, 5u);
  EXPECT_FALSE(read->sample_emitters);
  EXPECT_FALSE(read->include_direct);
}

TEST(BakeLog, ALogWithoutOrWithABrokenLightingRecordIsAnErrorNamingIt) {
  probekit::testing::ScratchDir dir("probekit-bake-log");
  const std::filesystem::path old_log = dir / "old.bake.json";
  ASSERT_TRUE(write_bake_log(old_log, BakeReport{}, BakeSettings{}, BakeLogContext{}).ok());
  auto old = read_bake_lighting(old_log);
  ASSERT_FALSE(old.ok());
  EXPECT_EQ(old.error().file, old_log.string());
  EXPECT_NE(old.error().message.find("no lighting"), std::string::npos);

  write_text(dir / "junk.bake.json", "{\"format\": \"probekit.bake_log\", \"lighting\": {\"sky\": \"file\"}}");
  EXPECT_FALSE(read_bake_lighting(dir / "junk.bake.json").ok());
  write_text(
      dir / "bounces.bake.json",
      "{\"format\": \"probekit.bake_log\", \"lighting\": {\"sky\": \"none\", \"sky_intensity\": 1, "
      "\"sky_rotation_degrees\": 0, \"sun_elevation_degrees\": 45, \"sun_azimuth_degrees\": 0, \"turbidity\": 3, "
      "\"sun_illuminance\": 1, \"include_direct\": true, \"bounces\": -2, \"russian_roulette_bounces\": 3, "
      "\"sample_emitters\": true}}");
  EXPECT_FALSE(read_bake_lighting(dir / "bounces.bake.json").ok());
  write_text(dir / "number.json", "{\"format\": 3, \"lighting\": 1}");
  EXPECT_FALSE(read_bake_lighting(dir / "number.json").ok());
  write_text(dir / "record.json", "{\"format\": \"probekit.bake_log\", \"lighting\": [1]}");
  EXPECT_FALSE(read_bake_lighting(dir / "record.json").ok());
  write_text(dir / "other.json", "[1, 2, 3]");
  EXPECT_FALSE(read_bake_lighting(dir / "other.json").ok());
  write_text(dir / "text.json", "not json \xff");
  EXPECT_FALSE(read_bake_lighting(dir / "text.json").ok());
  EXPECT_FALSE(read_bake_lighting(dir / "missing.json").ok());
}

TEST(BakeLog, ImportWarningsAreListedAndCountedByKind) {
  scene::Scene s;
  scene::Mesh room;
  room.name = "room/walls";
  room.source = "nodes[0] meshes[0].primitives[0]";
  s.meshes.push_back(room);
  s.report.warn("nodes[0] meshes[0].primitives[0]",
                "3537 degenerate triangles dropped (zero area or a repeated vertex)");
  s.report.warn("nodes[4] meshes[2].primitives[1]", "12 degenerate triangles dropped (zero area or a repeated vertex)");
  s.report.warn("animations", "animations are ignored: the scene is imported at rest");
  s.report.warn("nodes[1] meshes[0].primitives[0]", "2 zero or non-finite normals replaced by face normals");
  const std::vector<ImportWarningKind> kinds = import_warning_kinds(s.report);
  ASSERT_EQ(kinds.size(), 3u);
  EXPECT_EQ(kinds[0].kind, "# degenerate triangles dropped (zero area or a repeated vertex)");
  EXPECT_EQ(kinds[0].warnings, 2u);
  EXPECT_EQ(kinds[0].total, 3549u);
  EXPECT_EQ(kinds[1].warnings, 1u);
  EXPECT_EQ(kinds[2].total, 2u);
  EXPECT_EQ(mesh_of_warning(s, s.report.warnings[0]), "room/walls");
  EXPECT_EQ(mesh_of_warning(s, s.report.warnings[1]), "");

  BakeLogContext context;
  context.imported = &s;
  const auto j = nlohmann::json::parse(bake_log_json(BakeReport{}, BakeSettings{}, context));
  EXPECT_EQ(j["import"]["warnings"], 4);
  ASSERT_EQ(j["import"]["list"].size(), 4u);
  EXPECT_EQ(j["import"]["list"][0]["mesh"], "room/walls");
  EXPECT_FALSE(j["import"]["list"][1].contains("mesh"));
  EXPECT_EQ(j["import"]["kinds"][0]["total"], 3549);
}

}  // namespace
}  // namespace probekit::bake
