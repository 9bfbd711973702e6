// probekit bake through the real program, on a small glTF written by the test: a closed
// emissive box with a probe volume in a node's extras. Usage and input errors, the outputs
// (world, log, atlas), failures that leave earlier output alone, and Ctrl-C.
#include <chrono>
#include <cstring>
#include <fstream>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli_runner.h"
#include "probekit/bake/env_map.h"
#include "probekit/io/environment_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/format/probes_file.h"

namespace probekit::cli::test {
namespace {

namespace fs = std::filesystem;

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = bytes[i];
    const std::uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const std::uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

// A closed 2 m box, faces pointing in, grey and emissive, and a volume node (a unit cube
// scaled to half a metre) with a density of `density` per axis in its extras.
std::string box_gltf(int density, bool environment_map = false) {
  std::vector<float> positions;
  for (int i = 0; i < 8; ++i) {
    positions.push_back((i & 1) ? 1.0f : -1.0f);
    positions.push_back((i & 2) ? 1.0f : -1.0f);
    positions.push_back((i & 4) ? 1.0f : -1.0f);
  }
  std::vector<std::uint16_t> indices;
  // Each face: the four corners with one coordinate fixed; two triangles wound so that their
  // normal points to the box's inside.
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      std::vector<int> corner;
      for (int i = 0; i < 8; ++i) {
        if (((i >> axis) & 1) == side) corner.push_back(i);
      }
      const int quad[4] = {corner[0], corner[1], corner[3], corner[2]};  // around the face
      const auto p = [&](int v) {
        return std::array<float, 3>{positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
      };
      const auto a = p(quad[0]), b = p(quad[1]), c = p(quad[2]);
      const float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const float e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      const float n_axis = axis == 0 ? e1[1] * e2[2] - e1[2] * e2[1]
                                     : (axis == 1 ? e1[2] * e2[0] - e1[0] * e2[2] : e1[0] * e2[1] - e1[1] * e2[0]);
      const bool inward = side == 0 ? n_axis > 0.0f : n_axis < 0.0f;
      const int order[6] = {0, 1, 2, 0, 2, 3};
      const int flipped[6] = {0, 2, 1, 0, 3, 2};
      for (int k = 0; k < 6; ++k) indices.push_back(static_cast<std::uint16_t>(quad[(inward ? order : flipped)[k]]));
    }
  }
  std::vector<std::uint8_t> buffer(positions.size() * 4 + indices.size() * 2);
  std::memcpy(buffer.data(), positions.data(), positions.size() * 4);
  std::memcpy(buffer.data() + positions.size() * 4, indices.data(), indices.size() * 2);
  nlohmann::json g;
  g["asset"] = {{"version", "2.0"}};
  g["extensionsUsed"] = {"KHR_materials_emissive_strength"};
  g["scene"] = 0;
  g["scenes"] = {{{"nodes", {0, 1}}}};
  g["nodes"] = {{{"name", "room"}, {"mesh", 0}},
                {{"name", "probes"},
                 {"scale", {0.5, 0.5, 0.5}},
                 {"extras",
                  {{"probekit_volume", true},
                   {"probekit_density", {density, density, density}},
                   {"probekit_environment_map", environment_map}}}}};
  g["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"material", 0}}}}}};
  g["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1.0}}}},
                     {"emissiveFactor", {1.0, 1.0, 1.0}},
                     {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 2.0}}}}}}};
  g["buffers"] = {{{"byteLength", buffer.size()}, {"uri", "data:application/octet-stream;base64," + base64(buffer)}}};
  g["bufferViews"] = {
      {{"buffer", 0}, {"byteOffset", 0}, {"byteLength", positions.size() * 4}, {"target", 34962}},
      {{"buffer", 0}, {"byteOffset", positions.size() * 4}, {"byteLength", indices.size() * 2}, {"target", 34963}}};
  g["accessors"] = {{{"bufferView", 0},
                     {"componentType", 5126},
                     {"count", 8},
                     {"type", "VEC3"},
                     {"min", {-1.0, -1.0, -1.0}},
                     {"max", {1.0, 1.0, 1.0}}},
                    {{"bufferView", 1}, {"componentType", 5123}, {"count", indices.size()}, {"type", "SCALAR"}}};
  return g.dump();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

