// One shard of a distributed bake (shard.h): its volumes baked under their world indices and
// its share of the environment maps. The other phases have their own files: shard_assignment.cpp,
// shard_fingerprint.cpp, shard_part_file.cpp (docs/shard-part-format.md), shard_merge.cpp.
#include "probekit/bake/shard.h"

#include <algorithm>
#include <memory>

#include "probekit/bake/traced_scene.h"

namespace probekit::bake {

Result<ShardBakeResult> bake_shard(const BakeInputs& inputs, const BakeSettings& settings,
                                   const ShardBakeOptions& options, BakeControl* control) {
  if (Status s = validate_bake_inputs(inputs, settings); !s.ok()) return s.error();
  const std::string& file = inputs.scene->source;
  if (options.shard.count == 0 || options.shard.count > kMaxShards || options.shard.index >= options.shard.count) {
    return Error{file, "shard", "shard " + std::to_string(options.shard.index) + " of " +
                                    std::to_string(options.shard.count) + " does not exist"};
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
  std::vector<EnvMapPlanEntry> my_maps;
  for (const EnvMapPlanEntry& e : plan) {
    const bool owned = e.volume < 0 ? global_map_here
                                    : std::binary_search(mine.begin(), mine.end(), static_cast<std::uint32_t>(e.volume));
    if (owned) my_maps.push_back(e);
  }

  ShardBakeResult out;
  ProbeWorld& world = out.part.world;
  std::unique_ptr<TracedScene> traced;
  if (!mine.empty()) {
    BakeInputs sub;
    sub.scene = inputs.scene;
    sub.sky = inputs.sky;
    for (const std::uint32_t v : mine) {
      sub.volumes.push_back(inputs.volumes[v]);
      sub.volume_keys.push_back(v);
    }
    BakeSettings s = settings;
    s.keep_traced_scene = !my_maps.empty();
    auto baked = bake(sub, s, control);
    if (!baked.ok()) return baked.error();
    world = std::move(baked->world);
    out.report = std::move(baked->report);
    traced = std::move(baked->traced_scene);
  } else if (!my_maps.empty()) {
    // No volume, but the global map: the scene as the bake would trace it.
    auto created = TracedScene::create(*inputs.scene, inputs.sky, settings.path);
    if (!created.ok()) return created.error();
    traced = std::move(*created);
  }
  if (!my_maps.empty()) {
    EnvMapBakeSettings env = *options.env;
    env.threads = settings.threads;
    auto written = write_environment_maps(traced->paths(), my_maps, options.map_folder, env,
                                          control != nullptr ? &control->cancel : nullptr);
    if (!written.ok()) return written.error();
    out.maps = std::move(*written);
  }
  // The whole bake's map list, and this shard's references into it (capture_environment_maps).
  for (const EnvMapPlanEntry& e : plan) {
    world.environment_maps.push_back(EnvironmentMap{e.reference, e.position});
    if (e.volume < 0) {
      world.settings.global_environment_map = e.index;
    } else if (const auto it = std::lower_bound(mine.begin(), mine.end(), static_cast<std::uint32_t>(e.volume));
               it != mine.end() && *it == static_cast<std::uint32_t>(e.volume)) {
      world.volumes[static_cast<std::size_t>(it - mine.begin())].environment_map = e.index;
    }
  }
  out.part.shard = options.shard;
  out.part.world_volumes = static_cast<std::uint32_t>(inputs.volumes.size());
  out.part.volumes = mine;
  out.part.fingerprint = fingerprint_bake(inputs, settings, options.env, options.encoding,
                                          options.world_file.filename().string());
  out.part.encoding = options.encoding;
  out.part.writes_global_map = global_map_here && options.env->global != GlobalEnvMapSource::none;
  return out;
}

}  // namespace probekit::bake
