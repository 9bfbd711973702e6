// glTF 2.0 binary export (gltf_export.h). The GLB container is written here directly (glTF 2.0
// section 4.4: a 12-byte header, a JSON chunk padded with spaces, a BIN chunk padded with
// zeros, every chunk 4-byte aligned) rather than through tinygltf's writer, so that every byte
// is under our control: nlohmann's ordered_json keeps keys in insertion order and prints
// doubles in their shortest round-trip form, which makes the output a pure function of the
// Scene.
#include "probekit/scene/gltf_export.h"

#include <cassert>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <tuple>

#include <nlohmann/json.hpp>
#include <stb_image_write.h>

#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "transform.h"

namespace probekit::scene {
namespace {

using Json = nlohmann::ordered_json;

constexpr int kFloat = 5126, kUnsignedInt = 5125, kUnsignedShort = 5123;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

Json vec3(const Vec3& v) { return Json::array({v.x, v.y, v.z}); }
Json quat(const Quat& q) { return Json::array({q.x, q.y, q.z, q.w}); }

// The float's shortest decimal form, as the double that prints the same way: "12.3456" rather
// than the 17 digits of the double equal to the float. Read back as a float it is the same
// float. Used where one element holds many numbers (the track's centreline).
double short_float(float f) {
  char text[32];
  const std::to_chars_result r = std::to_chars(text, text + sizeof text, f);
  double d = 0.0;
  std::from_chars(text, r.ptr, d);
  return d;
}

Json track_json(const SceneTrack& track) {
  const TrackCentreline& line = track.centreline;
  Json points = Json::array();
  for (const Vec3& p : line.points()) points.push_back({short_float(p.x), short_float(p.y), short_float(p.z)});
  Json banks = Json::array();
  for (const float b : line.banks()) banks.push_back(short_float(b));
  Json tunnels = Json::array();
  for (const SceneTrack::Tunnel& t : track.tunnels) tunnels.push_back({short_float(t.s_begin), short_float(t.s_end)});
  return {{"plan_length", short_float(line.length())},
          {"road_width", short_float(track.road_width)},
          {"points", std::move(points)},
          {"banks", std::move(banks)},
          {"tunnels", std::move(tunnels)}};
}

void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

// The rotation taking a node's -Z to `direction` (lights and cameras look down -Z), with +Y
// kept as close to up as the direction allows.
Quat rotation_looking_along(const Vec3& direction) {
  const Vec3 back = normalize(-direction);
  const Vec3 hint = std::fabs(back.y) > 0.999f ? Vec3{1.0f, 0.0f, 0.0f} : Vec3{0.0f, 1.0f, 0.0f};
  const Vec3 x = normalize(cross(hint, back));
  const Vec3 y = cross(back, x);
  return detail::quat_from_rotation(Mat3::from_columns(x, y, back));
}

Json overrides_json(const LightingOverrides& o) {
  Json out = Json::object();
  if (!o.ambient.empty()) {
    Json list = Json::array();
    for (const AmbientOverride& a : o.ambient) list.push_back({{"radiance", vec3(a.radiance)}});
    out["ambient"] = std::move(list);
  }
  if (!o.directional.empty()) {
    Json list = Json::array();
    for (const DirectionalOverride& d : o.directional)
      list.push_back({{"direction", vec3(d.direction)}, {"illuminance", vec3(d.illuminance)}});
    out["directional"] = std::move(list);
  }
  if (!o.spheres.empty()) {
    Json list = Json::array();
    for (const SphereLightOverride& s : o.spheres) {
      list.push_back({{"centre", vec3(s.centre)}, {"radius", s.radius}, {"radiance", vec3(s.radiance)}});
    }
    out["spheres"] = std::move(list);
  }
  if (!o.rectangles.empty()) {
    Json list = Json::array();
    for (const RectLightOverride& r : o.rectangles) {
      list.push_back({{"centre", vec3(r.centre)},
                      {"half_u", vec3(r.half_u)},
                      {"half_v", vec3(r.half_v)},
                      {"radiance", vec3(r.radiance)},
                      {"two_sided", r.two_sided}});
    }
    out["rectangles"] = std::move(list);
  }
  return out;
}

// The volume fields shared by node extras and the sidecar, each key given `prefix`.
void volume_fields(Json& out, const VolumeDescription& v, const std::string& prefix) {
  if (v.spacing.has_value()) {
    out[prefix + "spacing"] = vec3(*v.spacing);
  } else {
    out[prefix + "density"] = Json::array({v.density.x, v.density.y, v.density.z});
  }
  out[prefix + "fade"] = vec3(v.fade_distance);
  out[prefix + "priority"] = v.priority;
  out[prefix + "environment_map"] = v.environment_map;
  if (v.environment_map) out[prefix + "environment_capture_point"] = vec3(v.environment_capture_point);
  if (!v.overrides.empty()) out[prefix + "overrides"] = overrides_json(v.overrides);
}

Json volume_extras(const VolumeDescription& v) {
  Json extras = {{"probekit_volume", true}};
  volume_fields(extras, v, "probekit_");
  return extras;
}

int wrap_code(WrapMode m) {
  switch (m) {
    case WrapMode::clamp_to_edge: return 33071;
    case WrapMode::mirrored_repeat: return 33648;
    case WrapMode::repeat: break;
  }
  return 10497;
}

class GlbWriter {
 public:
  explicit GlbWriter(const GltfExportOptions& options) : options_(options) {}

