// Distributed bakes (shard.h): shard specs, the assignment, shards merged in process give the
// single bake's bytes (world and maps), the part file against damaged bytes, and every refusal
// of the merge.
#include <cstring>
#include <fstream>
#include <iterator>
#include <span>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bake_test_scenes.h"
#include "probekit/bake/bake.h"
#include "probekit/bake/env_map.h"
#include "probekit/bake/shard.h"
#include "probekit/runtime/format/crc32.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/testing/shared_data.h"

namespace probekit::bake {
namespace {

using testing::finish;
namespace fs = std::filesystem;

// A room with a lamp and a block (some probes invalid and repaired, so the repair is covered).
scene::Scene room() {
  scene::Scene s = testing::lamp_room(0.3f);
  finish(s);
  return s;
}

scene::VolumeDescription volume(const std::string& name, const Vec3& centre, const Vec3& half, ProbeGridDims density,
                                bool map = false) {
  scene::VolumeDescription d = testing::grid_volume(name, centre, half, density);
  d.environment_map = map;
  return d;
}

BakeInputs inputs_for(const scene::Scene& s) {
  BakeInputs in;
  in.scene = &s;
  in.volumes = {volume("big", {0, 0, 0}, {1.5f, 1.5f, 1.5f}, {3, 3, 3}),
                volume("floor", {0, -1.5f, 0}, {1.0f, 0.3f, 1.0f}, {4, 1, 2}, true),
                volume("corner", {1.2f, 1.2f, 1.2f}, {0.4f, 0.4f, 0.4f}, {2, 2, 2}),
                volume("line", {-1.0f, 0.5f, 0}, {0.2f, 0.2f, 1.2f}, {1, 1, 5}, true)};
  return in;
}

BakeSettings fast() {
  BakeSettings s;
  s.capture.face_size = 4;
  s.capture.samples_per_texel = 1;
  s.path.max_bounces = 1;
  s.seed = 5;
  return s;
}

EnvMapBakeSettings maps() {
  EnvMapBakeSettings e;
  e.map.face_size = 4;
  e.map.samples_per_texel = 1;
  e.map.prefilter.samples = 4;
  e.global = GlobalEnvMapSource::point;
  e.global_point = {0.5f, 0.5f, 0.5f};
  e.seed = 5;
  return e;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::uint8_t> bytes_of(const ProbeWorld& w, ShEncoding e) {
  ProbesWriteOptions o;
  o.encoding = e;
  auto b = write_probes(w, o);
  EXPECT_TRUE(b.ok()) << b.error().to_string();
  return b.ok() ? *b : std::vector<std::uint8_t>{};
}

// The single bake, as probekit bake does it: bake, maps, world bytes.
std::vector<std::uint8_t> single_bake(const BakeInputs& in, const BakeSettings& settings, const EnvMapBakeSettings* env,
                                      const fs::path& world_file, ShEncoding encoding) {
  BakeSettings s = settings;
  s.keep_traced_scene = env != nullptr;
  auto r = bake(in, s);
  EXPECT_TRUE(r.ok()) << r.error().to_string();
  if (!r.ok()) return {};
  if (env != nullptr) {
    auto m = capture_environment_maps(r->traced_scene->paths(), in.volumes, r->world, world_file, *env);
    EXPECT_TRUE(m.ok()) << m.error().to_string();
  }
  return bytes_of(r->world, encoding);
}

std::vector<ShardPart> shard_parts(const BakeInputs& in, const BakeSettings& settings, const EnvMapBakeSettings* env,
                                   const fs::path& world_file, ShEncoding encoding, std::uint32_t n) {
  std::vector<ShardPart> parts;
  for (std::uint32_t i = 0; i < n; ++i) {
    ShardBakeOptions o;
    o.shard = {i, n};
    o.env = env;
    o.encoding = encoding;
    o.world_file = world_file;
    o.map_folder = world_file.parent_path();
    auto r = bake_shard(in, settings, o);
    EXPECT_TRUE(r.ok()) << r.error().to_string();
    if (!r.ok()) return {};
    // The parts of a log merge reads: the probe total and one record per volume of the part.
    std::string records;
    for (const std::uint32_t v : r->part.volumes) {
      records += (records.empty() ? "" : ", ") + ("{\"index\": " + std::to_string(v) + "}");
    }
    r->part.log_json =
        "{\"probes\": {\"total\": " + std::to_string(r->report.probes) + "}, \"volumes\": [" + records + "]}";
    parts.push_back(std::move(r->part));
  }
  return parts;
}

std::vector<std::string> names_for(std::size_t n) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < n; ++i) names.push_back("part" + std::to_string(i));
  return names;
}

TEST(Shard, ParsesSpecs) {
  const auto ok = parse_shard_spec("2/5");
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->index, 2u);
  EXPECT_EQ(ok->count, 5u);
  EXPECT_TRUE(parse_shard_spec("0/1").ok());
  EXPECT_TRUE(parse_shard_spec("0/3").ok());  // shards count from 0, like Slurm and Kubernetes indices
  for (const char* bad : {"3/3", "1/0", "0/0", "", "/", "1/", "/3", "a/b", "1/3x", "-1/3", "+1/3", " 1/3", "1.0/3",
                          "1//3", "99999999999/3", "1/5000"}) {
    const auto r = parse_shard_spec(bad);
    EXPECT_FALSE(r.ok()) << bad;
    if (!r.ok()) {
      EXPECT_NE(r.error().message.find(std::string("'") + bad + "'"), std::string::npos) << r.error().message;
    }
  }
  EXPECT_NE(parse_shard_spec("3/3").error().message.find("below the count"), std::string::npos);
}

