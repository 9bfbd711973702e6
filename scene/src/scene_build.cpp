// Flattening a glTF 2.0 document into world-space meshes, materials, lights, cameras and probe
// volumes (glTF 2.0 sections 3.5 nodes, 3.7 meshes, 3.9 materials, 3.8 textures, 3.10 cameras;
// KHR_lights_punctual; EXT_mesh_gpu_instancing; KHR_materials_emissive_strength;
// KHR_materials_pbrSpecularGlossiness as a fallback; EXT_texture_webp sources;
// KHR_draco_mesh_compression primitives, draco_decode.h).
// gltf_import.h states the behaviour; the preflight has already checked every type and
// reference, so this file only checks what depends on the data (accessor contents, indices).
#include "scene_build.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>
#include <vector>

#include "accessor_read.h"
#include "draco_decode.h"
#include "mesh_repair.h"
#include "probekit/runtime/core/bytes.h"
#include "probekit/scene/image_decode.h"
#include "probekit/scene/uri.h"
#include "transform.h"
#include "volume_fields.h"

namespace probekit::scene::detail {
namespace {

std::string at(const char* collection, std::size_t i) {
  return std::string(collection) + "[" + std::to_string(i) + "]";
}

float clamp01(double v) { return static_cast<float>(std::clamp(v, 0.0, 1.0)); }

// Geometry of one primitive in its mesh's local space, shared by all instances of a node.
struct DecodedPrimitive {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  std::array<std::vector<Uv>, kMaxUvSets> uvs;
  std::vector<Rgba> colors;
  std::vector<std::uint32_t> triangles;  // three indices per triangle
  std::uint32_t material = 0;
};

// What a node's probekit_light extra (or its nearest ancestor's) says about its lights.
enum class LightMode : std::uint8_t { unset, baked, realtime };

class SceneBuilder {
 public:
  SceneBuilder(const BuildContext& ctx, Scene& scene)
      : ctx_(ctx),
        doc_(*ctx.doc),
        model_(*ctx.model),
        options_(*ctx.options),
        file_(*ctx.file),
        scene_(scene),
        accessors_{ctx.model, ctx.file} {}

  Status build() {
    compute_parents();
    if (auto s = build_materials(); !s) return s;
    auto roots = choose_roots();
    if (auto s = read_scene_sky(); !s) return s;
    if (auto s = read_scene_track(); !s) return s;
    if (auto s = traverse(roots); !s) return s;
    update_bounds(scene_);
    return Ok{};
  }

 private:
  Error error(const std::string& element, std::string message, ErrorKind kind = ErrorKind::malformed) const {
    return Error{file_, element, std::move(message), kind};
  }
  void warn(std::string element, std::string message) { scene_.report.warn(std::move(element), std::move(message)); }

  // The JSON of nodes[i] (for extras and extensions).
  const Json& node_json(std::size_t i) const { return doc_["nodes"][i]; }

  void compute_parents() {
    parents_.assign(model_.nodes.size(), -1);
    for (std::size_t i = 0; i < model_.nodes.size(); ++i) {
      for (int child : model_.nodes[i].children) parents_[static_cast<std::size_t>(child)] = static_cast<int>(i);
    }
  }

  // ---- materials and textures ---------------------------------------------------------------

  Status build_materials() {
    const Json* materials = find_member(doc_, "materials");
    for (std::size_t i = 0; i < model_.materials.size(); ++i) {
      const tinygltf::Material& g = model_.materials[i];
      const std::string element = at("materials", i);
      Material m;
      m.name = g.name;
      const auto& bc = g.pbrMetallicRoughness.baseColorFactor;
      if (bc.size() == 4) m.base_color_factor = {clamp01(bc[0]), clamp01(bc[1]), clamp01(bc[2]), clamp01(bc[3])};
      m.metallic_factor = clamp01(g.pbrMetallicRoughness.metallicFactor);
      m.roughness_factor = clamp01(g.pbrMetallicRoughness.roughnessFactor);
      if (g.emissiveFactor.size() == 3) {
        m.emissive_factor = {clamp01(g.emissiveFactor[0]), clamp01(g.emissiveFactor[1]), clamp01(g.emissiveFactor[2])};
      }
      const Json* ext = materials != nullptr ? find_member((*materials)[i], "extensions") : nullptr;
      if (ext != nullptr) {
        if (const Json* es = find_member(*ext, "KHR_materials_emissive_strength")) {
          if (const Json* v = find_member(*es, "emissiveStrength")) m.emissive_strength = v->get<float>();
        }
      }
      m.alpha_mode =
          g.alphaMode == "MASK" ? AlphaMode::mask : (g.alphaMode == "BLEND" ? AlphaMode::blend : AlphaMode::opaque);
      m.alpha_cutoff = static_cast<float>(std::max(0.0, g.alphaCutoff));
      m.double_sided = g.doubleSided;
      const Json* spec_gloss = ext != nullptr ? find_member(*ext, kSpecularGlossiness) : nullptr;
      if (spec_gloss != nullptr && find_member((*materials)[i], "pbrMetallicRoughness") == nullptr) {
        if (auto s = apply_specular_glossiness(*spec_gloss, element, m); !s) return s;
      } else {
        auto base = resolve_texture(g.pbrMetallicRoughness.baseColorTexture,
                                    element + ".pbrMetallicRoughness.baseColorTexture");
        if (!base) return base.error();
        m.base_color_texture = *base;
      }
      auto emissive = resolve_texture(g.emissiveTexture, element + ".emissiveTexture");
      if (!emissive) return emissive.error();
      m.emissive_texture = *emissive;
      scene_.materials.push_back(std::move(m));
    }
    return Ok{};
  }

  static constexpr const char* kSpecularGlossiness = "KHR_materials_pbrSpecularGlossiness";