  Result<std::vector<std::uint8_t>> write(const Scene& scene) {
    doc_["asset"] = {{"version", "2.0"}, {"generator", options_.generator}};
    Json scene_nodes = Json::array();
    if (Status s = textures_and_materials(scene); !s.ok()) return s.error();
    for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
      const Mesh& mesh = scene.meshes[i];
      scene_nodes.push_back(add_node({{"name", mesh.name}, {"mesh", add_mesh(scene, mesh)}}));
    }
    for (const Light& light : scene.lights) scene_nodes.push_back(add_light(light));
    for (const Camera& camera : scene.cameras) scene_nodes.push_back(add_camera(camera));
    for (const VolumeDescription& v : scene.volumes) {
      Json node = {{"name", v.name},
                   {"translation", vec3(v.box.centre)},
                   {"rotation", quat(normalize(v.box.rotation))},
                   {"scale", vec3(v.box.half_extents)}};
      if (options_.volume_cubes) node["mesh"] = cube_mesh();
      node["extras"] = volume_extras(v);
      scene_nodes.push_back(add_node(std::move(node)));
    }
    Json sc = {{"nodes", scene_nodes}};
    Json extras = Json::object();
    if (!options_.scene_extras_json.empty()) {
      extras = Json::parse(options_.scene_extras_json, nullptr, false);
      if (extras.is_discarded() || !extras.is_object()) {
        return Error{"", "scene_extras_json", "is not a JSON object"};
      }
    }
    if (scene.track.has_value()) {
      if (extras.contains("probekit_track")) {
        return Error{"", "scene_extras_json", "has a probekit_track while the Scene carries its own track"};
      }
      extras["probekit_track"] = track_json(*scene.track);
    }
    if (!options_.scene_extras_json.empty() || scene.track.has_value()) sc["extras"] = std::move(extras);
    doc_["scene"] = 0;
    doc_["scenes"] = Json::array({sc});
    if (!nodes_.empty()) doc_["nodes"] = std::move(nodes_);
    if (!meshes_.empty()) doc_["meshes"] = std::move(meshes_);
    if (!materials_.empty()) doc_["materials"] = std::move(materials_);
    if (!textures_.empty()) doc_["textures"] = std::move(textures_);
    if (!images_.empty()) doc_["images"] = std::move(images_);
    if (!samplers_.empty()) doc_["samplers"] = std::move(samplers_);
    if (!cameras_.empty()) doc_["cameras"] = std::move(cameras_);
    if (!accessors_.empty()) doc_["accessors"] = std::move(accessors_);
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    if (bin_.size() > std::numeric_limits<std::uint32_t>::max() - (1u << 20)) {
      return Error{"", "buffers[0]", "the binary buffer would exceed the 4 GiB a GLB can hold", ErrorKind::limit};
    }
    if (!views_.empty()) doc_["bufferViews"] = std::move(views_);
    if (!bin_.empty()) doc_["buffers"] = Json::array({{{"byteLength", bin_.size()}}});
    if (!lights_.empty()) {
      doc_["extensions"]["KHR_lights_punctual"]["lights"] = std::move(lights_);
      used_.push_back("KHR_lights_punctual");
    }
    if (!used_.empty()) doc_["extensionsUsed"] = used_;
    return container();
  }

 private:
  std::size_t add_node(Json node) {
    nodes_.push_back(std::move(node));
    return nodes_.size() - 1;
  }