TEST(Shard, AssignsWholeVolumesByLongestProcessingTime) {
  std::vector<scene::VolumeDescription> v;
  const std::uint64_t probes[] = {10, 40, 20, 20, 5, 30};
  for (const std::uint64_t p : probes) v.push_back(volume("v", {}, {1, 1, 1}, {static_cast<std::uint32_t>(p), 1, 1}));
  ShardCostModel m;
  m.probe_paths = 1;
  const ShardAssignment a = assign_shards(v, 3, m);
  // 40 -> 0; 30 -> 1; 20 (v2) -> 2; 20 (v3) -> 2 (loads 40, 30, 20: the least); 10 -> 1; 5 -> 0.
  ASSERT_EQ(a.volumes.size(), 3u);
  EXPECT_EQ(a.volumes[0], (std::vector<std::uint32_t>{1, 4}));
  EXPECT_EQ(a.volumes[1], (std::vector<std::uint32_t>{0, 5}));
  EXPECT_EQ(a.volumes[2], (std::vector<std::uint32_t>{2, 3}));
  EXPECT_EQ(a.cost, (std::vector<std::uint64_t>{45, 40, 40}));
  EXPECT_EQ(a.global_map_shard, -1);
  // A volume's map counts; the global map is one more job; more shards than jobs leave some empty.
  v[4].environment_map = true;
  m.volume_map_paths = 100;
  m.global_map = true;
  m.global_map_paths = 50;
  const ShardAssignment b = assign_shards(v, 8, m);
  EXPECT_EQ(b.volumes[0], (std::vector<std::uint32_t>{4}));  // 105, the largest
  EXPECT_EQ(b.global_map_shard, 1);                          // 50, the next
  std::size_t empty = 0, total = 0;
  for (const auto& s : b.volumes) {
    empty += s.empty() ? 1 : 0;
    total += s.size();
  }
  EXPECT_EQ(total, v.size());
  EXPECT_EQ(empty, 2u);  // 8 shards, 6 volumes and the global map
}

TEST(Shard, ShardsMergeToTheSingleBakesBytes) {
  probekit::testing::ScratchDir dir("probekit-shard");
  const scene::Scene s = room();
  const BakeInputs in = inputs_for(s);
  const EnvMapBakeSettings env = maps();
  fs::create_directories(dir / "single");
  fs::create_directories(dir / "sharded");
  const auto single = single_bake(in, fast(), &env, dir / "single" / "w.probes", ShEncoding::half);
  ASSERT_FALSE(single.empty());
  for (const std::uint32_t n : {1u, 3u, 6u}) {  // 6: more shards than volumes
    SCOPED_TRACE(n);
    for (const auto& e : fs::directory_iterator(dir / "sharded")) fs::remove(e.path());
    const auto parts = shard_parts(in, fast(), &env, dir / "sharded" / "w.probes", ShEncoding::half, n);
    ASSERT_EQ(parts.size(), n);
    // Round trip through the part file format, in reverse order.
    std::vector<ShardPart> read;
    for (std::size_t k = parts.size(); k-- > 0;) {
      auto bytes = encode_shard_part(parts[k]);
      ASSERT_TRUE(bytes.ok()) << bytes.error().to_string();
      auto back = read_shard_part(*bytes, "p");
      ASSERT_TRUE(back.ok()) << back.error().to_string();
      read.push_back(std::move(*back));
    }
    auto merged = merge_shard_parts(read, names_for(read.size()), "w.probes");
    ASSERT_TRUE(merged.ok()) << merged.error().to_string();
    EXPECT_EQ(merged->encoding, ShEncoding::half);
    EXPECT_TRUE(bytes_of(merged->world, merged->encoding) == single) << "the merged world differs from the single bake";
    // The maps: the same files under the same names, each written by one shard.
    for (const char* map : {"w.env0.exr", "w.env1.exr", "w.env2.exr"}) {
      ASSERT_TRUE(fs::exists(dir / "sharded" / map)) << map;
      EXPECT_TRUE(slurp(dir / "single" / map) == slurp(dir / "sharded" / map)) << map;
    }
    const auto log = nlohmann::json::parse(merged->log_json);
    EXPECT_EQ(log["shards"]["count"], n);
    EXPECT_EQ(log["probes"]["total"], 27 + 8 + 8 + 5);
  }
}

