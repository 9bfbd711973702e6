// Distributed bakes: shard assignment (longest processing time first), the bake fingerprint, the
// part file and the merge (shard.h; the part format is docs/shard-part-format.md).
#include "probekit/bake/shard.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstring>
#include <numeric>
#include <optional>

#include "probekit/bake/traced_scene.h"
#include "probekit/runtime/format/crc32.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/runtime/format/file_io_fs.h"

namespace probekit::bake {

namespace {

// --- FNV-1a, 64 bits, over the little-endian bytes of each value.
class Hasher {
 public:
  void bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      h_ ^= p[i];
      h_ *= 0x100000001b3ull;
    }
  }
  void u64(std::uint64_t v) {
    unsigned char b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
    bytes(b, 8);
  }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f32(float v) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &v, 4);
    u64(bits);
  }
  void vec3(const Vec3& v) {
    f32(v.x);
    f32(v.y);
    f32(v.z);
  }
  void str(std::string_view s) {
    u64(s.size());
    bytes(s.data(), s.size());
  }
  // Arrays of plain floats (Vec3, Uv, Rgba: float members only, no padding) in one go.
  template <class T>
  void floats(const std::vector<T>& v) {
    static_assert(sizeof(T) % sizeof(float) == 0);
    u64(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  void sh(const RadianceSh& s) {
    for (int c = 0; c < 3; ++c) {
      for (int i = 0; i < 9; ++i) f32(s.at(c, i));
    }
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ull;
};

static_assert(sizeof(Vec3) == 12 && sizeof(scene::Uv) == 8 && sizeof(scene::Rgba) == 16,
              "the fingerprint hashes these arrays as packed floats");

void hash_texture_ref(Hasher& h, const scene::TextureRef& t) {
  h.i64(t.texture);
  h.i64(static_cast<std::int64_t>(t.sampler.wrap_s));
  h.i64(static_cast<std::int64_t>(t.sampler.wrap_t));
  h.i64(static_cast<std::int64_t>(t.sampler.filter));
  h.u64(t.uv_set);
}

std::uint64_t hash_scene(const scene::Scene& s) {
  Hasher h;
  h.u64(s.meshes.size());
  for (const scene::Mesh& m : s.meshes) {
    h.u64(m.material);
    h.floats(m.positions);
    h.floats(m.normals);
    for (const auto& uv : m.uvs) h.floats(uv);
    h.floats(m.colors);
    h.u64(m.indices.size());
    h.bytes(m.indices.data(), m.indices.size() * sizeof(std::uint32_t));
  }
  h.u64(s.materials.size());
  for (const scene::Material& m : s.materials) {
    h.f32(m.base_color_factor.r);
    h.f32(m.base_color_factor.g);
    h.f32(m.base_color_factor.b);
    h.f32(m.base_color_factor.a);
    hash_texture_ref(h, m.base_color_texture);
    h.vec3(m.emissive_factor);
    h.f32(m.emissive_strength);
    hash_texture_ref(h, m.emissive_texture);
    h.f32(m.metallic_factor);
    h.f32(m.roughness_factor);
    h.i64(static_cast<std::int64_t>(m.alpha_mode));
    h.f32(m.alpha_cutoff);
    h.u64(m.double_sided ? 1 : 0);
  }
  h.u64(s.textures.size());
  for (const scene::TextureImage& t : s.textures) {
    h.i64(t.image.width);
    h.i64(t.image.height);
    h.i64(static_cast<std::int64_t>(t.encoding));
    h.u64(t.image.pixels.size());
    h.bytes(t.image.pixels.data(), t.image.pixels.size());
  }
  h.u64(s.lights.size());
  for (const scene::Light& l : s.lights) {
    h.i64(static_cast<std::int64_t>(l.type));
    h.vec3(l.color);
    h.f32(l.intensity);
    h.f32(l.range);
    h.f32(l.inner_cone_angle);
    h.f32(l.outer_cone_angle);
    h.vec3(l.position);
    h.vec3(l.direction);
    h.u64(l.baked ? 1 : 0);
  }
  return h.value();
}

std::uint64_t hash_volumes(std::span<const scene::VolumeDescription> volumes) {
  Hasher h;
  h.u64(volumes.size());
  for (const scene::VolumeDescription& d : volumes) {
    h.str(d.name);
    h.vec3(d.box.centre);
    h.f32(d.box.rotation.x);
    h.f32(d.box.rotation.y);
    h.f32(d.box.rotation.z);
    h.f32(d.box.rotation.w);
    h.vec3(d.box.half_extents);
    h.u64(d.density.x);
    h.u64(d.density.y);
    h.u64(d.density.z);
    h.vec3(d.fade_distance);
    h.i64(d.priority);
    h.u64(d.environment_map ? 1 : 0);
    h.vec3(d.environment_capture_point);
    const LightingOverrides& o = d.overrides;
    h.u64(o.directional.size());
    for (const auto& l : o.directional) {
      h.vec3(l.direction);
      h.vec3(l.illuminance);
    }
    h.u64(o.ambient.size());
    for (const auto& l : o.ambient) h.vec3(l.radiance);
    h.u64(o.spheres.size());
    for (const auto& l : o.spheres) {
      h.vec3(l.centre);
      h.f32(l.radius);
      h.vec3(l.radiance);
    }
    h.u64(o.rectangles.size());
    for (const auto& l : o.rectangles) {
      h.vec3(l.centre);
      h.vec3(l.half_u);
      h.vec3(l.half_v);
      h.vec3(l.radiance);
      h.u64(l.two_sided ? 1 : 0);
    }
  }
  return h.value();
}

std::uint64_t hash_sky(const Sky& sky) {
  Hasher h;
  h.i64(static_cast<std::int64_t>(sky.kind()));
  h.str(sky.description());
  h.sh(sky.radiance_sh());
  // Radiance in 64 fixed directions (a spherical Fibonacci set): what the SH cannot tell apart.
  constexpr int kDirections = 64;
  for (int i = 0; i < kDirections; ++i) {
    const float y = 1.0f - (2.0f * static_cast<float>(i) + 1.0f) / static_cast<float>(kDirections);
    const float r = std::sqrt(std::max(0.0f, 1.0f - y * y));
    const float phi = 2.39996323f * static_cast<float>(i);
    h.vec3(sky.radiance(Vec3{r * std::cos(phi), y, r * std::sin(phi)}));
  }
  if (const auto sun = sky.sun()) {
    h.vec3(sun->to_light);
    h.vec3(sun->intensity);
  }
  return h.value();
}

std::uint64_t hash_settings(const BakeSettings& s, const EnvMapBakeSettings* env, ShEncoding encoding,
                            std::string_view world_name) {
  Hasher h;
  h.i64(s.capture.face_size);
  h.i64(s.capture.samples_per_texel);
  h.u64(s.capture.include_direct ? 1 : 0);
  h.i64(s.capture.emitter_samples);
  h.u64(s.path.max_bounces);
  h.u64(s.path.russian_roulette_bounces);
  h.u64(s.path.sample_emitters ? 1 : 0);
  h.f32(s.validity.back_face_threshold);
  h.f32(s.validity.reach);
  h.f32(s.validity.max_relocation);
  h.i64(s.validity.survey_face_size);
  h.u64(s.validity.relocate ? 1 : 0);
  h.u64(s.validity.fill ? 1 : 0);
  h.i64(static_cast<std::int64_t>(s.global.source));
  h.sh(s.global.rig);
  h.vec3(s.global.point);
  h.u64(s.seed);
  h.u64(static_cast<std::uint64_t>(encoding));
  h.u64(env != nullptr ? 1 : 0);
  if (env != nullptr) {
    h.i64(env->map.face_size);
    h.i64(env->map.samples_per_texel);
    h.i64(env->map.prefilter.samples);
    h.u64(env->map.prefilter.filtered_sampling ? 1 : 0);
    h.f32(env->map.prefilter.lod_bias);
    h.i64(static_cast<std::int64_t>(env->map.pixel_type));
    h.i64(static_cast<std::int64_t>(env->map.compression));
    h.i64(static_cast<std::int64_t>(env->global));
    h.vec3(env->global_point);
    h.u64(env->seed);
  }
  h.str(world_name);
  return h.value();
}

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
  if (slash == std::string_view::npos) return Error{"", "shard", quoted + ": expected I/N, e.g. 0/4 (shard I of N, I from 0)"};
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
  if (spec.count > kMaxShards) return Error{"", "shard", quoted + ": at most " + std::to_string(kMaxShards) + " shards"};
  if (spec.index >= spec.count) {
    return Error{"", "shard", quoted + ": the index must be below the count (shards are numbered 0 to " +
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
  assert(count >= 1);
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
  std::stable_sort(jobs.begin(), jobs.end(), [](const Job& a, const Job& b) {
    return a.cost != b.cost ? a.cost > b.cost : a.index < b.index;
  });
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

BakeFingerprint fingerprint_bake(const BakeInputs& inputs, const BakeSettings& settings, const EnvMapBakeSettings* env,
                                 ShEncoding encoding, std::string_view world_name) {
  BakeFingerprint f;
  if (inputs.scene != nullptr) f.scene = hash_scene(*inputs.scene);
  f.volumes = hash_volumes(inputs.volumes);
  f.sky = hash_sky(inputs.sky);
  f.settings = hash_settings(settings, env, encoding, world_name);
  return f;
}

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

// --- The part file (docs/shard-part-format.md).

namespace {

constexpr char kPartMagic[8] = {'P', 'K', 'B', 'A', 'K', 'E', 'P', 'T'};
constexpr std::uint32_t kPartVersion = 1;
constexpr std::size_t kPartHeaderBytes = 128;
constexpr std::uint32_t kFlagWritesGlobalMap = 1u;
constexpr std::uint64_t kMaxPartBytes = std::uint64_t{4} << 30;

void put_u32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (unsigned i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::vector<std::uint8_t>& b, std::size_t at, std::uint64_t v) {
  for (unsigned i = 0; i < 8; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t get_u32(std::span<const std::uint8_t> b, std::size_t at) {
  std::uint32_t v = 0;
  for (unsigned i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(b[at + i]) << (8 * i);
  return v;
}
std::uint64_t get_u64(std::span<const std::uint8_t> b, std::size_t at) {
  std::uint64_t v = 0;
  for (unsigned i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  return v;
}
std::size_t align8(std::size_t n) { return (n + 7) & ~std::size_t{7}; }

}  // namespace

Result<std::vector<std::uint8_t>> encode_shard_part(const ShardPart& p) {
  if (p.shard.count == 0 || p.shard.count > kMaxShards || p.shard.index >= p.shard.count) {
    return Error{"", "shard", "not a shard index and count"};
  }
  if (p.world_volumes == 0 || p.world_volumes > kMaxVolumes || p.volumes.size() > p.world_volumes ||
      p.volumes.size() != p.world.volumes.size()) {
    return Error{"", "volumes", "the part's volume list does not match its world"};
  }
  for (std::size_t k = 0; k < p.volumes.size(); ++k) {
    if (p.volumes[k] >= p.world_volumes || (k > 0 && p.volumes[k] <= p.volumes[k - 1])) {
      return Error{"", "volumes", "volume indices must be ascending and below the volume count"};
    }
  }
  // The shard's world, lossless; the final encoding is applied by the merge.
  auto world = write_probes(p.world, ProbesWriteOptions{});
  if (!world.ok()) return world.error();
  const std::size_t table = kPartHeaderBytes;
  const std::size_t world_at = align8(table + 4 * p.volumes.size());
  const std::size_t log_at = world_at + world->size();
  const std::size_t size = log_at + p.log_json.size();
  std::vector<std::uint8_t> b(size, 0);
  std::memcpy(b.data(), kPartMagic, 8);
  put_u32(b, 8, kPartVersion);
  put_u32(b, 12, static_cast<std::uint32_t>(kPartHeaderBytes));
  put_u64(b, 16, size);
  put_u32(b, 24, p.shard.index);
  put_u32(b, 28, p.shard.count);
  put_u32(b, 32, p.world_volumes);
  put_u32(b, 36, static_cast<std::uint32_t>(p.volumes.size()));
  put_u64(b, 40, p.fingerprint.scene);
  put_u64(b, 48, p.fingerprint.volumes);
  put_u64(b, 56, p.fingerprint.sky);
  put_u64(b, 64, p.fingerprint.settings);
  put_u32(b, 72, static_cast<std::uint32_t>(p.encoding));
  put_u32(b, 76, p.writes_global_map ? kFlagWritesGlobalMap : 0);
  put_u64(b, 80, table);
  put_u64(b, 88, world_at);
  put_u64(b, 96, world->size());
  put_u64(b, 104, log_at);
  put_u64(b, 112, p.log_json.size());
  for (std::size_t k = 0; k < p.volumes.size(); ++k) put_u32(b, table + 4 * k, p.volumes[k]);
  std::memcpy(b.data() + world_at, world->data(), world->size());
  std::memcpy(b.data() + log_at, p.log_json.data(), p.log_json.size());
  put_u32(b, 120, crc32(std::span<const std::uint8_t>(b).subspan(kPartHeaderBytes)));
  put_u32(b, 124, crc32(std::span<const std::uint8_t>(b).first(124)));
  return b;
}

Status write_shard_part_file(const std::filesystem::path& path, const ShardPart& part) {
  auto bytes = encode_shard_part(part);
  if (!bytes.ok()) return Error{path.string(), bytes.error().element, bytes.error().message};
  return write_file_atomic(path, *bytes);
}

Result<ShardPart> read_shard_part(std::span<const std::uint8_t> b, std::string_view name_view) {
  const std::string name(name_view);
  const auto fail = [&](const std::string& element, const std::string& message) -> Error {
    return Error{name, element, message};
  };
  if (b.size() < kPartHeaderBytes) {
    return fail("header", "too short for a bake part (" + std::to_string(b.size()) + " bytes; the header alone is 128)");
  }
  if (std::memcmp(b.data(), kPartMagic, 8) != 0) {
    return fail("header", "not a probekit bake part (a file written by probekit bake --shard starts with PKBAKEPT)");
  }
  if (const std::uint32_t version = get_u32(b, 8); version != kPartVersion) {
    return fail("header", "unsupported part version " + std::to_string(version) + " (this probekit reads version 1)");
  }
  if (get_u32(b, 124) != crc32(b.first(124))) return fail("header", "damaged (CRC mismatch)");
  if (get_u32(b, 12) != kPartHeaderBytes) return fail("header", "header size must be 128");
  if (get_u64(b, 16) != b.size()) {
    return fail("header", "the file is " + std::to_string(b.size()) + " bytes but its header says " +
                              std::to_string(get_u64(b, 16)) + " (truncated or appended to)");
  }
  if (get_u32(b, 120) != crc32(b.subspan(kPartHeaderBytes))) return fail("contents", "damaged (CRC mismatch)");
  ShardPart p;
  p.shard.index = get_u32(b, 24);
  p.shard.count = get_u32(b, 28);
  if (p.shard.count == 0 || p.shard.count > kMaxShards || p.shard.index >= p.shard.count) {
    return fail("header", "shard " + std::to_string(p.shard.index) + " of " + std::to_string(p.shard.count) +
                              " is not a shard (0 <= I < N <= " + std::to_string(kMaxShards) + ")");
  }
  p.world_volumes = get_u32(b, 32);
  const std::uint32_t n = get_u32(b, 36);
  if (p.world_volumes == 0 || p.world_volumes > kMaxVolumes || n > p.world_volumes) {
    return fail("header", "volume counts out of range (" + std::to_string(n) + " of " + std::to_string(p.world_volumes) + ")");
  }
  p.fingerprint = {get_u64(b, 40), get_u64(b, 48), get_u64(b, 56), get_u64(b, 64)};
  const auto encoding = sh_encoding_from_code(get_u32(b, 72));
  if (!encoding) return fail("header", "unknown probe encoding " + std::to_string(get_u32(b, 72)));
  p.encoding = *encoding;
  const std::uint32_t flags = get_u32(b, 76);
  if ((flags & ~kFlagWritesGlobalMap) != 0) return fail("header", "unknown flags");
  p.writes_global_map = (flags & kFlagWritesGlobalMap) != 0;
  // The layout is fixed by the counts: table, world, log, back to back.
  const std::uint64_t table = get_u64(b, 80), world_at = get_u64(b, 88), world_size = get_u64(b, 96);
  const std::uint64_t log_at = get_u64(b, 104), log_size = get_u64(b, 112);
  const std::uint64_t expected_world_at = align8(kPartHeaderBytes + 4 * static_cast<std::size_t>(n));
  if (table != kPartHeaderBytes || world_at != expected_world_at || world_size > b.size() ||
      log_at != world_at + world_size || log_size > b.size() || log_at + log_size != b.size()) {
    return fail("header", "section offsets and sizes do not describe the file");
  }
  for (std::uint64_t i = kPartHeaderBytes + 4 * std::uint64_t{n}; i < world_at; ++i) {
    if (b[i] != 0) return fail("volume table", "padding must be zero");
  }
  p.volumes.resize(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    p.volumes[k] = get_u32(b, kPartHeaderBytes + 4 * std::size_t{k});
    if (p.volumes[k] >= p.world_volumes || (k > 0 && p.volumes[k] <= p.volumes[k - 1])) {
      return fail("volume table", "volume indices must be ascending and below " + std::to_string(p.world_volumes));
    }
  }
  ProbesFileInfo info;
  auto world = read_probes(b.subspan(world_at, world_size), name + " (world)", &info);
  if (!world.ok()) return world.error();
  if (world->volumes.size() != n) {
    return fail("world", "holds " + std::to_string(world->volumes.size()) + " volumes but the table lists " + std::to_string(n));
  }
  for (const ShEncoding e : info.volume_encodings) {
    if (e != ShEncoding::float32) return fail("world", "a part stores its probes as float32");
  }
  p.world = std::move(*world);
  p.log_json.assign(reinterpret_cast<const char*>(b.data() + log_at), log_size);
  return p;
}

Result<ShardPart> read_shard_part_file(const std::filesystem::path& path) {
  auto bytes = read_file(path, kMaxPartBytes);
  if (!bytes.ok()) return bytes.error();
  return read_shard_part(*bytes, path.string());
}

// --- The merge.

namespace {

using nlohmann::ordered_json;

std::string describe_difference(const BakeFingerprint& a, const BakeFingerprint& b) {
  if (a.scene != b.scene) return "a different scene";
  if (a.volumes != b.volumes) return "different volumes";
  if (a.sky != b.sky) return "a different sky";
  return "different settings (seed, quality, encoding, maps or world name)";
}

// The merged bake log: shard 0's log as the base (settings, lights, scene are the same in all),
// totals summed, timings the slowest shard's, every volume and map record in world order.
std::string merge_logs(std::span<const ShardPart* const> parts, std::span<const std::string> names,
                       const std::string& world_file) {
  std::vector<ordered_json> logs;
  for (const ShardPart* p : parts) {
    ordered_json j = ordered_json::parse(p->log_json, nullptr, false);
    if (j.is_discarded() || !j.is_object()) j = ordered_json::object();
    logs.push_back(std::move(j));
  }
  const auto num = [](const ordered_json& j, const char* a, const char* b = nullptr) -> double {
    const ordered_json* v = &j;
    if (!v->is_object() || !v->contains(a)) return 0.0;
    v = &(*v)[a];
    if (b != nullptr) {
      if (!v->is_object() || !v->contains(b)) return 0.0;
      v = &(*v)[b];
    }
    return v->is_number() ? v->get<double>() : 0.0;
  };
  ordered_json out = logs.front();
  out["world"] = world_file;
  // Sums.
  for (const char* key : {"closest_hit", "occlusion", "total"}) {
    double sum = 0.0;
    for (const auto& j : logs) sum += num(j, "rays", key);
    out["rays"][key] = static_cast<std::uint64_t>(sum);
  }
  for (const char* key : {"total", "captures", "relocation_surveys", "invalid_found", "relocated", "filled", "unfilled"}) {
    double sum = 0.0;
    for (const auto& j : logs) sum += num(j, "probes", key);
    out["probes"][key] = static_cast<std::uint64_t>(sum);
  }
  double saturated = 0.0, busy = 0.0, capture = 0.0;
  for (const auto& j : logs) {
    saturated += num(j, "saturated_values");
    busy += num(j, "timings", "capture_seconds") + num(j, "timings", "repair_seconds");
    capture += num(j, "timings", "capture_seconds");
  }
  out["saturated_values"] = static_cast<std::uint64_t>(saturated);
  // Rates per shard process: all rays over the summed capture and repair time of the shards.
  out["rays"]["per_second"] = busy > 0.0 ? num(out, "rays", "total") / busy : 0.0;
  out["probes"]["per_second"] = capture > 0.0 ? num(out, "probes", "total") / capture : 0.0;
  // Timings: the slowest shard's (the critical path when the shards run at once).
  ordered_json timings = ordered_json::object();
  for (const auto& j : logs) {
    if (!j.contains("timings") || !j["timings"].is_object()) continue;
    for (const auto& [key, value] : j["timings"].items()) {
      if (!value.is_number()) continue;
      const double v = value.get<double>();
      if (!timings.contains(key) || timings[key].get<double>() < v) timings[key] = v;
    }
  }
  out["timings"] = timings;
  // Volumes and maps in world order.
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
      map_rays += static_cast<std::uint64_t>(num(e, "rays"));
      map_seconds += num(e, "seconds");
    }
  }
  const auto by_index = [](const ordered_json& a, const ordered_json& b) {
    const auto index = [](const ordered_json& j) {
      return j.is_object() && j.contains("index") && j["index"].is_number() ? j["index"].get<double>() : 0.0;
    };
    return index(a) < index(b);
  };
  std::stable_sort(volumes.begin(), volumes.end(), by_index);
  std::stable_sort(maps.begin(), maps.end(), by_index);
  out["volumes"] = volumes;
  if (any_maps) {
    ordered_json e = out.contains("environment_maps") && out["environment_maps"].is_object() ? out["environment_maps"]
                                                                                                : ordered_json::object();
    e["count"] = maps.size();
    e["rays"] = map_rays;
    e["seconds"] = map_seconds;
    e["maps"] = maps;
    out["environment_maps"] = e;
  }
  ordered_json atlases = ordered_json::array();
  for (const auto& j : logs) {
    if (j.contains("atlases") && j["atlases"].is_array()) {
      for (const auto& a : j["atlases"]) atlases.push_back(a);
    }
  }
  out["atlases"] = atlases;
  ordered_json shards = ordered_json::array();
  for (std::size_t k = 0; k < parts.size(); ++k) {
    ordered_json s;
    s["index"] = parts[k]->shard.index;
    s["file"] = names[k];
    s["volumes"] = parts[k]->volumes;
    s["writes_global_map"] = parts[k]->writes_global_map;
    s["threads_used"] = logs[k].value("threads_used", ordered_json(0));
    s["timings"] = logs[k].contains("timings") ? logs[k]["timings"] : ordered_json::object();
    s["rays"] = static_cast<std::uint64_t>(num(logs[k], "rays", "total"));
    s["probes"] = static_cast<std::uint64_t>(num(logs[k], "probes", "total"));
    shards.push_back(s);
  }
  out["shards"] = {{"count", parts.size()}, {"parts", shards}};
  return out.dump(2) + "\n";
}

}  // namespace

Result<MergedBake> merge_shard_parts(std::span<const ShardPart> parts, std::span<const std::string> names,
                                     const std::string& world_file) {
  assert(names.size() == parts.size());
  if (parts.empty()) return Error{"", "merge", "no parts given"};
  const std::uint32_t n = parts[0].shard.count;
  std::vector<const ShardPart*> by_shard(n, nullptr);
  std::vector<std::string> shard_names(n);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const ShardPart& p = parts[k];
    if (p.shard.count != n) {
      return Error{names[k], "shard", "is shard " + std::to_string(p.shard.index) + " of " + std::to_string(p.shard.count) +
                                          ", but " + names[0] + " is one of " + std::to_string(n)};
    }
    if (!(p.fingerprint == parts[0].fingerprint)) {
      return Error{names[k], "fingerprint",
                   "baked with " + describe_difference(parts[0].fingerprint, p.fingerprint) + " than " + names[0] +
                       ": the parts come from different bakes"};
    }
    if (p.world_volumes != parts[0].world_volumes || p.encoding != parts[0].encoding) {
      return Error{names[k], "header", "its volume count or encoding differs from " + names[0]};
    }
    if (by_shard[p.shard.index] != nullptr) {
      return Error{names[k], "shard", "is shard " + std::to_string(p.shard.index) + " of " + std::to_string(n) +
                                          ", like " + shard_names[p.shard.index] + " (given twice?)"};
    }
    by_shard[p.shard.index] = &p;
    shard_names[p.shard.index] = names[k];
  }
  std::string missing;
  std::size_t missing_count = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (by_shard[i] != nullptr) continue;
    if (missing_count++ < 8) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
  }
  if (missing_count > 0) {
    return Error{names[0], "shards",
                 "the parts given are not the whole bake: shard" + std::string(missing_count > 1 ? "s " : " ") + missing +
                     (missing_count > 8 ? ", ..." : "") + " of " + std::to_string(n) + " missing"};
  }

  const std::uint32_t volume_count = parts[0].world_volumes;
  std::vector<std::pair<const ShardPart*, std::size_t>> owner(volume_count, {nullptr, 0});
  const ShardPart* first_with_volumes = nullptr;
  std::string first_name;
  std::int64_t global_map_writers = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const ShardPart& p = *by_shard[i];
    const std::string& name = shard_names[i];
    for (std::size_t k = 0; k < p.volumes.size(); ++k) {
      auto& o = owner[p.volumes[k]];
      if (o.first != nullptr) {
        return Error{name, "volumes", "volume " + std::to_string(p.volumes[k]) + " is in two parts (" +
                                          shard_names[o.first->shard.index] + " too)"};
      }
      o = {&p, k};
    }
    if (!(p.world.settings == parts[0].world.settings) || !(p.world.environment_maps == parts[0].world.environment_maps)) {
      return Error{name, "world", "its world settings or environment-map list differ from " + names[0]};
    }
    global_map_writers += p.writes_global_map ? 1 : 0;
    if (!p.volumes.empty()) {
      if (first_with_volumes == nullptr) {
        first_with_volumes = &p;
        first_name = name;
      } else if (std::memcmp(&p.world.global_probe, &first_with_volumes->world.global_probe, sizeof(RadianceSh)) != 0) {
        return Error{name, "global probe", "differs from the one in " + first_name + " (the shards did not bake the same)"};
      }
    }
  }
  for (std::uint32_t v = 0; v < volume_count; ++v) {
    if (owner[v].first == nullptr) return Error{names[0], "volumes", "volume " + std::to_string(v) + " is in no part"};
  }
  const bool has_global_map = parts[0].world.settings.global_environment_map != kNoEnvironmentMap;
  if (global_map_writers != (has_global_map ? 1 : 0)) {
    return Error{names[0], "environment maps",
                 std::to_string(global_map_writers) + " parts wrote the global environment map (expected " +
                     (has_global_map ? "1" : "0") + ")"};
  }

  MergedBake out;
  out.encoding = parts[0].encoding;
  out.world.settings = parts[0].world.settings;
  out.world.environment_maps = parts[0].world.environment_maps;
  out.world.global_probe = first_with_volumes != nullptr ? first_with_volumes->world.global_probe : RadianceSh{};
  out.world.volumes.reserve(volume_count);
  for (std::uint32_t v = 0; v < volume_count; ++v) out.world.volumes.push_back(owner[v].first->world.volumes[owner[v].second]);
  if (Status s = validate_world(out.world, names[0]); !s.ok()) return s.error();
  try {
    std::vector<std::string> ordered_names(shard_names.begin(), shard_names.end());
    out.log_json = merge_logs(by_shard, ordered_names, world_file);
  } catch (const std::exception& e) {
    return Error{names[0], "bake log", std::string("cannot merge the shards' logs: ") + e.what()};
  }
  return out;
}

}  // namespace probekit::bake
