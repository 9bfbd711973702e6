// libFuzzer target for the shard part reader (probekit/bake/shard.h: read_shard_part, the
// format of docs/shard-part-format.md) and the merge of what it accepts.
//
// Input: a mode byte, then the part file. With bit 0 of the mode set, the header's file size
// and both CRCs are rewritten to match the bytes before reading, so that mutations get past
// the CRCs to the structural checks (the CRCs themselves are fuzzed with the bit clear).
// Whatever the bytes, neither the reader nor the merge may crash or read out of bounds. An
// accepted part must encode again and read back to the same part (header fields, volume table,
// world bytes, log), and a part of a one-shard bake must merge, alone, into a world that passes
// validation, with a log that is JSON.
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fuzz_util.h"
#include "fuzz_worlds.h"
#include "probekit/bake/shard.h"
#include "probekit/runtime/format/crc32.h"
#include "probekit/runtime/format/probes_file.h"

namespace {

using probekit::bake::ShardPart;

constexpr std::size_t kHeaderBytes = 128;

void put_u32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

void fix_size_and_crcs(std::vector<std::uint8_t>& b) {
  if (b.size() < kHeaderBytes) return;
  put_u64(b, 16, b.size());
  put_u32(b, 120, probekit::crc32(std::span<const std::uint8_t>(b).subspan(kHeaderBytes)));
  put_u32(b, 124, probekit::crc32(std::span<const std::uint8_t>(b).first(124)));
}

std::vector<std::uint8_t> world_bytes(const probekit::ProbeWorld& world) {
  const auto bytes = probekit::write_probes(world);
  PROBEKIT_FUZZ_CHECK(bytes.ok());
  return *bytes;
}

bool same_part(const ShardPart& a, const ShardPart& b) {
  return a.shard.index == b.shard.index && a.shard.count == b.shard.count && a.world_volumes == b.world_volumes &&
         a.volumes == b.volumes && a.fingerprint.scene == b.fingerprint.scene &&
         a.fingerprint.volumes == b.fingerprint.volumes && a.fingerprint.sky == b.fingerprint.sky &&
         a.fingerprint.settings == b.fingerprint.settings && a.encoding == b.encoding &&
         a.writes_global_map == b.writes_global_map && a.log_json == b.log_json &&
         world_bytes(a.world) == world_bytes(b.world);
}

// A part of shard `index` of `count` holding the given world volumes of `total`.
ShardPart make_part(std::uint32_t index, std::uint32_t count, std::uint32_t total, std::vector<std::uint32_t> volumes,
                    bool with_log) {
  ShardPart part;
  part.shard = {index, count};
  part.world_volumes = total;
  part.world = probekit::fuzz::small_world(static_cast<int>(volumes.size()));
  part.volumes = std::move(volumes);
  part.fingerprint = {0x1234, 0x5678, 0x9abc, 0xdef0};
  if (with_log) {
    nlohmann::ordered_json log = {{"format", "probekit.bake_log"}, {"version", 1}, {"world", "w.probes"}};
    log["rays"] = {{"closest_hit", 10}, {"occlusion", 5}, {"total", 15}};
    log["probes"] = {{"total", 2 * part.volumes.size()}, {"captures", 2}};
    log["timings"] = {{"capture_seconds", 0.5}, {"repair_seconds", 0.25}};
    log["volumes"] = nlohmann::ordered_json::array();
    for (const std::uint32_t v : part.volumes) log["volumes"].push_back({{"index", v}, {"name", "v"}, {"probes", 2}});
    part.log_json = log.dump(2) + "\n";
  }
  return part;
}

}  // namespace

void probekit::fuzz::write_seeds(SeedWriter& seeds) {
  const struct {
    const char* name;
    ShardPart part;
  } cases[] = {
      {"one_shard", make_part(0, 1, 2, {0, 1}, true)},
      {"second_of_two", make_part(1, 2, 3, {1}, true)},
      {"empty_shard", make_part(2, 3, 2, {}, true)},
      {"no_log", make_part(0, 1, 1, {0}, false)},
  };
  for (const auto& c : cases) {
    const auto bytes = bake::encode_shard_part(c.part);
    PROBEKIT_FUZZ_CHECK(bytes.ok());
    seeds.write(std::string(c.name) + ".fixed.part", *bytes, 1);
    seeds.write(std::string(c.name) + ".part", *bytes, 0);
  }
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace probekit::bake;
  if (size == 0) return 0;
  std::vector<std::uint8_t> bytes(data + 1, data + size);
  if ((data[0] & 1u) != 0) fix_size_and_crcs(bytes);
  const auto part = read_shard_part(bytes, "fuzz.part");
  if (!part.ok()) {
    PROBEKIT_FUZZ_CHECK(!part.error().message.empty());
    PROBEKIT_FUZZ_CHECK(part.error().file.starts_with("fuzz.part"));  // errors name the part (and section)
    return 0;
  }
  PROBEKIT_FUZZ_CHECK(part->volumes.size() == part->world.volumes.size());
  const auto encoded = encode_shard_part(*part);
  PROBEKIT_FUZZ_CHECK(encoded.ok());
  const auto again = read_shard_part(*encoded, "rewritten.part");
  PROBEKIT_FUZZ_CHECK(again.ok());
  PROBEKIT_FUZZ_CHECK(same_part(*part, *again));

  const std::vector<std::string> names = {"fuzz.part"};
  const auto merged = merge_shard_parts(std::span<const ShardPart>(&*part, 1), names, "w.probes");
  if (!merged.ok()) {
    PROBEKIT_FUZZ_CHECK(!merged.error().message.empty());
    return 0;
  }
  PROBEKIT_FUZZ_CHECK(part->shard.count == 1);
  PROBEKIT_FUZZ_CHECK(probekit::validate_world(merged->world).ok());
  PROBEKIT_FUZZ_CHECK(merged->world.volumes.size() == part->world_volumes);
  PROBEKIT_FUZZ_CHECK(nlohmann::json::accept(merged->log_json));
  return 0;
}