TEST(Shard, EveryShardGivesAValidPartEvenWithoutVolumes) {
  const scene::Scene s = room();
  BakeInputs in = inputs_for(s);
  in.volumes.resize(1);
  probekit::testing::ScratchDir dir("probekit-shard");
  const auto parts = shard_parts(in, fast(), nullptr, dir / "w.probes", ShEncoding::float32, 3);
  ASSERT_EQ(parts.size(), 3u);
  EXPECT_EQ(parts[0].volumes.size(), 1u);
  EXPECT_TRUE(parts[1].volumes.empty());
  auto bytes = encode_shard_part(parts[2]);
  ASSERT_TRUE(bytes.ok());
  auto back = read_shard_part(*bytes, "p2");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_TRUE(back->world.volumes.empty());
  auto merged = merge_shard_parts(parts, names_for(3), "w.probes");
  ASSERT_TRUE(merged.ok()) << merged.error().to_string();
  EXPECT_EQ(merged->world.volumes.size(), 1u);
  // A shard that bakes nothing still refuses settings the single bake would refuse.
  BakeSettings bad = fast();
  bad.capture.face_size = 0;
  ShardBakeOptions o;
  o.shard = {2, 3};
  o.world_file = dir / "w.probes";
  o.map_folder = dir.path();
  const auto refused = bake_shard(in, bad, o);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().to_string().find("face"), std::string::npos) << refused.error().to_string();
}

TEST(Shard, DamagedPartsAreRefused) {
  const scene::Scene s = room();
  const BakeInputs in = inputs_for(s);
  probekit::testing::ScratchDir dir("probekit-shard");
  auto parts = shard_parts(in, fast(), nullptr, dir / "w.probes", ShEncoding::float32, 2);
  ASSERT_EQ(parts.size(), 2u);
  parts[0].log_json = "{\"a\": 1}";
  auto bytes = encode_shard_part(parts[0]);
  ASSERT_TRUE(bytes.ok());
  // Every truncation, in a fresh allocation (ASan sees reads past the end).
  for (std::size_t n = 0; n < bytes->size(); ++n) {
    std::vector<std::uint8_t> cut(bytes->begin(), bytes->begin() + static_cast<std::ptrdiff_t>(n));
    const auto r = read_shard_part(cut, "cut.part");
    ASSERT_FALSE(r.ok()) << n;
    EXPECT_EQ(r.error().file.rfind("cut.part", 0), 0u) << r.error().to_string();
    EXPECT_EQ(r.error().kind, ErrorKind::malformed) << n;
  }
  // Every flipped byte: refused, never a crash. A changed version number (bytes 8..11) is a
  // part this probekit does not read; any other change is damage.
  for (std::size_t i = 0; i < bytes->size(); ++i) {
    std::vector<std::uint8_t> bad = *bytes;
    bad[i] ^= 0x5a;
    const auto r = read_shard_part(bad, "bad.part");
    ASSERT_FALSE(r.ok()) << i;
    EXPECT_EQ(r.error().kind, i >= 8 && i < 12 ? ErrorKind::unsupported : ErrorKind::malformed)
        << i << ": " << r.error().to_string();
  }
  // A forged header with a valid CRC still cannot point outside the file: the world's size
  // (bytes 96..103) set past the end, and the header CRC (124..127) written again to match.
  std::vector<std::uint8_t> forged = *bytes;
  forged[96] = 0xff;
  forged[101] = 0x7f;
  const std::uint32_t header_crc = crc32(std::span<const std::uint8_t>(forged).first(124));
  std::memcpy(forged.data() + 124, &header_crc, 4);  // little-endian, as the format (x86-64)
  const auto forged_read = read_shard_part(forged, "forged.part");
  ASSERT_FALSE(forged_read.ok());
  EXPECT_NE(forged_read.error().message.find("section offsets"), std::string::npos) << forged_read.error().to_string();
  std::vector<std::uint8_t> other = *bytes;
  std::memcpy(other.data(), "PKPROBES", 8);
  const auto not_part = read_shard_part(other, "world.probes");
  ASSERT_FALSE(not_part.ok());
  EXPECT_NE(not_part.error().message.find("not a probekit bake part"), std::string::npos);
  EXPECT_EQ(not_part.error().kind, ErrorKind::malformed);
  EXPECT_EQ(forged_read.error().kind, ErrorKind::malformed);
  const auto missing = read_shard_part_file(dir / "missing.part");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().kind, ErrorKind::io);
  EXPECT_EQ(missing.error().file, (dir / "missing.part").string());
}