const std::vector<std::string> kFast = {"--face-size", "4",    "--samples",     "1", "--bounces",        "1",
                                        "--progress",  "none", "--envmap-size", "8", "--envmap-samples", "1"};

std::vector<std::string> args(std::vector<std::string> a, bool fast = true) {
  if (fast) a.insert(a.end(), kFast.begin(), kFast.end());
  return a;
}

TEST(CliBake, HelpExplainsEveryOption) {
  const RunResult r = run_probekit({"bake", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--volumes",       "--sky",
                             "--face-size",     "--samples",
                             "--bounces",       "--seed",
                             "--threads",       "--encoding",
                             "--memory-limit",  "--atlas",
                             "--log",           "--global",
                             "--indirect-only", "--backface-threshold",
                             "--reach",         "--max-relocation",
                             "--progress",      "--global-envmap",
                             "--envmap-size",   "--envmap-samples",
                             "--no-envmaps"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  }
  EXPECT_NE(r.out.find("default"), std::string::npos);
}

TEST(CliBake, BakesAWorldWithLogAndAtlas) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(2));
  const fs::path world = dir / "box.probes";
  const RunResult r = run_probekit(args({"bake", (dir / "box.gltf").string(), "-o", world.string(), "--atlas",
                                         dir.path().string(), "--encoding", "half"}));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("baked 8 probes"), std::string::npos) << r.out;
  auto w = read_probes_file(world);
  ASSERT_TRUE(w.ok()) << w.error().to_string();
  ASSERT_EQ(w->volumes.size(), 1u);
  EXPECT_EQ(w->volumes[0].probe_count(), 8u);
  EXPECT_EQ(w->volumes[0].name, "probes");
  // A furnace: every wall emits 2 and reflects half; one bounce gives 3 everywhere, so
  // c0 = 2 sqrt(pi) 3. (The tiny capture is noisy: 24 paths a probe, so 25 %.)
  for (const auto& p : w->volumes[0].probes)
    EXPECT_NEAR(p.ch[0][0] / (2.0f * std::sqrt(3.14159265f) * 3.0f), 1.0f, 0.25f);
  const fs::path log = dir / "box.bake.json";
  ASSERT_TRUE(fs::exists(log));
  const auto j = nlohmann::json::parse(slurp(log));
  EXPECT_EQ(j["format"], "probekit.bake_log");
  EXPECT_EQ(j["encoding"], "half");
  EXPECT_EQ(j["probes"]["total"], 8);
  EXPECT_GT(j["rays"]["per_second"].get<double>(), 0.0);
  EXPECT_EQ(j["volumes"][0]["invalid"]["total"], 0);
  ASSERT_EQ(j["atlases"].size(), 1u);
  EXPECT_TRUE(fs::exists(j["atlases"][0].get<std::string>()));
}