  // A material with no pbrMetallicRoughness but KHR_materials_pbrSpecularGlossiness: the diffuse
  // colour and texture are the albedo a baker needs, so they become the base colour; the
  // surface is taken as a dielectric (metallic 0) with roughness 1 - glossiness. Specular colour
  // and the specular-glossiness texture are not converted (a warning says so).
  Status apply_specular_glossiness(const Json& sg, const std::string& element, Material& m) {
    const std::string where = element + ".extensions." + kSpecularGlossiness;
    m.base_color_factor = {1.0f, 1.0f, 1.0f, 1.0f};
    if (const Json* d = find_member(sg, "diffuseFactor")) {
      m.base_color_factor = {clamp01((*d)[0].get<double>()), clamp01((*d)[1].get<double>()),
                             clamp01((*d)[2].get<double>()), clamp01((*d)[3].get<double>())};
    }
    m.metallic_factor = 0.0f;
    m.roughness_factor = 1.0f - clamp01(sg.value("glossinessFactor", 1.0));
    if (const Json* t = find_member(sg, "diffuseTexture")) {
      tinygltf::TextureInfo info;
      info.index = t->value("index", -1);
      info.texCoord = t->value("texCoord", 0);
      if (const Json* te = find_member(*t, "extensions"); te != nullptr && find_member(*te, "KHR_texture_transform")) {
        info.extensions["KHR_texture_transform"] = tinygltf::Value();
      }
      auto base = resolve_texture(info, where + ".diffuseTexture");
      if (!base) return base.error();
      m.base_color_texture = *base;
    }
    warn(element, std::string(kSpecularGlossiness) +
                      " converted: diffuse as base colour, metallic 0, roughness 1 - glossiness (specular colour "
                      "ignored)");
    return Ok{};
  }

  std::uint32_t default_material() {
    if (!default_material_) {
      Material m;  // glTF 2.0 section 3.9.6: white, metallic 1, roughness 1, opaque, single-sided
      m.name = "(default)";
      m.is_default = true;
      default_material_ = static_cast<std::uint32_t>(scene_.materials.size());
      scene_.materials.push_back(std::move(m));
    }
    return *default_material_;
  }

  Result<TextureRef> resolve_texture(const tinygltf::TextureInfo& info, const std::string& element) {
    TextureRef ref;
    if (info.index < 0 || !options_.decode_textures) return ref;
    if (info.extensions.count("KHR_texture_transform") != 0) {
      warn(element, "KHR_texture_transform is ignored: the texture is sampled untransformed");
    }
    if (info.texCoord < 0 || static_cast<std::size_t>(info.texCoord) >= kMaxUvSets) {
      warn(element,
           "TEXCOORD_" + std::to_string(info.texCoord) + " is not supported (only sets 0 and 1); texture ignored");
      return ref;
    }
    const tinygltf::Texture& texture = model_.textures[static_cast<std::size_t>(info.index)];
    const int source = texture_source(static_cast<std::size_t>(info.index));
    if (source < 0) {
      warn(element, "textures[" + std::to_string(info.index) +
                        "] has no PNG, JPEG or WebP source (it may need an image extension); texture ignored");
      return ref;
    }
    if (texture.sampler >= 0) {
      const tinygltf::Sampler& s = model_.samplers[static_cast<std::size_t>(texture.sampler)];
      auto wrap = [](int mode) {
        return mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE
                   ? WrapMode::clamp_to_edge
                   : (mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT ? WrapMode::mirrored_repeat : WrapMode::repeat);
      };
      ref.sampler.wrap_s = wrap(s.wrapS);
      ref.sampler.wrap_t = wrap(s.wrapT);
      ref.sampler.filter =
          s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST ? TextureFilter::nearest : TextureFilter::linear;
    }
    ref.uv_set = static_cast<std::uint32_t>(info.texCoord);
    auto image = decoded_image(static_cast<std::size_t>(source));
    if (!image) {
      if (options_.strict || over_texture_budget_) return image.error();
      warn(element, image.error().to_string() + "; the material keeps its factors (lenient mode)");
      return TextureRef{};
    }
    ref.texture = *image;
    return ref;
  }

  // The image a texture samples: its EXT_texture_webp source when it has one (a loader that
  // reads WebP takes it over the core source, which is then a PNG/JPEG fallback), else "source".
  int texture_source(std::size_t index) const {
    const Json& t = doc_["textures"][index];
    if (const Json* ext = find_member(t, "extensions")) {
      if (const Json* webp = find_member(*ext, "EXT_texture_webp")) return (*webp)["source"].get<int>();
    }
    return model_.textures[index].source;
  }

  // Counts an image's decoded size against ImportOptions::max_texture_bytes before it is decoded.
  Status reserve_texture_bytes(std::span<const std::uint8_t> bytes, const std::string& name,
                               const std::string& element) {
    if (options_.max_texture_bytes == 0) return Ok{};
    const auto size = read_image_size(bytes, name, options_.texture_limits);
    if (!size) return Ok{};  // decode_image_rgba8 reports the same error
    const std::uint64_t needed = texture_bytes_ + 2 * size->rgba8_bytes();
    if (needed > options_.max_texture_bytes) {
      over_texture_budget_ = true;  // a memory limit fails a lenient import too
      return error(element,
                   "decoding " + name + " (" + std::to_string(size->width) + " x " + std::to_string(size->height) +
                       ") would bring the decoded textures to " + format_bytes(needed) +
                       ", more than the memory limit of " + format_bytes(options_.max_texture_bytes),
                   ErrorKind::limit);
    }
    texture_bytes_ += size->rgba8_bytes();
    return Ok{};
  }

  // Index into scene.textures of glTF image `index`, decoding it on first use.
  Result<std::int32_t> decoded_image(std::size_t index) {
    if (auto it = image_cache_.find(index); it != image_cache_.end()) {
      if (it->second.ok()) return it->second;
      return it->second.error();
    }
    auto result = decode_image(index);
    image_cache_.emplace(index, result);
    return result;
  }

