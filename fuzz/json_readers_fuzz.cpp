// libFuzzer target for the JSON readers of untrusted files: world JSON (probekit/io/world_json.h),
// volume sidecars (probekit/scene/volume_description.h), light rigs (probekit/bake/light_rig.h)
// and the bake log inside a shard part (bake_log.h, read by merge_shard_parts).
//
// Input: a selector byte (its value modulo 4 picks the reader: world, sidecar, rig, log), then
// the text. Whatever the text, no reader may crash, throw or read out of bounds, and every
// failure says why. Where a reader has a second path, the two must agree:
//  - world: parse_world_json and world_from_json over nlohmann's plain parse give the same world
//    (for text without repeated keys, which the first refuses); JSON -> world -> JSON -> world is
//    exact (the header promises it), and the written text reads back to itself;
//  - sidecar: what is accepted writes (volumes_sidecar_json) and reads back to the same text;
//  - rig: a second parse gives the same bits;
//  - log: the text travels through a shard part unchanged, and a merge that accepts it writes JSON.
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "fuzz_util.h"
#include "fuzz_worlds.h"
#include "probekit/bake/light_rig.h"
#include "probekit/bake/shard.h"
#include "probekit/io/world_json.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/scene/gltf_export.h"
#include "probekit/scene/volume_description.h"

namespace {

enum Reader { world_json = 0, sidecar = 1, light_rig = 2, bake_log = 3 };

std::vector<std::uint8_t> world_bytes(const probekit::ProbeWorld& world) {
  const auto bytes = probekit::write_probes(world);
  PROBEKIT_FUZZ_CHECK(bytes.ok());
  return *bytes;
}

void fuzz_world_json(std::string_view text) {
  probekit::io::WorldJsonReadOptions options;
  options.max_probes = 1 << 14;  // the check is under test; big worlds only slow the run
  const auto world = probekit::io::parse_world_json(text, "fuzz.json", options);
  if (!world.ok()) {
    PROBEKIT_FUZZ_CHECK(!world.error().message.empty());
    return;
  }
  PROBEKIT_FUZZ_CHECK(probekit::validate_world(*world).ok());
  const auto bytes = world_bytes(*world);
  nlohmann::json plain;
  try {
    plain = nlohmann::json::parse(text);
  } catch (const std::exception&) {
    PROBEKIT_FUZZ_CHECK(false);  // parse_world_json accepted it, so it is JSON
  }
  const auto from_json = probekit::io::world_from_json(plain, "fuzz.json", options);
  PROBEKIT_FUZZ_CHECK(from_json.ok());
  PROBEKIT_FUZZ_CHECK(world_bytes(*from_json) == bytes);

  const std::string written = probekit::io::world_to_json_text(*world);
  const auto again = probekit::io::parse_world_json(written, "written.json", options);
  PROBEKIT_FUZZ_CHECK(again.ok());
  PROBEKIT_FUZZ_CHECK(world_bytes(*again) == bytes);
  PROBEKIT_FUZZ_CHECK(probekit::io::world_to_json_text(*again) == written);
}

void fuzz_sidecar(std::string_view text) {
  using namespace probekit::scene;
  const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  const auto volumes = read_volumes_json_from_memory(bytes, "fuzz.json");
  if (!volumes.ok()) {
    PROBEKIT_FUZZ_CHECK(!volumes.error().message.empty());
    return;
  }
  for (const VolumeDescription& v : *volumes) {
    PROBEKIT_FUZZ_CHECK(v.density.x >= 1 && v.density.y >= 1 && v.density.z >= 1);
    PROBEKIT_FUZZ_CHECK(within_world_limit(v.box.centre) && within_world_limit(v.environment_capture_point));
  }
  const std::string written = volumes_sidecar_json(*volumes);
  const auto again = read_volumes_json_from_memory(
      {reinterpret_cast<const std::uint8_t*>(written.data()), written.size()}, "written.json");
  PROBEKIT_FUZZ_CHECK(again.ok());
  PROBEKIT_FUZZ_CHECK(again->size() == volumes->size());
  PROBEKIT_FUZZ_CHECK(volumes_sidecar_json(*again) == written);
}

void fuzz_light_rig(std::string_view text) {
  const auto rig = probekit::bake::parse_light_rig(text, "fuzz.json");
  const auto again = probekit::bake::parse_light_rig(text, "fuzz.json");
  PROBEKIT_FUZZ_CHECK(rig.ok() == again.ok());
  if (!rig.ok()) {
    PROBEKIT_FUZZ_CHECK(!rig.error().message.empty() && rig.error().file == "fuzz.json");
    return;
  }
  PROBEKIT_FUZZ_CHECK(std::memcmp(&*rig, &*again, sizeof *rig) == 0);
}

void fuzz_bake_log(std::string_view text) {
  using namespace probekit::bake;
  ShardPart part;
  part.shard = {0, 1};
  part.world_volumes = 1;
  part.volumes = {0};
  part.world = probekit::fuzz::small_world(1);
  part.log_json = std::string(text);
  const auto encoded = encode_shard_part(part);
  if (!encoded.ok()) {
    PROBEKIT_FUZZ_CHECK(!encoded.error().message.empty());
    return;
  }
  const auto read = read_shard_part(*encoded, "fuzz.part");
  if (!read.ok()) {
    PROBEKIT_FUZZ_CHECK(!read.error().message.empty());
    return;
  }
  PROBEKIT_FUZZ_CHECK(read->log_json == part.log_json);
  const std::vector<std::string> names = {"fuzz.part"};
  const auto merged = merge_shard_parts(std::span<const ShardPart>(&*read, 1), names, "w.probes");
  if (!merged.ok()) {
    PROBEKIT_FUZZ_CHECK(!merged.error().message.empty() && merged.error().file == "fuzz.part");
    return;
  }
  PROBEKIT_FUZZ_CHECK(nlohmann::json::accept(merged->log_json));
}

}  // namespace