TEST(Shard, APartOverTheSizeCapIsRefusedUnread) {
  probekit::testing::ScratchDir dir("probekit-shard");
  const auto huge = dir / "huge.part";
  { std::ofstream(huge, std::ios::binary) << "PKBAKEPT"; }
  std::filesystem::resize_file(huge, (std::uintmax_t{4} << 30) + 1);  // sparse: no disk used
  const auto r = read_shard_part_file(huge);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::limit) << r.error().to_string();
  EXPECT_EQ(r.error().file, huge.string());
}

TEST(Shard, APartThatDoesNotMatchItsWorldCannotBeWritten) {
  ShardPart part;
  part.shard = {0, 1};
  part.world_volumes = 2;
  part.volumes = {1, 0};  // not ascending
  part.world.volumes.resize(2);
  const auto r = encode_shard_part(part);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::invalid_argument) << r.error().to_string();
  EXPECT_EQ(r.error().element, "volumes");
}

TEST(Shard, MergeRefusesPartsThatDoNotMakeOneBake) {
  const scene::Scene s = room();
  const BakeInputs in = inputs_for(s);
  probekit::testing::ScratchDir dir("probekit-shard");
  const auto parts = shard_parts(in, fast(), nullptr, dir / "w.probes", ShEncoding::float32, 3);
  ASSERT_EQ(parts.size(), 3u);
  const auto refuse = [&](std::vector<ShardPart> p, std::vector<std::string> n, const std::string& file,
                          const std::string& says) {
    const auto r = merge_shard_parts(p, n, "w.probes");
    ASSERT_FALSE(r.ok()) << says;
    EXPECT_EQ(r.error().file, file) << r.error().to_string();
    EXPECT_NE(r.error().to_string().find(says), std::string::npos) << r.error().to_string();
  };
  refuse({parts[0], parts[2]}, {"a", "c"}, "a", "shard 1 of 3 missing");
  refuse({parts[0], parts[1], parts[1]}, {"a", "b", "b2"}, "b2", "like b");
  BakeSettings other = fast();
  other.seed = 6;
  const auto reseeded = shard_parts(in, other, nullptr, dir / "w.probes", ShEncoding::float32, 3);
  refuse({parts[0], reseeded[1], parts[2]}, {"a", "b", "c"}, "b", "different settings");
  const auto halves = shard_parts(in, fast(), nullptr, dir / "w.probes", ShEncoding::half, 3);
  refuse({parts[0], halves[1], parts[2]}, {"a", "b", "c"}, "b", "different settings");
  const auto renamed = shard_parts(in, fast(), nullptr, dir / "x.probes", ShEncoding::float32, 3);
  refuse({parts[0], renamed[1], parts[2]}, {"a", "b", "c"}, "b", "different settings");
  BakeInputs moved = in;
  moved.volumes[3].box.centre.x += 0.01f;
  const auto remade = shard_parts(moved, fast(), nullptr, dir / "w.probes", ShEncoding::float32, 3);
  refuse({parts[0], remade[1], parts[2]}, {"a", "b", "c"}, "b", "different volumes");
  BakeInputs lit = in;
  lit.sky = Sky::uniform({1.0f, 1.0f, 1.0f});
  const auto sky_lit = shard_parts(lit, fast(), nullptr, dir / "w.probes", ShEncoding::float32, 3);
  refuse({parts[0], sky_lit[1], parts[2]}, {"a", "b", "c"}, "b", "a different sky");
  scene::Scene repainted = room();
  repainted.materials[0].base_color_factor.r = 0.5f;
  BakeInputs on_repainted = in;
  on_repainted.scene = &repainted;
  const auto painted = shard_parts(on_repainted, fast(), nullptr, dir / "w.probes", ShEncoding::float32, 3);
  refuse({parts[0], painted[1], parts[2]}, {"a", "b", "c"}, "b", "a different scene");
  const auto two = shard_parts(in, fast(), nullptr, dir / "w.probes", ShEncoding::float32, 2);
  refuse({parts[0], parts[1], two[1]}, {"a", "b", "c"}, "c", "of 2, but a is one of 3");
  refuse({}, {}, "", "no parts");
  // Parts that agree on everything but overlap (a tampered volume table).
  std::vector<ShardPart> overlap = {parts[0], parts[1], parts[2]};
  overlap[2].volumes = overlap[1].volumes;
  overlap[2].world.volumes = overlap[1].world.volumes;
  refuse(overlap, {"a", "b", "c"}, "c", "is in two parts");
  std::vector<ShardPart> drifted = {parts[0], parts[1], parts[2]};
  drifted[1].world.global_probe.at(0, 0) += 1.0f;
  ASSERT_FALSE(drifted[1].volumes.empty());
  refuse(drifted, {"a", "b", "c"}, "b", "global probe");
  // A log that does not describe its part (damaged before its CRC was computed).
  const std::vector<ShardPart> logged = {parts[0], parts[1], parts[2]};  // their logs list their volumes
  const std::vector<std::string> abc = {"a", "b", "c"};
  ASSERT_TRUE(merge_shard_parts(logged, abc, "w.probes").ok());
  std::vector<ShardPart> unparsable = logged;
  unparsable[1].log_json.pop_back();
  refuse(unparsable, {"a", "b", "c"}, "b", "is not a JSON object");
  ASSERT_NE(logged[0].volumes, logged[2].volumes);
  std::vector<ShardPart> swapped = logged;
  swapped[2].log_json = logged[0].log_json;  // another part's records
  refuse(swapped, {"a", "b", "c"}, "c", "volume");
}