TEST(CliBake, WritesEnvironmentMapsTheWorldReferences) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(2, true));
  const fs::path world = dir / "box.probes";
  const RunResult r = run_probekit(args({"bake", (dir / "box.gltf").string(), "-o", world.string()}));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  auto w = read_probes_file(world);
  ASSERT_TRUE(w.ok()) << w.error().to_string();
  // The volume's map first, the global (sky) map last; references relative to the world's folder.
  // Their names carry the bake's tag (eight hex digits of its fingerprint), the same for both.
  ASSERT_EQ(w->environment_maps.size(), 2u);
  const std::string map0 = w->environment_maps[0].path, map1 = w->environment_maps[1].path;
  EXPECT_TRUE(std::regex_match(map0, std::regex(R"(box\.env0\.[0-9a-f]{8}\.exr)"))) << map0;
  EXPECT_EQ(map1, "box.env1" + map0.substr(8));
  EXPECT_EQ(w->volumes[0].environment_map, 0);
  EXPECT_EQ(w->settings.global_environment_map, 1);
  EXPECT_NEAR(w->environment_maps[0].capture_position.x, 0.0f, 1e-6f);
  // The maps read back as 8, 4, 2, 1 cube chains. Inside the furnace every direction sees
  // radiance 3 (emission 2 plus one bounce of half of it) on every level; the sky is black.
  const auto room = bake::read_environment_map_exr(dir / map0);
  ASSERT_TRUE(room.ok()) << room.error().to_string();
  ASSERT_EQ(room->size(), 4u);
  EXPECT_EQ((*room)[0].face_size(), 8);
  for (const auto& level : *room) {
    double sum = 0.0;
    for (const float v : level.image.pixels) sum += v;
    EXPECT_NEAR(sum / static_cast<double>(level.image.pixels.size()), 3.0, 0.5);
  }
  const auto sky = bake::read_environment_map_exr(dir / map1);
  ASSERT_TRUE(sky.ok()) << sky.error().to_string();
  for (const float v : (*sky)[0].image.pixels) EXPECT_EQ(v, 0.0f);
  // The log lists them; the summary names them.
  const auto j = nlohmann::json::parse(slurp(dir / "box.bake.json"));
  ASSERT_TRUE(j["environment_maps"].is_object()) << j.dump(2);
  EXPECT_EQ(j["environment_maps"]["count"], 2);
  EXPECT_EQ(j["environment_maps"]["settings"]["face_size"], 8);
  EXPECT_EQ(j["environment_maps"]["settings"]["global"], "sky");
  const auto& maps = j["environment_maps"]["maps"];
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_EQ(maps[0]["volume"], 0);
  EXPECT_EQ(maps[0]["name"], "probes");
  EXPECT_EQ(maps[0]["reference"], map0);
  EXPECT_EQ(fs::path(maps[0]["file"].get<std::string>()), dir / map0);
  EXPECT_GT(maps[0]["rays"].get<std::uint64_t>(), 0u);
  EXPECT_TRUE(maps[1]["volume"].is_null());
  EXPECT_EQ(maps[1]["rays"], 0);  // the sky map traces nothing
  EXPECT_NE(r.out.find("environment maps: 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(map0 + ": volume 0 'probes'"), std::string::npos) << r.out;
  // Nothing of the staging folder is left.
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
  }
}

// A bake with other inputs gives its maps other names, so no map the previous world names is
// replaced before the new world is in place (a crash between the renames leaves each world with
// its own maps); once it is, the previous bake's maps are removed. The same bake again gives the
// same names.
TEST(CliBake, ANewBakeNeverReplacesTheMapsTheOldWorldNames) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(2, true));
  const fs::path world = dir / "box.probes";
  const auto bake_with_seed = [&](const char* seed) {
    EXPECT_EQ(run_probekit(args({"bake", (dir / "box.gltf").string(), "-o", world.string(), "--seed", seed})).exit_code,
              0);
    const auto baked = read_probes_file(world);
    std::set<std::string> names;
    if (!baked.ok()) return names;
    for (const EnvironmentMap& m : baked->environment_maps) names.insert(m.path);
    return names;
  };
  const auto maps_on_disk = [&] {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir.path())) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("box.env", 0) == 0) names.insert(name);
    }
    return names;
  };
  const std::set<std::string> first = bake_with_seed("1");
  ASSERT_EQ(first.size(), 2u);
  const std::set<std::string> second = bake_with_seed("2");
  ASSERT_EQ(second.size(), 2u);
  for (const std::string& name : second) EXPECT_EQ(first.count(name), 0u) << name;
  EXPECT_EQ(maps_on_disk(), second);  // the first bake's maps are gone
  EXPECT_EQ(bake_with_seed("2"), second);
  EXPECT_EQ(maps_on_disk(), second);
  // Without maps, none is named and none is left.
  ASSERT_EQ(run_probekit(args({"bake", (dir / "box.gltf").string(), "-o", world.string(), "--no-envmaps"})).exit_code,
            0);
  EXPECT_TRUE(maps_on_disk().empty());
}

