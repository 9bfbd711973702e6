// Distributed bakes: one bake split into N shards that separate processes (machines, job-array
// tasks) bake independently, and a merge that joins their part files into the world the single
// process would have written, byte for byte. docs/distributed.md is the user's manual (Slurm,
// Kubernetes, reruns); the part file is specified in docs/shard-part-format.md.
//
// Sharding (assign_shards): whole volumes, never parts of one, because invalid-probe repair
// (relocation within the cell, fill from valid neighbours) works inside a volume. The volumes are
// balanced by their cost in probe paths (probes x 6 face^2 x samples, plus, for a volume's
// environment map, 3 x 6 N^2 x samples for its capture and N^2 x prefilter samples / 2 for its GGX
// prefilter: weights measured on the track, docs/distributed.md) with the longest-processing-time
// greedy rule: jobs sorted by cost, largest first, ties by volume index, each given to the least
// loaded shard (ties: the lowest shard index). The global environment map is one more job (index
// V, after every volume; a capture at a point plus its prefilter, or the prefilter alone for the
// sky map). Invalid-probe repair is not predicted (it depends on the geometry). The rule uses
// integers only, so every process computes the same assignment from the inputs and settings
// alone, with no coordinator.
//
// Why the parts merge into the single bake's bytes: bake() keys every random number by (seed,
// volume index, probe, ...) and a shard bakes its volumes under their indices in the whole list
// (BakeInputs::volume_keys); a probe's result depends on nothing else (the BVH and the lights are
// the whole scene's in every shard); the global probe is computed by every shard that has volumes
// (the merge checks they agree); the environment maps are planned from the whole list by every
// shard (plan_environment_maps: same indices, same file names) and each map is written by the
// shard that owns its volume (the global one by the shard the assignment names).
//
// Fingerprint (fingerprint_bake): four 64-bit hashes, of the scene's content (meshes, materials,
// textures, lights: what the bake traces, wherever it was read from), of the volume descriptions,
// of the sky (kind, description, SH and radiance in 64 fixed directions), and of every setting
// that changes the world's bytes (capture, paths, validity, global probe, seed, encoding,
// environment maps, the world's file name, which names the maps). Thread counts, memory limits
// and progress settings are left out. merge refuses parts whose fingerprints differ and says
// which of the four. The hashes are FNV-1a over little-endian bytes: stable across runs and
// machines of one byte order, not a cryptographic guarantee against a forged part.
//
// Untrusted input: read_shard_part checks every byte of the header, the CRCs, and reads the
// embedded world with the strict .probes reader; merge_shard_parts checks the set of parts.
// Every problem is an Error naming the file. Neither crashes on any bytes.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "probekit/bake/bake.h"
#include "probekit/bake/env_map.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/sh/storage.h"
#include "probekit/runtime/world/probe_world.h"
#include "probekit/scene/volume_description.h"