  Result<std::int32_t> decode_image(std::size_t index) {
    const tinygltf::Image& image = model_.images[index];
    const std::string element = at("images", index);
    std::vector<std::uint8_t> storage;
    std::span<const std::uint8_t> bytes;
    std::string name = image.name.empty() ? element : image.name;
    if (image.bufferView >= 0) {
      const tinygltf::BufferView& view = model_.bufferViews[static_cast<std::size_t>(image.bufferView)];
      auto span =
          checked_subspan(model_.buffers[static_cast<std::size_t>(view.buffer)].data, view.byteOffset, view.byteLength);
      if (!span) return error(element, "bufferView " + std::to_string(image.bufferView) + " runs past its buffer");
      bytes = *span;
    } else if (!image.uri.empty()) {
      if (image.name.empty()) name = is_data_uri(image.uri) ? element : image.uri;
      if (is_data_uri(image.uri)) {
        auto data = decode_data_uri(image.uri);
        if (!data) return error(element + ".uri", data.error().message);
        storage = std::move(data->bytes);
      } else {
        auto path = relative_uri_to_path(image.uri, options_.allow_paths_outside_folder);
        if (!path) return error(element + ".uri", path.error().message, path.error().kind);
        auto data = (*ctx_.resources)(*path);
        if (!data)
          return error(element + ".uri", "cannot read '" + *path + "': " + data.error().message, data.error().kind);
        storage = std::move(*data);
      }
      bytes = storage;
    } else {
      bytes = image.image;  // a data URI tinygltf decoded (gltf_load.cpp keeps the bytes)
    }
    if (bytes.empty()) return error(element, "the image is empty");
    if (Status s = reserve_texture_bytes(bytes, name, element); !s.ok()) return s.error();
    auto decoded = decode_image_rgba8(bytes, name, options_.texture_limits);
    if (!decoded) return error(element, decoded.error().message, decoded.error().kind);
    TextureImage texture;
    texture.name = std::move(name);
    texture.image = std::move(*decoded);
    texture.encoding = ColorEncoding::srgb;  // only base colour and emissive images are decoded
    scene_.textures.push_back(std::move(texture));
    return static_cast<std::int32_t>(scene_.textures.size() - 1);
  }

  // ---- the scene's sky (extras.probekit_sky of the imported scene) --------------------------

  // The default scene's extras member `key` (probekit_sky, probekit_track), or nullptr; `where`
  // gets its path.
  const Json* scene_extra(const char* key, JsonPath* where) const {
    const Json* scenes = find_member(doc_, "scenes");
    if (scenes == nullptr || !scenes->is_array() || scenes->empty()) return nullptr;
    const std::size_t index = model_.defaultScene >= 0 ? static_cast<std::size_t>(model_.defaultScene) : 0;
    if (index >= scenes->size()) return nullptr;
    const Json* extras = find_member((*scenes)[index], "extras");
    const Json* value = extras != nullptr && extras->is_object() ? find_member(*extras, key) : nullptr;
    *where = JsonPath{&file_, at("scenes", index) + ".extras." + key};
    return value;
  }

  Status read_scene_sky() {
    JsonPath where;
    const Json* sky = scene_extra("probekit_sky", &where);
    if (sky == nullptr) return Ok{};
    if (!sky->is_object()) return where.error("must be an object");
    SceneSky out;
    for (const auto& [key, target] : {std::pair<const char*, Vec3*>{"sky_radiance", &out.sky_radiance},
                                      std::pair<const char*, Vec3*>{"ground_radiance", &out.ground_radiance}}) {
      const Json* value = find_member(*sky, key);
      if (value == nullptr) return where.error(std::string("has no \"") + key + "\"");
      auto v = read_vec3(*value, where.member(key));
      if (!v) return v.error();
      if (v->x < 0.0f || v->y < 0.0f || v->z < 0.0f) return where.member(key).error("a radiance cannot be negative");
      *target = *v;
    }
    scene_.sky = out;
    return Ok{};
  }

  // ---- the scene's track (extras.probekit_track of the imported scene) ----------------------

  Status read_scene_track() {
    JsonPath where;
    const Json* track = scene_extra("probekit_track", &where);
    if (track == nullptr) return Ok{};
    if (!track->is_object()) return where.error("must be an object, found " + describe_kind(*track));
    auto member = [&](const char* key) -> Result<const Json*> {
      const Json* value = find_member(*track, key);
      if (value == nullptr) return where.error(std::string("has no \"") + key + "\"");
      return value;
    };
    auto plan_json = member("plan_length");
    if (!plan_json) return plan_json.error();
    auto plan_length = read_float(**plan_json, where.member("plan_length"));
    if (!plan_length) return plan_length.error();
    auto width_json = member("road_width");
    if (!width_json) return width_json.error();
    auto road_width = read_float(**width_json, where.member("road_width"));
    if (!road_width) return road_width.error();

    // Counts first, so that an over-long array is refused before it is copied.
    auto array_of = [&](const char* key) -> Result<const Json*> {
      auto value = member(key);
      if (!value) return value.error();
      if (!(*value)->is_array()) return where.member(key).error("expected an array, found " + describe_kind(**value));
      if ((*value)->size() > kMaxCentrelinePoints) {
        return where.member(key).error("more than " + std::to_string(kMaxCentrelinePoints) + " entries",
                                       ErrorKind::limit);
      }
      return value;
    };
    auto points_json = array_of("points");
    if (!points_json) return points_json.error();
    auto banks_json = array_of("banks");
    if (!banks_json) return banks_json.error();
    std::vector<Vec3> points;
    points.reserve((*points_json)->size());
    for (std::size_t i = 0; i < (*points_json)->size(); ++i) {
      auto p = read_vec3((**points_json)[i], where.member("points").index(i));
      if (!p) return p.error();
      points.push_back(*p);
    }
    std::vector<float> banks;
    banks.reserve((*banks_json)->size());
    for (std::size_t i = 0; i < (*banks_json)->size(); ++i) {
      auto b = read_float((**banks_json)[i], where.member("banks").index(i));
      if (!b) return b.error();
      banks.push_back(*b);
    }
    auto prefixed = [&](const Error& e) { return Error{file_, where.element + "." + e.element, e.message, e.kind}; };
    if (Status s = validate_centreline(points, banks, *plan_length); !s) return prefixed(s.error());

    SceneTrack out;
    out.centreline = TrackCentreline(std::move(points), std::move(banks), *plan_length);
    out.road_width = *road_width;
    if (const Json* tunnels = find_member(*track, "tunnels")) {
      if (!tunnels->is_array())
        return where.member("tunnels").error("expected an array, found " + describe_kind(*tunnels));
      if (tunnels->size() > kMaxCentrelinePoints) {
        return where.member("tunnels").error("more than " + std::to_string(kMaxCentrelinePoints) + " entries",
                                             ErrorKind::limit);
      }
      for (std::size_t i = 0; i < tunnels->size(); ++i) {
        auto range = read_float_array((*tunnels)[i], 2, where.member("tunnels").index(i));
        if (!range) return range.error();
        out.tunnels.push_back({(*range)[0], (*range)[1]});
      }
    }
    if (Status s = validate_scene_track(out); !s) return prefixed(s.error());
    scene_.track = std::move(out);
    return Ok{};
  }

  // ---- traversal ----------------------------------------------------------------------------