TEST(CliBake, EnvironmentMapOptions) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(2, true));
  const std::string scene = (dir / "box.gltf").string();
  {  // --no-envmaps: none at all, and the log says so.
    const RunResult r = run_probekit(args({"bake", scene, "-o", (dir / "a.probes").string(), "--no-envmaps"}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto w = read_probes_file(dir / "a.probes");
    ASSERT_TRUE(w.ok());
    EXPECT_TRUE(w->environment_maps.empty());
    EXPECT_EQ(w->volumes[0].environment_map, kNoEnvironmentMap);
    for (const auto& entry : fs::directory_iterator(dir.path())) {
      EXPECT_NE(entry.path().filename().string().rfind("a.env", 0), 0u) << entry.path();
    }
    EXPECT_TRUE(nlohmann::json::parse(slurp(dir / "a.bake.json"))["environment_maps"].is_null());
  }
  {  // A global map captured at a point, the volume's map, no other.
    const RunResult r =
        run_probekit(args({"bake", scene, "-o", (dir / "b.probes").string(), "--global-envmap", "point:0.1,0.2,0.3"}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto w = read_probes_file(dir / "b.probes");
    ASSERT_TRUE(w.ok());
    ASSERT_EQ(w->environment_maps.size(), 2u);
    EXPECT_NEAR(w->environment_maps[1].capture_position.z, 0.3f, 1e-6f);
    const auto j = nlohmann::json::parse(slurp(dir / "b.bake.json"));
    EXPECT_GT(j["environment_maps"]["maps"][1]["rays"].get<std::uint64_t>(), 0u);  // traced, unlike the sky
  }
  {  // --global-envmap none with a volume that asks for none: no maps.
    write_text(dir / "plain.gltf", box_gltf(2, false));
    const RunResult r = run_probekit(
        args({"bake", (dir / "plain.gltf").string(), "-o", (dir / "c.probes").string(), "--global-envmap", "none"}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto w = read_probes_file(dir / "c.probes");
    ASSERT_TRUE(w.ok());
    EXPECT_TRUE(w->environment_maps.empty());
    EXPECT_EQ(w->settings.global_environment_map, kNoEnvironmentMap);
  }
}

TEST(CliBake, AFailedEnvironmentMapWriteLeavesNoWorld) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(2, true));
  const fs::path world = dir / "box.probes";
  // The names this bake gives its maps, from a first run (the same inputs give the same names).
  ASSERT_EQ(run_probekit(args({"bake", (dir / "box.gltf").string(), "-o", world.string()})).exit_code, 0);
  const std::vector<EnvironmentMap> maps = read_probes_file(world)->environment_maps;
  ASSERT_EQ(maps.size(), 2u);
  for (const char* name : {"box.probes", "box.bake.json"}) fs::remove(dir / name);
  for (const EnvironmentMap& m : maps) fs::remove(dir / m.path);
  write_text(world, "an earlier world");
  // A folder where the first map should go: the map cannot be put in place.
  fs::create_directories(dir / maps[0].path / "in-the-way");
  const RunResult r = run_probekit(args({"bake", (dir / "box.gltf").string(), "-o", world.string()}));
  EXPECT_EQ(r.exit_code, 3) << r.err << r.out;  // an i/o error: the map could not be moved into place
  EXPECT_NE(r.err.find("probekit: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(maps[0].path), std::string::npos) << r.err;
  EXPECT_EQ(slurp(world), "an earlier world");
  EXPECT_FALSE(fs::exists(dir / "box.bake.json"));
  EXPECT_FALSE(fs::exists(dir / maps[1].path));
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_NE(entry.path().filename().string().front(), '.') << "staging left behind: " << entry.path();
  }
}

TEST(CliBake, ASceneWithoutVolumesBakesTheGlobalProbeOnly) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(2));
  const fs::path world = dir / "box.probes";
  const RunResult r =
      run_probekit(args({"bake", (dir / "box.gltf").string(), "-o", world.string(), "--no-scene-volumes"}));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("no probe volumes: the world holds the global probe only"), std::string::npos) << r.out;
  auto w = read_probes_file(world);
  ASSERT_TRUE(w.ok()) << w.error().to_string();
  EXPECT_TRUE(w->volumes.empty());
}

TEST(CliBake, ASceneNothingLightsIsRefusedNamingTheSkyChoices) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  // The box without its emission: no lights, no emissive surface, no sky in the scene.
  nlohmann::json g = nlohmann::json::parse(box_gltf(2));
  g["materials"][0].erase("emissiveFactor");
  write_text(dir / "dark.gltf", g.dump());
  const std::string out = (dir / "dark.probes").string();
  for (const char* sky : {"auto", "none"}) {
    const RunResult r = run_probekit(args({"bake", (dir / "dark.gltf").string(), "-o", out, "--sky", sky}));
    EXPECT_EQ(r.exit_code, 1) << sky;
    EXPECT_EQ(r.err.rfind("probekit: error: " + (dir / "dark.gltf").string() + ": nothing lights the scene", 0), 0u)
        << r.err;
    EXPECT_NE(r.err.find("--sky analytic"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--sky FILE.exr"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(out));
  const RunResult lit = run_probekit(args({"bake", (dir / "dark.gltf").string(), "-o", out, "--sky", "analytic"}));
  EXPECT_EQ(lit.exit_code, 0) << lit.err;
}

TEST(CliBake, TheLogRecordsTheLightAndTheImportWarnings) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(2));
  const fs::path world = dir / "box.probes";
  const RunResult r = run_probekit(args({"bake", (dir / "box.gltf").string(), "-o", world.string(), "--sky", "analytic",
                                         "--sun-elevation", "20", "--sky-intensity", "0.5"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(dir / "box.bake.json"));
  EXPECT_EQ(j["lighting"]["sky"], "analytic");
  EXPECT_EQ(j["lighting"]["sun_elevation_degrees"], 20.0);
  EXPECT_EQ(j["lighting"]["sky_intensity"], 0.5);
  EXPECT_EQ(j["lighting"]["bounces"], 1);
  EXPECT_EQ(j["import"]["warnings"], 0);
}

TEST(CliBake, UsageErrorsExitTwo) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(2));
  const std::string scene = (dir / "box.gltf").string();
  const std::string out = (dir / "o.probes").string();
  for (const auto& a : std::vector<std::vector<std::string>>{
           {"bake", scene},                                        // no -o
           {"bake", scene, "-o", out, "--face-size", "0"},         // out of range
           {"bake", scene, "-o", out, "--encoding", "float16"},    // unknown encoding
           {"bake", scene, "-o", out, "--memory-limit", "lots"},   // not a size
           {"bake", scene, "-o", out, "--global", "moon"},         // unknown source
           {"bake", scene, "-o", out, "--global", "point:1,2"},    // two numbers
           {"bake", scene, "-o", out, "--envmap-size", "48"},      // not a power of two
           {"bake", scene, "-o", out, "--global-envmap", "moon"},  // unknown source
           {"bake", scene, "-o", out, "--global-envmap", "point:1,x,2"},
       }) {
    const RunResult r = run_probekit(a);
    EXPECT_EQ(r.exit_code, 2) << a.back() << ": " << r.err;
    EXPECT_NE(r.err.find("probekit: usage:"), std::string::npos) << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliBake, InputErrorsNameTheFileAndExitByKind) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  const std::string out = (dir / "o.probes").string();
  write_text(dir / "broken.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
  write_text(dir / "empty.gltf", "{\"asset\": {\"version\": \"2.0\"}}");
  write_text(dir / "bad_volumes.json", "{\"volumes\": [{\"centre\": [0, 0]}]}");
  write_text(dir / "box.gltf", box_gltf(2));
  write_text(dir / "twice_volumes.json",
             R"({"volumes": [{"centre": [0, 0, 0], "half_extents": [1, 1, 1], "spacing": 1, "spacing": 0.01}]})");
  write_text(dir / "twice_rig.json", R"({"ambient": [{"radiance": [1, 1, 1], "radiance": [9, 9, 9]}]})");
  struct Case {
    std::vector<std::string> args;
    std::string names;
    int exit_code = 1;  // bad data; 3 for a file that cannot be read
  };
  const Case cases[] = {
      {{"bake", (dir / "missing.gltf").string(), "-o", out}, "missing.gltf", 3},
      {{"bake", (dir / "broken.gltf").string(), "-o", out}, "broken.gltf"},
      {{"bake", (dir / "empty.gltf").string(), "-o", out}, "nothing lights the scene"},
      {{"bake", (dir / "box.gltf").string(), "-o", out, "--volumes", (dir / "bad_volumes.json").string()},
       "bad_volumes.json"},
      {{"bake", (dir / "box.gltf").string(), "-o", out, "--sky", (dir / "nosky.exr").string()}, "nosky.exr", 3},
      {{"bake", (dir / "box.gltf").string(), "-o", (dir / "nofolder" / "o.probes").string()}, "does not exist"},
      {{"bake", (dir / "box.gltf").string(), "-o", out, "--memory-limit", "1K"}, "memory: the bake needs about"},
      // A key twice in one object: the file and the member are named.
      {{"bake", (dir / "box.gltf").string(), "-o", out, "--volumes", (dir / "twice_volumes.json").string()},
       "twice_volumes.json: volumes[0].spacing: duplicate key 'spacing'"},
      {{"bake", (dir / "box.gltf").string(), "-o", out, "--global", "rig:" + (dir / "twice_rig.json").string()},
       "twice_rig.json: ambient[0].radiance: duplicate key 'radiance'"},
  };
  for (const Case& c : cases) {
    const RunResult r = run_probekit(args(c.args));
    EXPECT_EQ(r.exit_code, c.exit_code) << c.names << ": " << r.err;
    EXPECT_NE(r.err.find("probekit: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliBake, AFailedBakeLeavesEarlierOutputUntouched) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(2));
  const fs::path world = dir / "box.probes";
  write_text(world, "an earlier world");
  const RunResult r =
      run_probekit(args({"bake", (dir / "box.gltf").string(), "-o", world.string(), "--memory-limit", "2K"}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(slurp(world), "an earlier world");
  EXPECT_FALSE(fs::exists(dir / "box.bake.json"));
}

// Ctrl-C, and what schedulers and closing terminals send: each stops the bake cleanly.
class CliBakeCancel : public ::testing::TestWithParam<int> {};

TEST_P(CliBakeCancel, StopsCleanlyAndWritesNothing) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(12));  // 1728 probes at 6 x 64^2 x 4 paths: minutes of work
  const fs::path world = dir / "box.probes";
  write_text(world, "an earlier world");
  const std::string out = (dir / "stdout").string(), err = (dir / "stderr").string();
  const pid_t pid = spawn_probekit({"bake", (dir / "box.gltf").string(), "-o", world.string(), "--face-size", "64",
                                    "--samples", "4", "--progress", "lines"},
                                   out, err);
  ASSERT_GT(pid, 0);
  // The plan line is printed once the SIGINT handler is in place; interrupt a little later,
  // half way through the first probes.
  const auto start = std::chrono::steady_clock::now();
  while (slurp(out).find("memory estimate") == std::string::npos &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, GetParam());
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << GetParam() << " instead of stopping: " << slurp(err);
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(err);
  EXPECT_NE(slurp(err).find("cancelled"), std::string::npos);
  EXPECT_EQ(slurp(world), "an earlier world");
  EXPECT_FALSE(fs::exists(dir / "box.bake.json"));
  // No temporary files left beside the outputs.
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == "box.gltf" || name == "box.probes" || name == "stdout" || name == "stderr") << name;
  }
}

INSTANTIATE_TEST_SUITE_P(Signals, CliBakeCancel, ::testing::Values(SIGINT, SIGTERM, SIGHUP),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return std::string(p.param == SIGINT ? "SIGINT" : p.param == SIGTERM ? "SIGTERM" : "SIGHUP");
                         });

// The --sky image counts against --memory-limit from its header, before its pixels are decoded.
TEST(CliBake, ASkyImageOverTheMemoryLimitIsRefusedFromItsHeader) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(2));
  io::EnvironmentImage sky{io::EnvironmentLayout::latlong, io::ImageRgb(1024, 512)};  // 6 MiB as float RGB
  const fs::path exr = dir / "sky.exr";
  ASSERT_TRUE(io::write_environment_exr(exr, sky, {}).ok());
  const auto r = run_probekit({"bake", (dir / "box.gltf").string(), "-o", (dir / "w.probes").string(), "--sky",
                               exr.string(), "--memory-limit", "4M"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(exr.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--memory-limit 4.0 MiB leaves room for 349525 pixels"), std::string::npos) << r.err;
}

// Two bakes to one -o: the second fails at once, naming the first, and the first goes on; once
// it is gone the output is free again, and no lock file is left beside it.
TEST(CliBake, ASecondBakeToTheSameOutputFailsAtOnce) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(12));
  write_text(dir / "small.gltf", box_gltf(2));
  const fs::path world = dir / "box.probes";
  const std::string out = (dir / "stdout").string(), err = (dir / "stderr").string();
  const pid_t first = spawn_probekit(
      {"bake", (dir / "box.gltf").string(), "-o", world.string(), "--face-size", "64", "--samples", "4"}, out, err);
  ASSERT_GT(first, 0);
  const auto start = std::chrono::steady_clock::now();
  while (slurp(out).find("memory estimate") == std::string::npos &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto second = run_probekit({"bake", (dir / "small.gltf").string(), "-o", world.string(), "--face-size", "4",
                                    "--samples", "1", "--no-envmaps"});
  EXPECT_EQ(second.exit_code, 3) << second.err;
  EXPECT_NE(second.err.find("is being written by process " + std::to_string(first)), std::string::npos) << second.err;
  EXPECT_EQ(second.out.find("baking"), std::string::npos) << "refused before its bake";
  kill(first, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(first, &status, 0), first);
  const auto third = run_probekit({"bake", (dir / "small.gltf").string(), "-o", world.string(), "--face-size", "4",
                                   "--samples", "1", "--no-envmaps"});
  EXPECT_EQ(third.exit_code, 0) << third.err;
  EXPECT_FALSE(fs::exists(dir / ".box.probes.lock"));
}

// A folder that refuses new files is found before the bake, not after it (/sys refuses even
// root; a read-only folder refuses everyone else).
TEST(CliBake, AnOutputFolderThatRefusesFilesIsFoundBeforeTheBake) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(2));
  std::vector<fs::path> refusing = {"/sys/w.probes"};
  if (geteuid() != 0) {
    fs::create_directories(dir / "ro");
    fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    refusing.push_back(dir / "ro" / "w.probes");
  }
  for (const fs::path& world : refusing) {
    const auto r = run_probekit({"bake", (dir / "box.gltf").string(), "-o", world.string()});
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_NE(r.err.find("refuses new files"), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("baking"), std::string::npos) << world;
  }
  if (geteuid() != 0) fs::permissions(dir / "ro", fs::perms::owner_all);
}