namespace probekit::bake {

inline constexpr std::uint32_t kMaxShards = 4096;

// Shard I of N, 0 <= I < N <= kMaxShards.
struct ShardSpec {
  std::uint32_t index = 0;
  std::uint32_t count = 1;
};

// Parses "I/N" (decimal, no sign, no spaces). The Error's message says what is wrong ("3/3: the
// index must be below the count").
Result<ShardSpec> parse_shard_spec(std::string_view text);

// What a job costs, in probe paths (see "Sharding").
struct ShardCostModel {
  std::uint64_t probe_paths = 0;       // per probe
  std::uint64_t volume_map_paths = 0;  // per volume that has an environment map (0: no maps)
  bool global_map = false;             // a global environment map is made
  std::uint64_t global_map_paths = 0;  // its cost (the prefilter alone for the sky map)
};

// The model for a bake; env is null when no environment maps are made.
ShardCostModel shard_cost_model(const BakeSettings& settings, const EnvMapBakeSettings* env);

struct ShardAssignment {
  std::vector<std::vector<std::uint32_t>> volumes;  // per shard, the volume indices, ascending
  std::int64_t global_map_shard = -1;               // who writes the global map (-1: none is made)
  std::vector<std::uint64_t> cost;                  // per shard, in paths
};

// The longest-processing-time assignment of "Sharding". count >= 1 (asserted). A shard may get no
// volume (count larger than the volume count): its part is still valid and the merge needs it.
ShardAssignment assign_shards(std::span<const scene::VolumeDescription> volumes, std::uint32_t count,
                              const ShardCostModel& model);

struct BakeFingerprint {
  std::uint64_t scene = 0;
  std::uint64_t volumes = 0;
  std::uint64_t sky = 0;
  std::uint64_t settings = 0;
  friend constexpr bool operator==(const BakeFingerprint&, const BakeFingerprint&) = default;
};

// See "Fingerprint". inputs.scene must be set; env null when no maps are made; world_name is the
// final world's file name (its folder is left out: shards may write to different mounts).
BakeFingerprint fingerprint_bake(const BakeInputs& inputs, const BakeSettings& settings, const EnvMapBakeSettings* env,
                                 ShEncoding encoding, std::string_view world_name);

// Eight hex digits from a fingerprint, for EnvMapBakeSettings::name_tag: the same for every
// shard of one bake and for a rerun of the same bake, different when anything the fingerprint
// covers changes.
std::string environment_map_tag(const BakeFingerprint& fingerprint);

// One shard's result as stored in its part file.
struct ShardPart {
  ShardSpec shard;
  std::uint32_t world_volumes = 0;     // V, the volume count of the whole bake
  std::vector<std::uint32_t> volumes;  // this shard's volume indices, ascending, each < V
  BakeFingerprint fingerprint;
  ShEncoding encoding = ShEncoding::float32;  // of the final world
  bool writes_global_map = false;             // this shard wrote the global environment map
  // The shard's volumes (in `volumes` order) with their validity flags and map references, the
  // world settings, the whole bake's environment-map list, and the global probe (zero when the
  // shard has no volume: it computes none). Probes are stored losslessly (float32) in the part.
  ProbeWorld world;
  std::string log_json;  // the shard's bake log (bake_log.h), for the merged log
};

// What bake_shard needs besides the bake's own inputs and settings.
struct ShardBakeOptions {
  ShardSpec shard;
  const EnvMapBakeSettings* env = nullptr;  // null: no environment maps
  ShEncoding encoding = ShEncoding::float32;
  std::filesystem::path world_file;  // the final world (its stem names the maps)
  std::filesystem::path map_folder;  // where this shard writes its maps
};

struct ShardBakeResult {
  ShardPart part;         // log_json empty: the caller writes it (bake_log_json)
  BakeReport report;      // of this shard's volumes: report volume k is part.volumes[k]
  EnvMapBakeReport maps;  // the maps this shard wrote
};

// Bakes shard options.shard of the bake (inputs, settings): assigns the shards, bakes this one's
// volumes under their world indices, writes its environment maps to map_folder, and returns the
// part. inputs.volume_keys must be empty (inputs are the whole bake). Errors: those of bake() and
// of the maps, cancellation (control->cancel, as bake()), an invalid shard spec.
Result<ShardBakeResult> bake_shard(const BakeInputs& inputs, const BakeSettings& settings,
                                   const ShardBakeOptions& options, BakeControl* control = nullptr);

// The part file (docs/shard-part-format.md). encode: the bytes; write: through a temporary file
// and a rename. Errors: a part that breaks the format's limits, write failures.
Result<std::vector<std::uint8_t>> encode_shard_part(const ShardPart& part);
Status write_shard_part_file(const std::filesystem::path& path, const ShardPart& part);

// Reads a part. Safe on any bytes; errors name `name` (or the path) and the problem.
Result<ShardPart> read_shard_part(std::span<const std::uint8_t> bytes, std::string_view name = "<memory>");
Result<ShardPart> read_shard_part_file(const std::filesystem::path& path);

struct MergedBake {
  ProbeWorld world;
  ShEncoding encoding = ShEncoding::float32;
  std::string log_json;  // the merged bake log (see merge_shard_parts)
};

// Joins the parts of one bake, given in any order; names[k] names parts[k] in errors. Checks: the
// parts are shards 0..N-1 of one N, each once; the fingerprints agree (the error names the part
// and what differs: scene, volumes, sky or settings); the volumes are each baked by exactly one
// part; the global probes, world settings and map lists agree; one part wrote the global map if
// there is one. The merged log is the bake-log format with totals summed over the shards, timings
// the slowest shard's (the job's critical path) plus "shards": one record per part (file, volumes,
// timings, rays). world_file is what the log names as the world.
Result<MergedBake> merge_shard_parts(std::span<const ShardPart> parts, std::span<const std::string> names,
                                     const std::string& world_file);

}  // namespace probekit::bake