  std::vector<int> choose_roots() {
    if (model_.defaultScene >= 0) return model_.scenes[static_cast<std::size_t>(model_.defaultScene)].nodes;
    if (!model_.scenes.empty()) {
      if (model_.scenes.size() > 1) warn("scene", "the file names no default scene; scenes[0] is imported");
      return model_.scenes[0].nodes;
    }
    std::vector<int> roots;
    for (std::size_t i = 0; i < model_.nodes.size(); ++i) {
      if (parents_[i] < 0) roots.push_back(static_cast<int>(i));
    }
    if (!roots.empty()) warn("scenes", "the file has no scenes; every root node is imported");
    return roots;
  }

  Affine local_transform(const tinygltf::Node& node) const {
    if (node.matrix.size() == 16) return Affine::from_column_major(node.matrix.data());
    std::array<double, 3> t{0, 0, 0};
    std::array<double, 4> q{0, 0, 0, 1};
    std::array<double, 3> s{1, 1, 1};
    if (node.translation.size() == 3) t = {node.translation[0], node.translation[1], node.translation[2]};
    if (node.scale.size() == 3) s = {node.scale[0], node.scale[1], node.scale[2]};
    if (node.rotation.size() == 4) {
      const double len = std::sqrt(node.rotation[0] * node.rotation[0] + node.rotation[1] * node.rotation[1] +
                                   node.rotation[2] * node.rotation[2] + node.rotation[3] * node.rotation[3]);
      q = {node.rotation[0] / len, node.rotation[1] / len, node.rotation[2] / len, node.rotation[3] / len};
    }
    return Affine::from_trs(t, q, s);
  }

