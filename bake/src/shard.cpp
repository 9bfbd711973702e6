// One shard of a distributed bake (shard.h): its volumes baked under their world indices and
// its share of the environment maps. The other phases have their own files: shard_assignment.cpp,
// shard_fingerprint.cpp, shard_part_file.cpp (docs/shard-part-format.md), shard_merge.cpp.
#include "probekit/bake/shard.h"

#include <algorithm>
#include <memory>
#include <span>
#include <utility>

#include "probekit/bake/traced_scene.h"

namespace probekit::bake {

namespace {

bool owns_volume(std::span<const std::uint32_t> mine, std::int64_t volume) {
  return std::binary_search(mine.begin(), mine.end(), static_cast<std::uint32_t>(volume));
}

// The maps of the whole bake's plan that this shard writes: its volumes' maps, and the global
// one when the assignment gives it to this shard.
std::vector<EnvMapPlanEntry> owned_maps(std::span<const EnvMapPlanEntry> plan, std::span<const std::uint32_t> mine,
                                        bool global_map_here) {
  std::vector<EnvMapPlanEntry> out;
  for (const EnvMapPlanEntry& e : plan) {
    if (e.volume < 0 ? global_map_here : owns_volume(mine, e.volume)) out.push_back(e);
  }
  return out;
}

// This shard's volumes baked under their world indices, with the traced scene kept when it
// writes maps; with no volume but the global map, the scene alone as the bake would trace it.
Status bake_volumes(const BakeInputs& inputs, const BakeSettings& settings, std::span<const std::uint32_t> mine,
                    bool writes_maps, BakeControl* control, ShardBakeResult& out,
                    std::unique_ptr<TracedScene>& traced) {
  if (mine.empty()) {
    if (!writes_maps) return Ok{};
    auto created = TracedScene::create(*inputs.scene, inputs.sky, settings.path);
    if (!created.ok()) return created.error();
    traced = std::move(*created);
    return Ok{};
  }
  BakeInputs sub;
  sub.scene = inputs.scene;
  sub.sky = inputs.sky;
  for (const std::uint32_t v : mine) {
    sub.volumes.push_back(inputs.volumes[v]);
    sub.volume_keys.push_back(v);
  }
  BakeSettings s = settings;
  s.keep_traced_scene = writes_maps;
  auto baked = bake(sub, s, control);
  if (!baked.ok()) return baked.error();
  out.part.world = std::move(baked->world);
  out.report = std::move(baked->report);
  traced = std::move(baked->traced_scene);
  return Ok{};
}

// The whole bake's map list, and this shard's references into it (as capture_environment_maps
// sets them).
void add_map_references(ProbeWorld& world, std::span<const EnvMapPlanEntry> plan, std::span<const std::uint32_t> mine) {
  for (const EnvMapPlanEntry& e : plan) {
    world.environment_maps.push_back(EnvironmentMap{e.reference, e.position});
    if (e.volume < 0) {
      world.settings.global_environment_map = e.index;
    } else if (const auto it = std::lower_bound(mine.begin(), mine.end(), static_cast<std::uint32_t>(e.volume));
               it != mine.end() && *it == static_cast<std::uint32_t>(e.volume)) {
      world.volumes[static_cast<std::size_t>(it - mine.begin())].environment_map = e.index;
    }
  }
}

}  // namespace

Result<ShardBakeResult> bake_shard(const BakeInputs& inputs, const BakeSettings& settings,
                                   const ShardBakeOptions& options, BakeControl* control) {
  if (Status s = validate_bake_inputs(inputs, settings); !s.ok()) return s.error();
  const std::string& file = inputs.scene->source;
  if (options.shard.count == 0 || options.shard.count > kMaxShards || options.shard.index >= options.shard.count) {
    return Error{file, "shard",
                 "shard " + std::to_string(options.shard.index) + " of " + std::to_string(options.shard.count) +
                     " does not exist"};
  }
  if (!inputs.volume_keys.empty()) return Error{file, "shard", "the inputs must be the whole bake (no volume_keys)"};
  const ShardAssignment assignment =
      assign_shards(inputs.volumes, options.shard.count, shard_cost_model(settings, options.env));
  const std::vector<std::uint32_t>& mine = assignment.volumes[options.shard.index];
  const bool global_map_here =
      assignment.global_map_shard == static_cast<std::int64_t>(options.shard.index) && options.env != nullptr;

  // Every shard plans all maps, so that indices and names are the single bake's.
  std::vector<EnvMapPlanEntry> plan;
  if (options.env != nullptr) {
    auto planned = plan_environment_maps(inputs.volumes, options.world_file, *options.env);
    if (!planned.ok()) return planned.error();
    plan = std::move(*planned);
  }
  const std::vector<EnvMapPlanEntry> my_maps = owned_maps(plan, mine, global_map_here);

  ShardBakeResult out;
  std::unique_ptr<TracedScene> traced;
  if (Status s = bake_volumes(inputs, settings, mine, !my_maps.empty(), control, out, traced); !s.ok())
    return s.error();
  if (!my_maps.empty()) {
    EnvMapBakeSettings env = *options.env;
    env.threads = settings.threads;
    auto written = write_environment_maps(traced->paths(), my_maps, options.map_folder, env,
                                          control != nullptr ? &control->cancel : nullptr);
    if (!written.ok()) return written.error();
    out.maps = std::move(*written);
  }
  add_map_references(out.part.world, plan, mine);
  out.part.shard = options.shard;
  out.part.world_volumes = static_cast<std::uint32_t>(inputs.volumes.size());
  out.part.volumes = mine;
  out.part.fingerprint =
      fingerprint_bake(inputs, settings, options.env, options.encoding, options.world_file.filename().string());
  out.part.encoding = options.encoding;
  out.part.writes_global_map = global_map_here && options.env->global != GlobalEnvMapSource::none;
  return out;
}

}  // namespace probekit::bake
