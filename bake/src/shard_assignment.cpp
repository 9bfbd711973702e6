// Shard specs and the longest-processing-time assignment of volumes to shards (shard.h,
// "Sharding").
#include <algorithm>
#include <charconv>

#include "probekit/bake/shard.h"
#include "probekit/runtime/core/assert.h"

namespace probekit::bake {

namespace {

// The cost of a map in probe paths (shard.h, "Sharding"): its capture paths weigh 3 probe paths
// each (a map's paths start at one point and spread over the whole scene; probe captures trace
// in coherent batches), and its GGX prefilter 1/16 path a sample over the 4/3 N^2 x 6 texels of
// the chain. Both weights were measured on the 1 km track (docs/distributed.md); they only move
// the balance, never the bytes.
std::uint64_t map_capture_cost(const EnvMapSettings& m) {
  return std::uint64_t{3} * 6 * static_cast<std::uint64_t>(m.face_size) * static_cast<std::uint64_t>(m.face_size) *
         static_cast<std::uint64_t>(m.samples_per_texel);
}
std::uint64_t map_prefilter_cost(const EnvMapSettings& m) {
  return std::uint64_t{8} * static_cast<std::uint64_t>(m.face_size) * static_cast<std::uint64_t>(m.face_size) *
         static_cast<std::uint64_t>(std::max(m.prefilter.samples, 1)) / 16;
}

}  // namespace

Result<ShardSpec> parse_shard_spec(std::string_view text) {
  const std::string quoted = "'" + std::string(text) + "'";
  const auto slash = text.find('/');
  if (slash == std::string_view::npos)
    return Error{"", "shard", quoted + ": expected I/N, e.g. 0/4 (shard I of N, I from 0)"};
  const auto number = [&](std::string_view part, std::uint32_t& out) {
    if (part.empty() || part.size() > 9) return false;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), out);
    return ec == std::errc() && end == part.data() + part.size();
  };
  ShardSpec spec;
  if (!number(text.substr(0, slash), spec.index) || !number(text.substr(slash + 1), spec.count)) {
    return Error{"", "shard", quoted + ": expected I/N with two whole numbers, e.g. 0/4"};
  }
  if (spec.count == 0) return Error{"", "shard", quoted + ": the shard count must be at least 1"};
  if (spec.count > kMaxShards)
    return Error{"", "shard", quoted + ": at most " + std::to_string(kMaxShards) + " shards"};
  if (spec.index >= spec.count) {
    return Error{"", "shard",
                 quoted + ": the index must be below the count (shards are numbered 0 to " +
                     std::to_string(spec.count - 1) + ")"};
  }
  return spec;
}

ShardCostModel shard_cost_model(const BakeSettings& settings, const EnvMapBakeSettings* env) {
  ShardCostModel m;
  const auto face = static_cast<std::uint64_t>(std::max(settings.capture.face_size, 1));
  m.probe_paths = 6 * face * face * static_cast<std::uint64_t>(std::max(settings.capture.samples_per_texel, 1));
  if (env != nullptr) {
    m.volume_map_paths = map_capture_cost(env->map) + map_prefilter_cost(env->map);
    m.global_map = env->global != GlobalEnvMapSource::none;
    m.global_map_paths =
        (env->global == GlobalEnvMapSource::point ? map_capture_cost(env->map) : 0) + map_prefilter_cost(env->map);
  }
  return m;
}

ShardAssignment assign_shards(std::span<const scene::VolumeDescription> volumes, std::uint32_t count,
                              const ShardCostModel& model) {
  PROBEKIT_ASSERT(count >= 1, "at least one shard");
  struct Job {
    std::uint64_t cost;
    std::uint64_t index;  // volumes.size() for the global map
  };
  std::vector<Job> jobs;
  jobs.reserve(volumes.size() + 1);
  for (std::size_t v = 0; v < volumes.size(); ++v) {
    const std::uint64_t cost =
        volumes[v].density.count() * model.probe_paths + (volumes[v].environment_map ? model.volume_map_paths : 0);
    jobs.push_back({cost, v});
  }
  if (model.global_map) jobs.push_back({model.global_map_paths, volumes.size()});
  std::stable_sort(jobs.begin(), jobs.end(),
                   [](const Job& a, const Job& b) { return a.cost != b.cost ? a.cost > b.cost : a.index < b.index; });
  ShardAssignment out;
  out.volumes.resize(count);
  out.cost.assign(count, 0);
  for (const Job& job : jobs) {
    const auto least = static_cast<std::size_t>(std::min_element(out.cost.begin(), out.cost.end()) - out.cost.begin());
    out.cost[least] += job.cost;
    if (job.index == volumes.size()) {
      out.global_map_shard = static_cast<std::int64_t>(least);
    } else {
      out.volumes[least].push_back(static_cast<std::uint32_t>(job.index));
    }
  }
  for (auto& list : out.volumes) std::sort(list.begin(), list.end());
  return out;
}

}  // namespace probekit::bake