// A log's totals are summed into the merged log as integers; a damaged or hand-edited log may
// hold numbers that are no count (found by fuzz/json_readers_fuzz: UBSan, 1e+300 is outside the
// range of unsigned long in the merge). They count as 0, as values that are not numbers do.
TEST(Shard, MergeCountsNumbersThatAreNoCountAsZero) {
  const scene::Scene s = room();
  const BakeInputs in = inputs_for(s);
  probekit::testing::ScratchDir dir("probekit-shard");
  auto parts = shard_parts(in, fast(), nullptr, dir / "w.probes", ShEncoding::float32, 1);
  ASSERT_EQ(parts.size(), 1u);
  std::string records;
  for (const std::uint32_t v : parts[0].volumes) {
    records += (records.empty() ? "" : ", ") + ("{\"index\": " + std::to_string(v) + "}");
  }
  parts[0].log_json =
      "{\"rays\": {\"closest_hit\": 1e300, \"occlusion\": -1, \"total\": -1e300}, "
      "\"probes\": {\"total\": 1.8446744073709552e19, \"captures\": 7.9}, \"saturated_values\": -3, "
      "\"environment_maps\": {\"rays\": 1e300, \"maps\": []}, \"volumes\": [" +
      records + "]}";
  const auto merged = merge_shard_parts(parts, names_for(1), "w.probes");
  ASSERT_TRUE(merged.ok()) << merged.error().to_string();
  const auto log = nlohmann::json::parse(merged->log_json);
  EXPECT_EQ(log["rays"]["closest_hit"], 0u) << "damaged.part: a ray count of 1e300";
  EXPECT_EQ(log["rays"]["occlusion"], 0u) << "damaged.part: a negative ray count";
  EXPECT_EQ(log["rays"]["total"], 0u);
  EXPECT_EQ(log["probes"]["total"], 0u) << "damaged.part: a probe count of 2^64";
  EXPECT_EQ(log["probes"]["captures"], 7u);
  EXPECT_EQ(log["saturated_values"], 0u);
  EXPECT_EQ(log["environment_maps"]["rays"], 0u);
  EXPECT_EQ(log["shards"]["parts"][0]["rays"], 0u);
}

}  // namespace
}  // namespace probekit::bake
