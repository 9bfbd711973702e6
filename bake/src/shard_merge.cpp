// The merge of a distributed bake's parts into the single bake's world and log (shard.h): the
// parts are checked to be one whole bake, the volumes put back in world order, and the logs
// joined.
#include <algorithm>
#include <cstring>
#include <exception>
#include <utility>

#include <nlohmann/json.hpp>

#include "probekit/bake/shard.h"
#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/format/probes_file.h"

namespace probekit::bake {

namespace {

using nlohmann::ordered_json;

std::string describe_difference(const BakeFingerprint& a, const BakeFingerprint& b) {
  if (a.scene != b.scene) return "a different scene";
  if (a.volumes != b.volumes) return "different volumes";
  if (a.sky != b.sky) return "a different sky";
  return "different settings (seed, quality, encoding, maps or world name)";
}

// --- The merged log.

// j[a] (or j[a][b]) when it is a number, else 0: a damaged log must not stop the merge.
double num(const ordered_json& j, const char* a, const char* b = nullptr) {
  const ordered_json* v = &j;
  if (!v->is_object() || !v->contains(a)) return 0.0;
  v = &(*v)[a];
  if (b != nullptr) {
    if (!v->is_object() || !v->contains(b)) return 0.0;
    v = &(*v)[b];
  }
  return v->is_number() ? v->get<double>() : 0.0;
}

// A count for the merged log: v as an integer, or 0 when v is not one a log can hold (negative,
// NaN, or 2^64 and beyond: a damaged or hand-edited log), as num() gives 0 for a value that is
// not a number. Converting such a double to an integer would be undefined behaviour.
std::uint64_t count_of(double v) { return v >= 0.0 && v < 18446744073709551616.0 ? static_cast<std::uint64_t>(v) : 0; }

double sum_of(const std::vector<ordered_json>& logs, const char* a, const char* b = nullptr) {
  double sum = 0.0;
  for (const auto& j : logs) sum += num(j, a, b);
  return sum;
}

std::vector<ordered_json> parse_logs(std::span<const ShardPart* const> parts) {
  std::vector<ordered_json> logs;
  for (const ShardPart* p : parts) {
    ordered_json j = ordered_json::parse(p->log_json, nullptr, false);
    if (j.is_discarded() || !j.is_object()) j = ordered_json::object();
    logs.push_back(std::move(j));
  }
  return logs;
}

// Totals summed over the shards, and the rates of one shard process: all rays over the summed
// capture and repair time of the shards.
void sum_totals(ordered_json& out, const std::vector<ordered_json>& logs) {
  for (const char* key : {"closest_hit", "occlusion", "total"}) {
    out["rays"][key] = count_of(sum_of(logs, "rays", key));
  }
  for (const char* key :
       {"total", "captures", "relocation_surveys", "invalid_found", "relocated", "filled", "unfilled"}) {
    out["probes"][key] = count_of(sum_of(logs, "probes", key));
  }
  double busy = 0.0;
  for (const auto& j : logs) busy += num(j, "timings", "capture_seconds") + num(j, "timings", "repair_seconds");
  const double capture = sum_of(logs, "timings", "capture_seconds");
  out["saturated_values"] = count_of(sum_of(logs, "saturated_values"));
  out["rays"]["per_second"] = busy > 0.0 ? num(out, "rays", "total") / busy : 0.0;
  out["probes"]["per_second"] = capture > 0.0 ? num(out, "probes", "total") / capture : 0.0;
}

// Every timing the slowest shard's (the critical path when the shards run at once).
ordered_json slowest_timings(const std::vector<ordered_json>& logs) {
  ordered_json timings = ordered_json::object();
  for (const auto& j : logs) {
    if (!j.contains("timings") || !j["timings"].is_object()) continue;
    for (const auto& [key, value] : j["timings"].items()) {
      if (!value.is_number()) continue;
      const double v = value.get<double>();
      if (!timings.contains(key) || timings[key].get<double>() < v) timings[key] = v;
    }
  }
  return timings;
}

void sort_by_index(std::vector<ordered_json>& records) {
  const auto index = [](const ordered_json& j) {
    return j.is_object() && j.contains("index") && j["index"].is_number() ? j["index"].get<double>() : 0.0;
  };
  std::stable_sort(records.begin(), records.end(),
                   [&](const ordered_json& a, const ordered_json& b) { return index(a) < index(b); });
}

// The volume records, and the map records with their totals, in world order.
void merge_volumes_and_maps(ordered_json& out, const std::vector<ordered_json>& logs) {
  std::vector<ordered_json> volumes, maps;
  std::uint64_t map_rays = 0;
  double map_seconds = 0.0;
  bool any_maps = false;
  for (const auto& j : logs) {
    if (j.contains("volumes") && j["volumes"].is_array()) {
      for (const auto& v : j["volumes"]) volumes.push_back(v);
    }
    if (j.contains("environment_maps") && j["environment_maps"].is_object()) {
      any_maps = true;
      const auto& e = j["environment_maps"];
      if (e.contains("maps") && e["maps"].is_array()) {
        for (const auto& m : e["maps"]) maps.push_back(m);
      }
      map_rays += count_of(num(e, "rays"));
      map_seconds += num(e, "seconds");
    }
  }
  sort_by_index(volumes);
  sort_by_index(maps);
  out["volumes"] = volumes;
  if (!any_maps) return;
  ordered_json e = out.contains("environment_maps") && out["environment_maps"].is_object() ? out["environment_maps"]
                                                                                           : ordered_json::object();
  e["count"] = maps.size();
  e["rays"] = map_rays;
  e["seconds"] = map_seconds;
  e["maps"] = maps;
  out["environment_maps"] = e;
}

ordered_json all_atlases(const std::vector<ordered_json>& logs) {
  ordered_json atlases = ordered_json::array();
  for (const auto& j : logs) {
    if (j.contains("atlases") && j["atlases"].is_array()) {
      for (const auto& a : j["atlases"]) atlases.push_back(a);
    }
  }
  return atlases;
}

ordered_json shard_records(std::span<const ShardPart* const> parts, std::span<const std::string> names,
                           const std::vector<ordered_json>& logs) {
  ordered_json shards = ordered_json::array();
  for (std::size_t k = 0; k < parts.size(); ++k) {
    ordered_json s;
    s["index"] = parts[k]->shard.index;
    s["file"] = names[k];
    s["volumes"] = parts[k]->volumes;
    s["writes_global_map"] = parts[k]->writes_global_map;
    s["threads_used"] = logs[k].value("threads_used", ordered_json(0));
    s["timings"] = logs[k].contains("timings") ? logs[k]["timings"] : ordered_json::object();
    s["rays"] = count_of(num(logs[k], "rays", "total"));
    s["probes"] = count_of(num(logs[k], "probes", "total"));
    shards.push_back(s);
  }
  return ordered_json{{"count", parts.size()}, {"parts", shards}};
}

// The merged bake log: shard 0's log as the base (settings, lights, scene are the same in all),
// totals summed, timings the slowest shard's, every volume and map record in world order, then
// one record per shard.
std::string merge_logs(std::span<const ShardPart* const> parts, std::span<const std::string> names,
                       const std::string& world_file) {
  const std::vector<ordered_json> logs = parse_logs(parts);
  ordered_json out = logs.front();
  out["world"] = world_file;
  sum_totals(out, logs);
  out["timings"] = slowest_timings(logs);
  merge_volumes_and_maps(out, logs);
  out["atlases"] = all_atlases(logs);
  out["shards"] = shard_records(parts, names, logs);
  return out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

// --- The checks and the world.

// The parts by shard index, once each, all of one bake.
struct PartSet {
  std::vector<const ShardPart*> by_shard;
  std::vector<std::string> names;  // by shard index
};

Status index_parts(std::span<const ShardPart> parts, std::span<const std::string> names, PartSet& set) {
  const std::uint32_t n = parts[0].shard.count;
  set.by_shard.assign(n, nullptr);
  set.names.assign(n, std::string());
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const ShardPart& p = parts[k];
    if (p.shard.count != n) {
      return Error{names[k], "shard",
                   "is shard " + std::to_string(p.shard.index) + " of " + std::to_string(p.shard.count) + ", but " +
                       names[0] + " is one of " + std::to_string(n)};
    }
    if (!(p.fingerprint == parts[0].fingerprint)) {
      return Error{names[k], "fingerprint",
                   "baked with " + describe_difference(parts[0].fingerprint, p.fingerprint) + " than " + names[0] +
                       ": the parts come from different bakes"};
    }
    if (p.world_volumes != parts[0].world_volumes || p.encoding != parts[0].encoding) {
      return Error{names[k], "header", "its volume count or encoding differs from " + names[0]};
    }
    if (set.by_shard[p.shard.index] != nullptr) {
      return Error{names[k], "shard",
                   "is shard " + std::to_string(p.shard.index) + " of " + std::to_string(n) + ", like " +
                       set.names[p.shard.index] + " (given twice?)"};
    }
    set.by_shard[p.shard.index] = &p;
    set.names[p.shard.index] = names[k];
  }
  return Ok{};
}

Status check_no_shard_missing(const PartSet& set, const std::string& first_name) {
  std::string missing;
  std::size_t missing_count = 0;
  for (std::size_t i = 0; i < set.by_shard.size(); ++i) {
    if (set.by_shard[i] != nullptr) continue;
    if (missing_count++ < 8) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
  }
  if (missing_count == 0) return Ok{};
  return Error{first_name, "shards",
               "the parts given are not the whole bake: shard" + std::string(missing_count > 1 ? "s " : " ") + missing +
                   (missing_count > 8 ? ", ..." : "") + " of " + std::to_string(set.by_shard.size()) + " missing"};
}

// Which part holds each world volume (and where in it), with the checks that the parts agree on
// everything else the world holds.
struct Owners {
  std::vector<std::pair<const ShardPart*, std::size_t>> of_volume;
  const ShardPart* global_probe = nullptr;  // the first part with volumes (each computes it)
};

Status find_owners(const PartSet& set, const ShardPart& first, const std::string& first_name, Owners& owners) {
  owners.of_volume.assign(first.world_volumes, {nullptr, 0});
  std::string probe_name;
  std::int64_t global_map_writers = 0;
  for (std::size_t i = 0; i < set.by_shard.size(); ++i) {
    const ShardPart& p = *set.by_shard[i];
    const std::string& name = set.names[i];
    for (std::size_t k = 0; k < p.volumes.size(); ++k) {
      auto& o = owners.of_volume[p.volumes[k]];
      if (o.first != nullptr) {
        return Error{name, "volumes",
                     "volume " + std::to_string(p.volumes[k]) + " is in two parts (" + set.names[o.first->shard.index] +
                         " too)"};
      }
      o = {&p, k};
    }
    if (!(p.world.settings == first.world.settings) || !(p.world.environment_maps == first.world.environment_maps)) {
      return Error{name, "world", "its world settings or environment-map list differ from " + first_name};
    }
    global_map_writers += p.writes_global_map ? 1 : 0;
    if (p.volumes.empty()) continue;
    if (owners.global_probe == nullptr) {
      owners.global_probe = &p;
      probe_name = name;
    } else if (std::memcmp(&p.world.global_probe, &owners.global_probe->world.global_probe, sizeof(RadianceSh)) != 0) {
      return Error{name, "global probe",
                   "differs from the one in " + probe_name + " (the shards did not bake the same)"};
    }
  }
  for (std::size_t v = 0; v < owners.of_volume.size(); ++v) {
    if (owners.of_volume[v].first == nullptr)
      return Error{first_name, "volumes", "volume " + std::to_string(v) + " is in no part"};
  }
  const bool has_global_map = first.world.settings.global_environment_map != kNoEnvironmentMap;
  if (global_map_writers != (has_global_map ? 1 : 0)) {
    return Error{first_name, "environment maps",
                 std::to_string(global_map_writers) + " parts wrote the global environment map (expected " +
                     (has_global_map ? "1" : "0") + ")"};
  }
  return Ok{};
}

ProbeWorld assemble_world(const ShardPart& first, const Owners& owners) {
  ProbeWorld world;
  world.settings = first.world.settings;
  world.environment_maps = first.world.environment_maps;
  world.global_probe = owners.global_probe != nullptr ? owners.global_probe->world.global_probe : RadianceSh{};
  world.volumes.reserve(owners.of_volume.size());
  for (const auto& [part, k] : owners.of_volume) world.volumes.push_back(part->world.volumes[k]);
  return world;
}

}  // namespace

// A part's log, when it has one, must describe the part: a JSON object whose volume records are
// the part's volumes, in its order (a log damaged before its CRC was computed would otherwise merge into a
// log that leaves volumes out).
Status check_part_log(const ShardPart& part, const std::string& name) {
  if (part.log_json.empty()) return Ok{};  // parts merged in memory, before any log was written
  const ordered_json log = ordered_json::parse(part.log_json, nullptr, false);
  if (log.is_discarded() || !log.is_object()) return Error{name, "bake log", "is not a JSON object"};
  if (!log.contains("volumes") || !log["volumes"].is_array()) {
    return Error{name, "bake log", "has no list of volumes"};
  }
  const ordered_json& volumes = log["volumes"];
  if (volumes.size() != part.volumes.size()) {
    return Error{
        name, "bake log",
        "lists " + std::to_string(volumes.size()) + " volumes; the part holds " + std::to_string(part.volumes.size())};
  }
  for (std::size_t k = 0; k < volumes.size(); ++k) {
    const ordered_json& v = volumes[k];
    if (!v.is_object() || !v.contains("index") || !v["index"].is_number_unsigned() ||
        v["index"].get<std::uint64_t>() != part.volumes[k]) {
      return Error{name, "bake log, volumes[" + std::to_string(k) + "]",
                   "is not the record of volume " + std::to_string(part.volumes[k]) + ", the part's " +
                       std::to_string(k + 1) + "th"};
    }
  }
  return Ok{};
}

Result<MergedBake> merge_shard_parts(std::span<const ShardPart> parts, std::span<const std::string> names,
                                     const std::string& world_file) {
  PROBEKIT_ASSERT(names.size() == parts.size(), "one name per part");
  if (parts.empty()) return Error{"", "merge", "no parts given"};
  PartSet set;
  if (Status s = index_parts(parts, names, set); !s.ok()) return s.error();
  if (Status s = check_no_shard_missing(set, names[0]); !s.ok()) return s.error();
  Owners owners;
  if (Status s = find_owners(set, parts[0], names[0], owners); !s.ok()) return s.error();
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if (Status s = check_part_log(parts[k], names[k]); !s.ok()) return s.error();
  }

  MergedBake out;
  out.encoding = parts[0].encoding;
  out.world = assemble_world(parts[0], owners);
  if (Status s = validate_world(out.world, names[0]); !s.ok()) return s.error();
  try {
    out.log_json = merge_logs(set.by_shard, set.names, world_file);
  } catch (const std::exception& e) {
    return Error{names[0], "bake log", std::string("cannot merge the shards' logs: ") + e.what()};
  }
  return out;
}

}  // namespace probekit::bake