void probekit::fuzz::write_seeds(SeedWriter& seeds) {
  seeds.write("world_one.json", small_world_json(1), world_json);
  seeds.write("world_two.json", small_world_json(2), world_json);
  seeds.write("world_written.json", io::world_to_json_text(small_world(2)), world_json);
  seeds.write("world_fill.json",
              R"({"format":"probekit.world","version":1,"global_probe":[[1,1,1],[0,0,0],[0,0,0],[0,0,0],[0,0,0],)"
              R"([0,0,0],[0,0,0],[0,0,0],[0,0,0]],"environment_maps":[{"path":"env.exr","capture_position":[0,1,0]}],)"
              R"("settings":{"time_averaging_half_life":0.1,"validity_fade":0.1,"global_environment_map":0},)"
              R"("volumes":[{"centre":[0,0,0],"rotation":[0,0.3827,0,0.9239],"half_extents":[2,1,1],)"
              R"("density":[3,2,2],"fade_distance":[1,0.5,0.5],"environment_map":0,)"
              R"("probes":{"fill":[[2,2,2],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]}}]})",
              world_json);
  seeds.write("sidecar.json",
              R"({"version":1,"volumes":[{"name":"hall","centre":[0,2,0],"size":[20,4,12],"spacing":1.5,"fade":1,)"
              R"("priority":1,"environment_map":true,"environment_capture_point":[0,1.5,0]},)"
              R"({"name":"stairs","centre":[12,3,-4],"half_extents":[2,3,5],"rotation":[0,0.3827,0,0.9239],)"
              R"("density":[3,5,8],"overrides":{"ambient":[{"radiance":[0.05,0.05,0.08]}],)"
              R"("directional":[{"direction":[0.3,1,0.2],"illuminance":[2,2,1.8]}],)"
              R"("spheres":[{"centre":[12,3,-4],"radius":0.2,"radiance":[30,25,20]}],)"
              R"("rectangles":[{"centre":[12,5,-4],"half_u":[1,0,0],"half_v":[0,0,0.5],"radiance":[5,5,5],)"
              R"("two_sided":false}]}}]})",
              sidecar);
  seeds.write("sidecar_overrides_string.json",
              R"({"volumes":[{"centre":[0,0,0],"half_extents":[1,1,1],"density":2,"fade":[0.5,0.25,1],)"
              R"("overrides":"{\"ambient\":[{\"radiance\":[1,1,1]}]}"}]})",
              sidecar);
  seeds.write("rig.json",
              R"({"version":1,"directional":[{"direction":[0.4,0.8,0.45],"illuminance":[3,2.9,2.7]}],)"
              R"("ambient":[{"radiance":0.1}],"hemisphere":[{"up":[0,1,0],"sky":[0.5,0.6,0.7],"ground":0.2}]})",
              light_rig);
  seeds.write("rig_empty.json", "{}", light_rig);
  seeds.write("log.json",
              R"({"format":"probekit.bake_log","version":1,"scene":"s.gltf","world":"w.probes",)"
              R"("rays":{"closest_hit":10,"occlusion":5,"total":15,"per_second":20},)"
              R"("probes":{"total":2,"captures":2},"timings":{"capture_seconds":0.5,"repair_seconds":0.25},)"
              R"("saturated_values":0,"atlases":["a.exr"],"volumes":[{"index":0,"name":"v0","probes":2}],)"
              R"("environment_maps":{"count":1,"rays":100,"seconds":0.1,"maps":[{"index":0,"volume":0}]}})",
              bake_log);
  seeds.write("log_empty.txt", "", bake_log);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % 4) {
    case world_json: fuzz_world_json(text); break;
    case sidecar: fuzz_sidecar(text); break;
    case light_rig: fuzz_light_rig(text); break;
    case bake_log: fuzz_bake_log(text); break;
  }
  return 0;
}