  std::size_t add_view(const void* data, std::size_t size, int target) {
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    Json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", size}};
    if (target != 0) view["target"] = target;
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    bin_.insert(bin_.end(), bytes, bytes + size);
    views_.push_back(std::move(view));
    return views_.size() - 1;
  }

  std::size_t add_accessor(const void* data, std::size_t count, std::size_t bytes_per_element, int component,
                           const char* type, int target, Json extra = Json::object()) {
    Json a = {{"bufferView", add_view(data, count * bytes_per_element, target)},
              {"componentType", component},
              {"count", count},
              {"type", type}};
    for (auto& [key, value] : extra.items()) a[key] = value;
    accessors_.push_back(std::move(a));
    return accessors_.size() - 1;
  }

  std::size_t add_mesh(const Scene& scene, const Mesh& mesh) {
    Vec3 lo = mesh.positions.front(), hi = lo;
    for (const Vec3& p : mesh.positions) {
      lo = min(lo, p);
      hi = max(hi, p);
    }
    Json attributes = Json::object();
    attributes["POSITION"] = add_accessor(mesh.positions.data(), mesh.positions.size(), 12, kFloat, "VEC3",
                                          kArrayBuffer, {{"min", vec3(lo)}, {"max", vec3(hi)}});
    if (!mesh.normals.empty())
      attributes["NORMAL"] = add_accessor(mesh.normals.data(), mesh.normals.size(), 12, kFloat, "VEC3", kArrayBuffer);
    for (std::size_t k = 0; k < kMaxUvSets; ++k) {
      if (!mesh.uvs[k].empty()) {
        attributes["TEXCOORD_" + std::to_string(k)] =
            add_accessor(mesh.uvs[k].data(), mesh.uvs[k].size(), 8, kFloat, "VEC2", kArrayBuffer);
      }
    }
    if (!mesh.colors.empty())
      attributes["COLOR_0"] = add_accessor(mesh.colors.data(), mesh.colors.size(), 16, kFloat, "VEC4", kArrayBuffer);
    std::size_t indices = 0;
    if (mesh.positions.size() <= 65535) {
      std::vector<std::uint16_t> narrow(mesh.indices.begin(), mesh.indices.end());
      indices = add_accessor(narrow.data(), narrow.size(), 2, kUnsignedShort, "SCALAR", kElementArrayBuffer);
    } else {
      indices = add_accessor(mesh.indices.data(), mesh.indices.size(), 4, kUnsignedInt, "SCALAR", kElementArrayBuffer);
    }
    Json primitive = {{"attributes", std::move(attributes)}, {"indices", indices}};
    if (mesh.material < material_index_.size() && material_index_[mesh.material] >= 0)
      primitive["material"] = material_index_[mesh.material];
    (void)scene;
    meshes_.push_back({{"name", mesh.name}, {"primitives", Json::array({primitive})}});
    return meshes_.size() - 1;
  }