// File names are bytes: a scene and a world whose names are not UTF-8 (Latin-1 here) bake, and
// the log, which is JSON, shows the bytes it cannot hold as U+FFFD.
TEST(CliBake, FileNamesThatAreNotUtf8Bake) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  const fs::path scene = dir / "caf\xe9.gltf", world = dir / "w\xe9.probes";
  write_text(scene, box_gltf(2, true));
  const auto r = run_probekit(
      {"bake", scene.string(), "-o", world.string(), "--face-size", "4", "--samples", "1", "--envmap-size", "4"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(world));
  const nlohmann::json log = nlohmann::json::parse(slurp(dir / "w\xe9.bake.json"));
  EXPECT_NE(log.dump().find("caf\xef\xbf\xbd.gltf"), std::string::npos) << log.dump();
  const auto baked = read_probes_file(world);
  ASSERT_TRUE(baked.ok());
  ASSERT_FALSE(baked->environment_maps.empty());
  EXPECT_EQ(baked->environment_maps[0].path.rfind("w\xe9.env0.", 0), 0u);
  EXPECT_TRUE(fs::exists(dir / baked->environment_maps[0].path));
}

TEST(CliBake, CtrlCDuringEnvironmentMapsWritesNothing) {
  probekit::testing::ScratchDir dir("probekit-cli-bake");
  write_text(dir / "box.gltf", box_gltf(2, true));
  const fs::path world = dir / "box.probes";
  write_text(world, "an earlier world");
  write_text(dir / "box.env0.exr", "an earlier map");
  const std::string out = (dir / "stdout").string(), err = (dir / "stderr").string();
  // Eight probes, then a 64^2 x 6 x 64-path map: the interrupt lands while it is captured, and
  // the bake stops before the global map.
  const pid_t pid =
      spawn_probekit({"bake", (dir / "box.gltf").string(), "-o", world.string(), "--face-size", "4", "--samples", "1",
                      "--bounces", "1", "--envmap-size", "64", "--envmap-samples", "64", "--progress", "lines"},
                     out, err);
  ASSERT_GT(pid, 0);
  const auto start = std::chrono::steady_clock::now();
  while (slurp(err).find("capturing environment maps") == std::string::npos &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << slurp(err);
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(err) << slurp(out);
  EXPECT_EQ(slurp(world), "an earlier world");
  EXPECT_EQ(slurp(dir / "box.env0.exr"), "an earlier map");
  EXPECT_FALSE(fs::exists(dir / "box.env1.exr"));
  EXPECT_FALSE(fs::exists(dir / "box.bake.json"));
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == "box.gltf" || name == "box.probes" || name == "box.env0.exr" || name == "stdout" ||
                name == "stderr")
        << name;
  }
}

}  // namespace
}  // namespace probekit::cli::test
