// The bake fingerprint of a distributed bake (shard.h, "Fingerprint"): FNV-1a hashes of the
// scene, the volumes, the sky and the settings that change the world's bytes.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>

#include "probekit/bake/shard.h"
#include "probekit/runtime/core/bytes.h"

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
    std::uint8_t b[8];
    store_le(b, v);
    bytes(b, 8);
  }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f32(float v) { u64(std::bit_cast<std::uint32_t>(v)); }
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
  h.u64(s.validity.detect_solids ? 1 : 0);
  h.f32(s.validity.solid_threshold);
  h.f32(s.validity.enclosure_cells);
  h.f32(s.validity.enclosed_share);
  h.u64(s.validity.relocate ? 1 : 0);
  h.u64(s.validity.fill ? 1 : 0);
  h.u64(s.visibility ? 1 : 0);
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

}  // namespace

BakeFingerprint fingerprint_bake(const BakeInputs& inputs, const BakeSettings& settings, const EnvMapBakeSettings* env,
                                 ShEncoding encoding, std::string_view world_name) {
  BakeFingerprint f;
  if (inputs.scene != nullptr) f.scene = hash_scene(*inputs.scene);
  f.volumes = hash_volumes(inputs.volumes);
  f.sky = hash_sky(inputs.sky);
  f.settings = hash_settings(settings, env, encoding, world_name);
  return f;
}

std::string environment_map_tag(const BakeFingerprint& f) {
  Hasher h;
  for (const std::uint64_t part : {f.scene, f.volumes, f.sky, f.settings}) h.u64(part);
  char text[17];
  std::snprintf(text, sizeof text, "%08llx", static_cast<unsigned long long>(h.value() & 0xffffffffull));
  return text;
}

}  // namespace probekit::bake