  std::size_t cube_mesh() {
    if (cube_mesh_ >= 0) return static_cast<std::size_t>(cube_mesh_);
    std::vector<Vec3> corners;
    for (int k = 0; k < 8; ++k)
      corners.push_back({(k & 1) ? 1.0f : -1.0f, (k & 2) ? 1.0f : -1.0f, (k & 4) ? 1.0f : -1.0f});
    // The 12 edges: pairs of corners that differ in one bit.
    std::vector<std::uint16_t> edges;
    for (std::uint16_t a = 0; a < 8; ++a) {
      for (const std::uint16_t bit : {std::uint16_t{1}, std::uint16_t{2}, std::uint16_t{4}}) {
        if ((a & bit) == 0) edges.insert(edges.end(), {a, static_cast<std::uint16_t>(a | bit)});
      }
    }
    const std::size_t pos = add_accessor(corners.data(), corners.size(), 12, kFloat, "VEC3", kArrayBuffer,
                                         {{"min", Json::array({-1, -1, -1})}, {"max", Json::array({1, 1, 1})}});
    const std::size_t idx = add_accessor(edges.data(), edges.size(), 2, kUnsignedShort, "SCALAR", kElementArrayBuffer);
    meshes_.push_back(
        {{"name", "probekit volume box"},
         {"primitives", Json::array({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}, {"mode", 1}}})}});
    cube_mesh_ = static_cast<std::int64_t>(meshes_.size() - 1);
    return meshes_.size() - 1;
  }

  Status textures_and_materials(const Scene& scene) {
    // Images: every Scene texture, as PNG in the buffer.
    for (std::size_t i = 0; i < scene.textures.size(); ++i) {
      const ImageRgba8& img = scene.textures[i].image;
      if (img.width <= 0 || img.height <= 0 ||
          img.pixels.size() != static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) * 4) {
        return Error{"", "textures[" + std::to_string(i) + "]", "empty or inconsistent image"};
      }
      std::vector<std::uint8_t> png;
      if (stbi_write_png_to_func(append_bytes, &png, img.width, img.height, 4, img.pixels.data(), img.width * 4) == 0 ||
          png.empty()) {
        return Error{"", "textures[" + std::to_string(i) + "]", "PNG encoding failed"};
      }
      images_.push_back({{"name", scene.textures[i].name},
                         {"bufferView", add_view(png.data(), png.size(), 0)},
                         {"mimeType", "image/png"}});
    }
    bool strength_used = false;
    material_index_.assign(scene.materials.size(), -1);
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
      const Material& m = scene.materials[i];
      if (m.is_default) continue;
      Json pbr = {{"baseColorFactor", Json::array({m.base_color_factor.r, m.base_color_factor.g, m.base_color_factor.b,
                                                   m.base_color_factor.a})},
                  {"metallicFactor", m.metallic_factor},
                  {"roughnessFactor", m.roughness_factor}};
      if (m.base_color_texture.present()) pbr["baseColorTexture"] = texture_ref(m.base_color_texture);
      Json mat = {{"name", m.name}, {"pbrMetallicRoughness", std::move(pbr)}};
      if (m.emissive_factor.x > 0.0f || m.emissive_factor.y > 0.0f || m.emissive_factor.z > 0.0f)
        mat["emissiveFactor"] = vec3(m.emissive_factor);
      if (m.emissive_texture.present()) mat["emissiveTexture"] = texture_ref(m.emissive_texture);
      if (m.emissive_strength != 1.0f) {
        mat["extensions"]["KHR_materials_emissive_strength"] = {{"emissiveStrength", m.emissive_strength}};
        strength_used = true;
      }
      if (m.alpha_mode == AlphaMode::mask) {
        mat["alphaMode"] = "MASK";
        mat["alphaCutoff"] = m.alpha_cutoff;
      } else if (m.alpha_mode == AlphaMode::blend) {
        mat["alphaMode"] = "BLEND";
      }
      if (m.double_sided) mat["doubleSided"] = true;
      materials_.push_back(std::move(mat));
      material_index_[i] = static_cast<std::int64_t>(materials_.size() - 1);
    }
    if (strength_used) used_.push_back("KHR_materials_emissive_strength");
    return Ok{};
  }

  Json texture_ref(const TextureRef& ref) {
    const TextureSampler& s = ref.sampler;
    const auto sampler_key =
        std::make_tuple(static_cast<int>(s.wrap_s), static_cast<int>(s.wrap_t), static_cast<int>(s.filter));
    auto sit = sampler_ids_.find(sampler_key);
    if (sit == sampler_ids_.end()) {
      const bool nearest = s.filter == TextureFilter::nearest;
      samplers_.push_back({{"magFilter", nearest ? 9728 : 9729},
                           {"minFilter", nearest ? 9728 : 9987},
                           {"wrapS", wrap_code(s.wrap_s)},
                           {"wrapT", wrap_code(s.wrap_t)}});
      sit = sampler_ids_.emplace(sampler_key, samplers_.size() - 1).first;
    }
    const auto texture_key = std::make_pair(static_cast<std::size_t>(ref.texture), sit->second);
    auto tit = texture_ids_.find(texture_key);
    if (tit == texture_ids_.end()) {
      textures_.push_back({{"sampler", sit->second}, {"source", texture_key.first}});
      tit = texture_ids_.emplace(texture_key, textures_.size() - 1).first;
    }
    Json out = {{"index", tit->second}};
    if (ref.uv_set != 0) out["texCoord"] = ref.uv_set;
    return out;
  }

  std::size_t add_light(const Light& light) {
    Json l = {{"name", light.name}, {"color", vec3(light.color)}, {"intensity", light.intensity}};
    switch (light.type) {
      case LightType::directional: l["type"] = "directional"; break;
      case LightType::point: l["type"] = "point"; break;
      case LightType::spot:
        l["type"] = "spot";
        l["spot"] = {{"innerConeAngle", light.inner_cone_angle}, {"outerConeAngle", light.outer_cone_angle}};
        break;
    }
    if (light.type != LightType::directional && std::isfinite(light.range)) l["range"] = light.range;
    lights_.push_back(std::move(l));
    Json node = {{"name", light.name}};
    if (light.type != LightType::directional) node["translation"] = vec3(light.position);
    if (light.type != LightType::point) node["rotation"] = quat(rotation_looking_along(light.direction));
    node["extensions"]["KHR_lights_punctual"] = {{"light", lights_.size() - 1}};
    if (!light.baked) node["extras"] = {{"probekit_light", "realtime"}};
    return add_node(std::move(node));
  }

  std::size_t add_camera(const Camera& camera) {
    Json c = {{"name", camera.name}};
    if (camera.type == CameraType::perspective) {
      c["type"] = "perspective";
      Json p = {{"yfov", camera.yfov}, {"znear", camera.znear}};
      if (camera.aspect_ratio > 0.0f) p["aspectRatio"] = camera.aspect_ratio;
      if (std::isfinite(camera.zfar)) p["zfar"] = camera.zfar;
      c["perspective"] = std::move(p);
    } else {
      c["type"] = "orthographic";
      c["orthographic"] = {
          {"xmag", camera.xmag}, {"ymag", camera.ymag}, {"znear", camera.znear}, {"zfar", camera.zfar}};
    }
    cameras_.push_back(std::move(c));
    return add_node({{"name", camera.name},
                     {"camera", cameras_.size() - 1},
                     {"translation", vec3(camera.position)},
                     {"rotation", quat(detail::quat_from_rotation(camera.orientation))}});
  }

  std::vector<std::uint8_t> container() const {
    std::string json = doc_.dump();
    while (json.size() % 4 != 0) json.push_back(' ');
    const std::size_t total = 12 + 8 + json.size() + (bin_.empty() ? 0 : 8 + bin_.size());
    std::vector<std::uint8_t> out;
    out.reserve(total);
    auto u32 = [&out](std::size_t v) {
      for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>((v >> (8 * k)) & 0xFF));
    };
    u32(0x46546C67u);  // "glTF"
    u32(2);
    u32(total);
    u32(json.size());
    u32(0x4E4F534Au);  // "JSON"
    out.insert(out.end(), json.begin(), json.end());
    if (!bin_.empty()) {
      u32(bin_.size());
      u32(0x004E4942u);  // "BIN\0"
      out.insert(out.end(), bin_.begin(), bin_.end());
    }
    return out;
  }

  const GltfExportOptions& options_;
  Json doc_ = Json::object();
  Json nodes_ = Json::array(), meshes_ = Json::array(), materials_ = Json::array(), textures_ = Json::array();
  Json images_ = Json::array(), samplers_ = Json::array(), cameras_ = Json::array(), accessors_ = Json::array();
  Json views_ = Json::array(), lights_ = Json::array();
  Json used_ = Json::array();
  std::vector<std::uint8_t> bin_;
  std::vector<std::int64_t> material_index_;
  std::map<std::tuple<int, int, int>, std::size_t> sampler_ids_;
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> texture_ids_;
  std::int64_t cube_mesh_ = -1;
};

}  // namespace