  Status traverse(const std::vector<int>& roots) {
    // Depth first, children in file order, without recursion (hierarchies can be deep).
    struct Item {
      int node;
      Affine parent;
    };
    std::vector<Item> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, Affine::identity()});
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      const auto index = static_cast<std::size_t>(item.node);
      const tinygltf::Node& node = model_.nodes[index];
      const Affine world = item.parent * local_transform(node);
      if (!world.finite()) return error(at("nodes", index), "the node's world transform is not finite");
      if (auto s = visit(index, world); !s) return s;
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) stack.push_back({*it, world});
    }
    return Ok{};
  }

  Status visit(std::size_t index, const Affine& world) {
    const tinygltf::Node& node = model_.nodes[index];
    const std::string element = at("nodes", index);
    bool is_volume = false;
    if (const Json* extras = find_member(node_json(index), "extras")) {
      const JsonPath where{&file_, element + ".extras"};
      auto fields = read_volume_extras(*extras, where);
      if (!fields) return fields.error();
      if (*fields) {
        is_volume = true;
        bool sheared = false;
        auto box = box_from_transform(world, JsonPath{&file_, element}, &sheared);
        if (!box) return box.error();
        if (sheared) warn(element, "the volume's transform has shear; the nearest box is used");
        auto volume = finish_volume(**fields, *box, node.name, element, JsonPath{&file_, element});
        if (!volume) return volume.error();
        scene_.volumes.push_back(std::move(*volume));
      }
    }
    if (node.mesh >= 0) {
      if (is_volume) {
        // The cube an artist sees in the editor is the volume, not scenery.
        check_volume_cube(index);
      } else if (auto s = emit_mesh(index, world); !s) {
        return s;
      }
    }
    if (const Json* ext = find_member(node_json(index), "extensions")) {
      if (const Json* light = find_member(*ext, "KHR_lights_punctual")) {
        if (auto s = emit_light(index, (*light)["light"].get<std::size_t>(), world); !s) return s;
      }
    }
    if (node.camera >= 0) {
      if (!is_finite(world.translation())) return error(element, "the camera's position is not finite");
      emit_camera(index, world);
    }
    return Ok{};
  }

  // The box of a volume comes from its node's transform. When the node's mesh is not the unit
  // cube [-1, 1]^3 (an artist scaled it in Edit Mode, or applied the scale), the box the artist
  // sees differs from the volume: say so. Uses the POSITION accessors' min/max, when present.
  void check_volume_cube(std::size_t node_index) {
    const Json* accessors = find_member(doc_, "accessors");
    const tinygltf::Mesh& mesh = model_.meshes[static_cast<std::size_t>(model_.nodes[node_index].mesh)];
    for (const tinygltf::Primitive& prim : mesh.primitives) {
      const auto it = prim.attributes.find("POSITION");
      if (it == prim.attributes.end() || accessors == nullptr) continue;
      const Json& a = (*accessors)[static_cast<std::size_t>(it->second)];
      const Json* lo = find_member(a, "min");
      const Json* hi = find_member(a, "max");
      if (lo == nullptr || hi == nullptr || lo->size() != 3 || hi->size() != 3) continue;
      for (std::size_t k = 0; k < 3; ++k) {
        if (std::fabs((*lo)[k].get<double>() + 1.0) > 1e-3 || std::fabs((*hi)[k].get<double>() - 1.0) > 1e-3) {
          warn(at("nodes", node_index),
               "the volume's mesh is not the unit cube [-1, 1]^3; the volume follows the node's "
               "transform, not the mesh (scale the cube in Object Mode and do not apply the scale)");
          return;
        }
      }
    }
  }

  // ---- lights and cameras -------------------------------------------------------------------

  Status emit_light(std::size_t node_index, std::size_t light_index, const Affine& world) {
    const tinygltf::Light& g = model_.lights[light_index];
    const std::string element = at("nodes", node_index);
    Light light;
    light.name = !g.name.empty() ? g.name : model_.nodes[node_index].name;
    light.type =
        g.type == "directional" ? LightType::directional : (g.type == "spot" ? LightType::spot : LightType::point);
    if (g.color.size() == 3) light.color = {clamp01(g.color[0]), clamp01(g.color[1]), clamp01(g.color[2])};
    light.intensity = static_cast<float>(g.intensity);
    if (g.range > 0.0) light.range = static_cast<float>(g.range);
    if (light.type == LightType::spot) {
      light.inner_cone_angle = static_cast<float>(g.spot.innerConeAngle);
      light.outer_cone_angle = static_cast<float>(g.spot.outerConeAngle);
    }
    light.position = world.translation();
    if (!is_finite(light.position)) return error(element, "the light's position is not finite");
    const Vec3 direction = world.apply_vector({0.0f, 0.0f, -1.0f});
    if (!(length(direction) > 0.0f) || !is_finite(direction)) {
      return error(element, "the light's node transform has no direction (zero scale)");
    }
    light.direction = normalize(direction);
    light.node = static_cast<std::int32_t>(node_index);
    light.light_index = static_cast<std::int32_t>(light_index);
    auto mode = light_mode(node_index);
    if (!mode) return mode.error();
    if (*mode != LightMode::unset) light.baked = *mode == LightMode::baked;
    scene_.lights.push_back(std::move(light));
    return Ok{};
  }

  // A node's own probekit_light extra: unset when it has none.
  Result<LightMode> own_light_mode(std::size_t node) const {
    const Json* extras = find_member(node_json(node), "extras");
    const Json* mode = extras != nullptr ? find_member(*extras, "probekit_light") : nullptr;
    if (mode == nullptr) return LightMode::unset;
    if (mode->is_string() && mode->get<std::string>() == "baked") return LightMode::baked;
    if (mode->is_string() && mode->get<std::string>() == "realtime") return LightMode::realtime;
    return error(at("nodes", node) + ".extras.probekit_light",
                 "expected \"baked\" or \"realtime\", found " +
                     (mode->is_string() ? "\"" + mode->get<std::string>() + "\"" : describe_kind(*mode)));
  }

  // The mode of the nearest node from `node` up to the root that says. Each node's answer is
  // kept, so a walk stops at the first node an earlier walk passed: many lights deep in one
  // chain cost the chain's length once, not once per light.
  Result<LightMode> light_mode(std::size_t node) {
    if (light_modes_.empty()) light_modes_.assign(model_.nodes.size(), std::nullopt);
    std::vector<std::size_t> path;
    LightMode found = LightMode::unset;
    for (int n = static_cast<int>(node); n >= 0; n = parents_[static_cast<std::size_t>(n)]) {
      const auto k = static_cast<std::size_t>(n);
      if (light_modes_[k]) {
        found = *light_modes_[k];
        break;
      }
      auto own = own_light_mode(k);
      if (!own) return own.error();
      path.push_back(k);
      if (*own != LightMode::unset) {
        found = *own;
        break;
      }
    }
    for (const std::size_t k : path) light_modes_[k] = found;
    return found;
  }

  void emit_camera(std::size_t node_index, const Affine& world) {
    const tinygltf::Camera& g = model_.cameras[static_cast<std::size_t>(model_.nodes[node_index].camera)];
    Camera camera;
    camera.name = !g.name.empty() ? g.name : model_.nodes[node_index].name;
    camera.node = static_cast<std::int32_t>(node_index);
    if (g.type == "orthographic") {
      camera.type = CameraType::orthographic;
      camera.xmag = static_cast<float>(g.orthographic.xmag);
      camera.ymag = static_cast<float>(g.orthographic.ymag);
      camera.znear = static_cast<float>(g.orthographic.znear);
      camera.zfar = static_cast<float>(g.orthographic.zfar);
    } else {
      camera.yfov = static_cast<float>(g.perspective.yfov);
      camera.aspect_ratio = static_cast<float>(g.perspective.aspectRatio);
      camera.znear = static_cast<float>(g.perspective.znear);
      if (g.perspective.zfar > 0.0) camera.zfar = static_cast<float>(g.perspective.zfar);
    }
    camera.position = world.translation();
    // The rotation part of the node's transform (scale removed, axes made orthonormal).
    const Vec3 back = normalize(world.apply_vector({0, 0, 1}));
    Vec3 up = world.apply_vector({0, 1, 0});
    up = normalize(up - back * dot(up, back));
    if (!(length(back) > 0.5f) || !(length(up) > 0.5f)) {
      warn(at("nodes", node_index), "the camera's node transform is degenerate; it looks down -Z");
      camera.orientation = Mat3::identity();
    } else {
      camera.orientation = Mat3::from_columns(cross(up, back), up, back);
    }
    scene_.cameras.push_back(std::move(camera));
  }

  // ---- meshes -------------------------------------------------------------------------------

  // The per-instance transforms of EXT_mesh_gpu_instancing (identity alone without it).
  Result<std::vector<Affine>> instance_transforms(std::size_t node_index) {
    const Json* ext = find_member(node_json(node_index), "extensions");
    const Json* inst = ext != nullptr ? find_member(*ext, "EXT_mesh_gpu_instancing") : nullptr;
    if (inst == nullptr) return std::vector<Affine>{Affine::identity()};
    const Json& attributes = (*inst)["attributes"];
    const std::string element = at("nodes", node_index) + ".extensions.EXT_mesh_gpu_instancing.attributes";
    std::vector<float> t, r, s;
    std::optional<std::size_t> count;
    struct Channel {
      const char* name;
      int components;
      std::vector<float>* out;
    };
    for (const Channel& c : {Channel{"TRANSLATION", 3, &t}, Channel{"ROTATION", 4, &r}, Channel{"SCALE", 3, &s}}) {
      const Json* a = find_member(attributes, c.name);
      if (a == nullptr) continue;
      const int accessor = a->get<int>();
      auto status = read_accessor_floats(
          accessors_, accessor, c.components,
          c.components == 4 ? std::initializer_list<int>{TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                                                         TINYGLTF_COMPONENT_TYPE_SHORT}
                            : std::initializer_list<int>{TINYGLTF_COMPONENT_TYPE_FLOAT},
          element + "." + c.name, *c.out);
      if (!status) return status.error();
      const std::size_t n = c.out->size() / static_cast<std::size_t>(c.components);
      if (count && *count != n) {
        return error(element + "." + c.name,
                     "has " + std::to_string(n) + " instances, the other attributes " + std::to_string(*count));
      }
      count = n;
    }
    if (!count) return std::vector<Affine>{Affine::identity()};
    std::vector<Affine> out;
    out.reserve(*count);
    for (std::size_t i = 0; i < *count; ++i) {
      std::array<double, 3> tt{0, 0, 0}, ss{1, 1, 1};
      std::array<double, 4> q{0, 0, 0, 1};
      if (!t.empty()) tt = {t[3 * i], t[3 * i + 1], t[3 * i + 2]};
      if (!s.empty()) ss = {s[3 * i], s[3 * i + 1], s[3 * i + 2]};
      if (!r.empty()) {
        const double x = r[4 * i], y = r[4 * i + 1], z = r[4 * i + 2], w = r[4 * i + 3];
        const double len = std::sqrt(x * x + y * y + z * z + w * w);
        if (!(len > 1e-6) || !std::isfinite(len)) {
          return error(element + ".ROTATION", "instance " + std::to_string(i) + " has a zero or non-finite rotation");
        }
        q = {x / len, y / len, z / len, w / len};
      }
      out.push_back(Affine::from_trs(tt, q, ss));
    }
    return out;
  }

  // Upper bound on the triangles a primitive makes, from its accessor counts (before decoding).
  std::uint64_t triangle_estimate(const tinygltf::Primitive& p, const Json& prim_json) const {
    const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
    std::uint64_t n = 0;
    if (const int indices = index_accessor(p, prim_json); indices >= 0) {
      n = accessor_count(accessors_, indices);
    } else if (auto it = p.attributes.find("POSITION"); it != p.attributes.end()) {
      n = accessor_count(accessors_, it->second);
    }
    if (mode == TINYGLTF_MODE_TRIANGLES) return n / 3;
    if (mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN) return n >= 3 ? n - 2 : 0;
    return 0;
  }

  Status emit_mesh(std::size_t node_index, const Affine& world) {
    const tinygltf::Node& node = model_.nodes[node_index];
    const auto mesh_index = static_cast<std::size_t>(node.mesh);
    const tinygltf::Mesh& mesh = model_.meshes[mesh_index];
    const std::string node_element = at("nodes", node_index);
    auto instances = instance_transforms(node_index);
    if (!instances) return instances.error();
    if (instances->size() > 1) scene_.report.instances_expanded += instances->size();
    if (node.skin >= 0) warn(node_element, "skin ignored: the mesh is imported in its bind pose");
    if (std::any_of(mesh.primitives.begin(), mesh.primitives.end(),
                    [](const tinygltf::Primitive& p) { return !p.targets.empty(); })) {
      warn(node_element, "morph targets ignored: the base shape is imported");
    }

    const std::string node_name = node.name.empty() ? node_element : node.name;
    const std::string mesh_name = mesh.name.empty() ? at("meshes", mesh_index) : mesh.name;
    for (std::size_t k = 0; k < mesh.primitives.size(); ++k) {
      const tinygltf::Primitive& prim = mesh.primitives[k];
      const std::string element = at("meshes", mesh_index) + ".primitives[" + std::to_string(k) + "]";
      const Json& prim_json = doc_["meshes"][mesh_index]["primitives"][k];
      const auto budget = checked_mul_add(triangle_estimate(prim, prim_json), instances->size(), triangles_);
      if (!budget || *budget > options_.max_triangles) {
        return error(node_element,
                     "the scene would have more than " + std::to_string(options_.max_triangles) +
                         " triangles (ImportOptions::max_triangles) after flattening " + element,
                     ErrorKind::limit);
      }
      auto decoded = decode_primitive(prim, prim_json, element);
      if (!decoded) return decoded.error();
      if (!*decoded) continue;
      const DecodedPrimitive& d = **decoded;

      RepairCounts counts;
      std::size_t emitted = 0;
      for (std::size_t i = 0; i < instances->size(); ++i) {
        const Affine transform = world * (*instances)[i];
        Mesh out;
        out.name = node_name + "/" + mesh_name + (mesh.primitives.size() > 1 ? "#" + std::to_string(k) : std::string());
        out.source =
            node_element + " " + element + (instances->size() > 1 ? " instance " + std::to_string(i) : std::string());
        out.material = d.material;
        out.node = static_cast<std::int32_t>(node_index);
        out.instance = static_cast<std::uint32_t>(i);
        out.positions.resize(d.positions.size());
        for (std::size_t v = 0; v < d.positions.size(); ++v) out.positions[v] = transform.apply_point(d.positions[v]);
        if (!d.normals.empty()) {
          const Mat3 n = transform.normal_matrix();
          out.normals.resize(d.normals.size());
          for (std::size_t v = 0; v < d.normals.size(); ++v) out.normals[v] = normalize(n * d.normals[v]);
        }
        out.uvs = d.uvs;
        out.colors = d.colors;
        out.indices = d.triangles;
        if (transform.determinant() < 0.0) {
          // A mirror turns counter-clockwise into clockwise: swap two corners of every triangle.
          for (std::size_t t = 0; t + 2 < out.indices.size(); t += 3) std::swap(out.indices[t + 1], out.indices[t + 2]);
        }
        repair_mesh(out, counts);
        if (out.indices.empty()) continue;
        triangles_ += out.triangle_count();
        scene_.meshes.push_back(std::move(out));
        ++emitted;
      }
      report_repairs(node_element + " " + element, counts);
      if (emitted == 0) warn(node_element + " " + element, "no triangles are left after the repairs; nothing imported");
    }
    return Ok{};
  }

  void report_repairs(const std::string& element, const RepairCounts& c) {
    ImportReport& r = scene_.report;
    r.degenerate_triangles_dropped += c.degenerate;
    r.nonfinite_triangles_dropped += c.nonfinite;
    r.normals_repaired += c.normals;
    if (c.degenerate > 0)
      warn(element, std::to_string(c.degenerate) + " degenerate triangles dropped (zero area or a repeated vertex)");
    if (c.nonfinite > 0)
      warn(element, std::to_string(c.nonfinite) + " triangles with NaN or infinite positions dropped");
    if (c.normals > 0)
      warn(element, std::to_string(c.normals) + " zero or non-finite normals replaced by face normals");
    if (c.normals_dropped) warn(element, "normals could not be repaired; the mesh is flat-shaded");
    if (c.uvs_fixed) warn(element, "non-finite texture coordinates set to 0");
    if (c.colors_fixed) warn(element, "non-finite vertex colours set to 1");
  }

  // Reads one primitive's vertices and builds its triangle list (still in mesh space). nullopt
  // when the primitive is skipped (points, lines, no positions in lenient mode).
  Result<std::optional<DecodedPrimitive>> decode_primitive(const tinygltf::Primitive& prim, const Json& prim_json,
                                                           const std::string& element) {
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      static constexpr const char* kNames[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
      warn(element, std::string(kNames[std::clamp(mode, 0, 3)]) + " primitive skipped (only triangles are imported)");
      ++scene_.report.primitives_skipped;
      return std::optional<DecodedPrimitive>{};
    }
    const auto position = prim.attributes.find("POSITION");
    if (position == prim.attributes.end()) {
      if (options_.strict) return error(element + ".attributes", "missing required attribute POSITION");
      warn(element, "primitive without POSITION skipped (lenient mode)");
      ++scene_.report.primitives_skipped;
      return std::optional<DecodedPrimitive>{};
    }
    const std::string attributes = element + ".attributes";
    std::optional<DracoGeometry> draco;
    if (const Json* ext = find_member(prim_json, "extensions")) {
      if (const Json* dj = find_member(*ext, "KHR_draco_mesh_compression")) {
        auto decoded = decode_draco(prim, *dj, position->second, index_accessor(prim, prim_json),
                                    element + ".extensions.KHR_draco_mesh_compression");
        if (!decoded) return decoded.error();
        draco = std::move(*decoded);
      }
    }
    draco_ = draco ? &*draco : nullptr;
    DecodedPrimitive d;
    Status s = read_vertices(prim, position->second, attributes, d);
    if (s.ok()) s = assign_material(prim, attributes, d);
    if (s.ok()) s = build_triangles(prim, mode, element, attributes, d);
    draco_ = nullptr;
    if (!s.ok()) return s.error();
    return std::optional<DecodedPrimitive>{std::move(d)};
  }

  // The primitive's indices accessor, or -1. tinygltf does not see those of Draco primitives
  // (gltf_import.cpp hides them: they have no bufferView), so they are read from the JSON.
  static int index_accessor(const tinygltf::Primitive& p, const Json& prim_json) {
    if (p.indices >= 0) return p.indices;
    const Json* indices = find_member(prim_json, "indices");
    return indices != nullptr ? indices->get<int>() : -1;
  }

  static int accessor_components(const tinygltf::Accessor& a) {
    return a.type == TINYGLTF_TYPE_SCALAR ? 1 : (a.type >= 2 && a.type <= 4 ? a.type : 0);
  }

  // The Draco mesh of a KHR_draco_mesh_compression primitive: the attributes the importer reads
  // (POSITION, NORMAL, TEXCOORD_0/1, COLOR_0) that the extension maps, and the triangles. Its
  // decoded size, from the accessors, is checked against max_decompressed_bytes first.
  Result<DracoGeometry> decode_draco(const tinygltf::Primitive& prim, const Json& ext, int position, int indices,
                                     const std::string& element) {
    std::vector<DracoAttributeRequest> wanted;
    std::uint64_t floats_per_vertex = 0;
    for (const char* name : {"POSITION", "NORMAL", "TEXCOORD_0", "TEXCOORD_1", "COLOR_0"}) {
      const Json* id = find_member(ext["attributes"], name);
      const auto it = prim.attributes.find(name);
      if (id == nullptr || it == prim.attributes.end()) continue;
      const int components = accessor_components(model_.accessors[static_cast<std::size_t>(it->second)]);
      wanted.push_back({name, id->get<std::uint32_t>(), components});
      floats_per_vertex += static_cast<std::uint64_t>(components);
    }
    DracoExpectation expected;
    expected.vertex_count = accessor_count(accessors_, position);
    expected.index_count = indices >= 0 ? accessor_count(accessors_, indices) : 0;
    const auto bytes = checked_mul_add(expected.vertex_count, 4 * floats_per_vertex, 4 * expected.index_count);
    if (!bytes || *bytes > options_.max_decompressed_bytes) {
      return error(element,
                   "the decoded mesh would take more than the limit of " +
                       std::to_string(options_.max_decompressed_bytes) + " bytes for decompressed data",
                   ErrorKind::limit);
    }
    const auto view_index = ext["bufferView"].get<std::size_t>();
    const tinygltf::BufferView& view = model_.bufferViews[view_index];
    auto span =
        checked_subspan(model_.buffers[static_cast<std::size_t>(view.buffer)].data, view.byteOffset, view.byteLength);
    if (!span) return error(element, "bufferView " + std::to_string(view_index) + " runs past its buffer");
    return decode_draco_mesh(*span, wanted, expected, file_, element);
  }

  // Attribute values from the primitive's Draco mesh when it maps `name`, else from the
  // accessor (read_accessor_floats).
  Status read_attribute(int accessor, const std::string& name, int components, std::initializer_list<int> allowed,
                        const std::string& element, std::vector<float>& values) {
    if (draco_ != nullptr) {
      if (auto it = draco_->attributes.find(name); it != draco_->attributes.end()) {
        if (accessor_components(model_.accessors[static_cast<std::size_t>(accessor)]) != components) {
          return error(element, "accessor " + std::to_string(accessor) + " has the wrong type for " + name);
        }
        values = it->second;
        return Ok{};
      }
    }
    return read_accessor_floats(accessors_, accessor, components, allowed, element, values);
  }

  // The primitive's POSITION (accessor `position`) and its optional NORMAL, TEXCOORD_n and
  // COLOR_0, each with as many elements as POSITION.
  Status read_vertices(const tinygltf::Primitive& prim, int position, const std::string& attributes,
                       DecodedPrimitive& d) {
    const std::initializer_list<int> kAnyType = {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                                                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                                                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};
    std::vector<float> values;
    if (auto s = read_attribute(position, "POSITION", 3, kAnyType, attributes + ".POSITION", values); !s)
      return s.error();
    const std::size_t n = values.size() / 3;
    d.positions.resize(n);
    for (std::size_t v = 0; v < n; ++v) d.positions[v] = {values[3 * v], values[3 * v + 1], values[3 * v + 2]};

    auto same_count = [&](const std::string& name, std::size_t count) -> Status {
      if (count != n) {
        return error(attributes + "." + name,
                     "has " + std::to_string(count) + " elements but POSITION has " + std::to_string(n));
      }
      return Ok{};
    };
    if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
      if (auto s = read_attribute(
              it->second, "NORMAL", 3,
              {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT},
              attributes + ".NORMAL", values);
          !s) {
        return s.error();
      }
      if (auto s = same_count("NORMAL", values.size() / 3); !s) return s.error();
      d.normals.resize(n);
      for (std::size_t v = 0; v < n; ++v) d.normals[v] = {values[3 * v], values[3 * v + 1], values[3 * v + 2]};
    }
    for (std::size_t set = 0; set < kMaxUvSets; ++set) {
      const std::string name = "TEXCOORD_" + std::to_string(set);
      auto it = prim.attributes.find(name);
      if (it == prim.attributes.end()) continue;
      if (auto s = read_attribute(it->second, name, 2, kAnyType, attributes + "." + name, values); !s) return s.error();
      if (auto s = same_count(name, values.size() / 2); !s) return s.error();
      d.uvs[set].resize(n);
      for (std::size_t v = 0; v < n; ++v) d.uvs[set][v] = {values[2 * v], values[2 * v + 1]};
    }
    if (auto it = prim.attributes.find("COLOR_0"); it != prim.attributes.end()) {
      const int components = model_.accessors[static_cast<std::size_t>(it->second)].type == TINYGLTF_TYPE_VEC3 ? 3 : 4;
      if (auto s = read_attribute(it->second, "COLOR_0", components,
                                  {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT},
                                  attributes + ".COLOR_0", values);
          !s) {
        return s.error();
      }
      const auto stride = static_cast<std::size_t>(components);
      if (auto s = same_count("COLOR_0", values.size() / stride); !s) return s.error();
      d.colors.resize(n);
      for (std::size_t v = 0; v < n; ++v) {
        const float* c = &values[stride * v];
        d.colors[v] = {c[0], c[1], c[2], components == 4 ? c[3] : 1.0f};
      }
    }
    return Ok{};
  }

  // The primitive's material, and the UV sets its textures need.
  Status assign_material(const tinygltf::Primitive& prim, const std::string& attributes, DecodedPrimitive& d) {
    const std::size_t n = d.positions.size();
    if (prim.material >= 0) {
      d.material = static_cast<std::uint32_t>(prim.material);
      const Material& m = scene_.materials[d.material];
      for (const TextureRef* ref : {&m.base_color_texture, &m.emissive_texture}) {
        if (!ref->present() || !d.uvs[ref->uv_set].empty()) continue;
        const std::string message = "materials[" + std::to_string(prim.material) + "] samples TEXCOORD_" +
                                    std::to_string(ref->uv_set) + ", which the primitive does not have";
        if (options_.strict) return error(attributes, message);
        warn(attributes, message + "; zeros are used (lenient mode)");
        d.uvs[ref->uv_set].assign(n, Uv{});
      }
    } else {
      d.material = default_material();
    }
    return Ok{};
  }

  // The triangle list of a list, strip or fan, with out-of-range triangles an error (strict) or
  // dropped.
  Status build_triangles(const tinygltf::Primitive& prim, int mode, const std::string& element,
                         const std::string& attributes, DecodedPrimitive& d) {
    const std::size_t n = d.positions.size();
    std::vector<std::uint32_t> indices;
    if (draco_ != nullptr) {
      indices = draco_->indices;
    } else if (prim.indices >= 0) {
      if (auto s = read_accessor_indices(accessors_, prim.indices, element + ".indices", indices); !s) return s.error();
    } else {
      indices.resize(n);
      for (std::size_t v = 0; v < n; ++v) indices[v] = static_cast<std::uint32_t>(v);
    }
    if (mode == TINYGLTF_MODE_TRIANGLES && indices.size() % 3 != 0) {
      const std::string message = std::to_string(indices.size()) + (prim.indices >= 0 ? " indices" : " vertices") +
                                  " is not a whole number of triangles";
      if (options_.strict) return error(prim.indices >= 0 ? element + ".indices" : attributes + ".POSITION", message);
      warn(element, message + "; the last " + std::to_string(indices.size() % 3) + " are dropped (lenient mode)");
    }
    auto corner = [&](std::size_t t, int c) -> std::size_t {
      // glTF 2.0 section 3.7.2.1: strip triangle i is (i, i + 1 + i%2, i + 2 - i%2), fan
      // triangle i is (i + 1, i + 2, 0).
      if (mode == TINYGLTF_MODE_TRIANGLES) return 3 * t + static_cast<std::size_t>(c);
      if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        const std::size_t odd = t % 2;
        return c == 0 ? t : (c == 1 ? t + 1 + odd : t + 2 - odd);
      }
      return c == 0 ? t + 1 : (c == 1 ? t + 2 : 0);
    };
    const std::size_t triangles =
        mode == TINYGLTF_MODE_TRIANGLES ? indices.size() / 3 : (indices.size() >= 3 ? indices.size() - 2 : 0);
    d.triangles.reserve(3 * triangles);
    std::size_t out_of_range = 0;
    for (std::size_t t = 0; t < triangles; ++t) {
      const std::uint32_t tri[3] = {indices[corner(t, 0)], indices[corner(t, 1)], indices[corner(t, 2)]};
      if (tri[0] >= n || tri[1] >= n || tri[2] >= n) {
        const std::uint32_t bad = tri[0] >= n ? tri[0] : (tri[1] >= n ? tri[1] : tri[2]);
        if (options_.strict) {
          return error(prim.indices >= 0 ? element + ".indices" : element,
                       "index " + std::to_string(bad) + " in triangle " + std::to_string(t) +
                           " is out of range (the primitive has " + std::to_string(n) + " vertices)");
        }
        ++out_of_range;
        continue;
      }
      d.triangles.insert(d.triangles.end(), {tri[0], tri[1], tri[2]});
    }
    if (out_of_range > 0) {
      scene_.report.out_of_range_triangles_dropped += out_of_range;
      warn(element + ".indices",
           std::to_string(out_of_range) + " triangles with out-of-range indices dropped (lenient mode)");
    }
    return Ok{};
  }

  const BuildContext& ctx_;
  const Json& doc_;
  const tinygltf::Model& model_;
  const ImportOptions& options_;
  const std::string& file_;
  Scene& scene_;
  AccessorContext accessors_;
  std::vector<int> parents_;
  std::vector<std::optional<LightMode>> light_modes_;  // light_mode's answers, per node
  std::unordered_map<std::size_t, Result<std::int32_t>> image_cache_;
  const DracoGeometry* draco_ = nullptr;  // the Draco mesh of the primitive being decoded, if any
  std::optional<std::uint32_t> default_material_;
  std::uint64_t triangles_ = 0;
  std::uint64_t texture_bytes_ = 0;  // decoded textures so far, for max_texture_bytes
  bool over_texture_budget_ = false;
};

}  // namespace

Status build_scene(const BuildContext& context, Scene& scene) {
  try {
    return SceneBuilder(context, scene).build();
  } catch (const std::bad_alloc&) {
    return Error{*context.file, {}, "out of memory while building the scene", ErrorKind::out_of_memory};
  } catch (const std::exception& e) {
    // The preflight checks every type this file reads; this only turns a missed case into an
    // Error instead of letting an exception escape.
    return Error{*context.file, {}, std::string("invalid glTF: ") + e.what()};
  }
}

}  // namespace probekit::scene::detail