Result<std::vector<std::uint8_t>> export_glb(const Scene& scene, const GltfExportOptions& options) {
  if (Status s = validate_scene(scene); !s.ok()) return s.error();
  return GlbWriter(options).write(scene);
}

Status write_glb(const std::filesystem::path& path, const Scene& scene, const GltfExportOptions& options) {
  Result<std::vector<std::uint8_t>> bytes = export_glb(scene, options);
  if (!bytes.ok()) {
    Error e = bytes.error();
    e.file = path.string();
    return e;
  }
  return write_file_atomic(path, *bytes);
}

std::string volume_extras_json(const VolumeDescription& volume) { return volume_extras(volume).dump(); }

std::string volumes_sidecar_json(std::span<const VolumeDescription> volumes) {
  Json list = Json::array();
  for (const VolumeDescription& v : volumes) {
    Json item = {{"name", v.name},
                 {"centre", vec3(v.box.centre)},
                 {"half_extents", vec3(v.box.half_extents)},
                 {"rotation", quat(normalize(v.box.rotation))}};
    volume_fields(item, v, "");
    list.push_back(std::move(item));
  }
  const Json doc = {{"version", 1}, {"volumes", std::move(list)}};
  return doc.dump(1) + "\n";
}

}  // namespace probekit::scene
