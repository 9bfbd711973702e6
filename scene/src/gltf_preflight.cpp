// Structural checks of a glTF 2.0 document (types, ranges, references, node graph, required
// extensions) before tinygltf loads it; see gltf_preflight.h for why and what.
#include "gltf_preflight.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include "meshopt_decode.h"
#include "probekit/runtime/core/bytes.h"
#include "probekit/scene/uri.h"

namespace probekit::scene::detail {
namespace {

#define PROBEKIT_TRY(expr)                 \
  do {                                     \
    if (auto status_ = (expr); !status_) { \
      return status_.error();              \
    }                                      \
  } while (0)

constexpr std::array<std::string_view, 9> kSupportedExtensions = {
    "KHR_lights_punctual", "KHR_materials_emissive_strength", "EXT_mesh_gpu_instancing", "KHR_mesh_quantization",
    // Accepted but not applied: textures are sampled without their transform (a warning says
    // so). A baker's albedo lookup is the only thing it affects.
    "KHR_texture_transform",
    // Compressed geometry and images (meshopt_decode.h, draco_decode.h, image_decode.h).
    "EXT_meshopt_compression", "KHR_draco_mesh_compression", "EXT_texture_webp",
    // Read only where a material has no pbrMetallicRoughness: diffuse as base colour.
    "KHR_materials_pbrSpecularGlossiness"};

constexpr std::array<std::string_view, 13> kCollections = {
    "accessors", "animations", "buffers",  "bufferViews", "cameras", "images",  "materials",
    "meshes",    "nodes",      "samplers", "scenes",      "skins",   "textures"};

constexpr double kQuaternionTolerance = 1e-3;

class Preflight {
 public:
  Preflight(const Json& doc, const PreflightContext& context) : doc_(doc), ctx_(context), root_{context.file, {}} {}

  Status run() {
    if (!doc_.is_object()) return root_.error("the glTF JSON is " + describe_kind(doc_) + ", not an object");
    PROBEKIT_TRY(check_asset());
    for (std::string_view name : kCollections) PROBEKIT_TRY(check_collection(doc_, name, root_));
    PROBEKIT_TRY(check_extensions());
    PROBEKIT_TRY(check_buffers());
    PROBEKIT_TRY(check_buffer_views());
    PROBEKIT_TRY(check_accessors());
    PROBEKIT_TRY(check_images());
    PROBEKIT_TRY(check_samplers());
    PROBEKIT_TRY(check_textures());
    PROBEKIT_TRY(check_materials());
    PROBEKIT_TRY(check_meshes());
    PROBEKIT_TRY(check_cameras());
    PROBEKIT_TRY(check_lights());
    PROBEKIT_TRY(check_nodes());
    PROBEKIT_TRY(check_scenes());
    if (count("skins") > 0)
      warn(root_.member("skins"), "skins are ignored: skinned meshes are imported in their bind pose");
    if (count("animations") > 0)
      warn(root_.member("animations"), "animations are ignored: the scene is imported at rest");
    return Ok{};
  }

 private:
  // ---- helpers -----------------------------------------------------------------------------

  void warn(const JsonPath& where, std::string message) const {
    if (ctx_.report != nullptr) ctx_.report->warn(where.element, std::move(message));
  }

  // A violation with an obvious repair: an Error in strict mode, a warning otherwise.
  Status soft(const JsonPath& where, const std::string& message, const std::string& repair) const {
    if (ctx_.strict) return where.error(message);
    warn(where, message + "; " + repair + " (lenient mode)");
    return Ok{};
  }

  std::size_t count(std::string_view collection) const {
    const Json* a = find_member(doc_, collection);
    return (a != nullptr && a->is_array()) ? a->size() : 0;
  }
  const Json& item(std::string_view collection, std::size_t i) const { return doc_[std::string(collection)][i]; }

  std::size_t light_count() const {
    const Json* ext = find_member(doc_, "extensions");
    const Json* khr = ext != nullptr ? find_member(*ext, "KHR_lights_punctual") : nullptr;
    const Json* lights = khr != nullptr ? find_member(*khr, "lights") : nullptr;
    return (lights != nullptr && lights->is_array()) ? lights->size() : 0;
  }

  // `name` of `object`, if present, must be an array of objects.
  Status check_collection(const Json& object, std::string_view name, const JsonPath& where) const {
    const Json* a = find_member(object, name);
    if (a == nullptr) return Ok{};
    const JsonPath p = where.member(name);
    if (!a->is_array()) return p.error("expected an array, found " + describe_kind(*a));
    for (std::size_t i = 0; i < a->size(); ++i) {
      if (!(*a)[i].is_object()) return p.index(i).error("expected an object, found " + describe_kind((*a)[i]));
    }
    return Ok{};
  }

  Status require(const Json& object, std::string_view key, const JsonPath& where) const {
    if (find_member(object, key) == nullptr) return where.error("missing required property '" + std::string(key) + "'");
    return Ok{};
  }

  Status opt_string(const Json& object, std::string_view key, const JsonPath& where) const {
    if (const Json* v = find_member(object, key)) {
      if (auto s = read_string(*v, where.member(key)); !s) return s.error();
    }
    return Ok{};
  }

  Status opt_bool(const Json& object, std::string_view key, const JsonPath& where) const {
    if (const Json* v = find_member(object, key)) {
      if (auto s = read_bool(*v, where.member(key)); !s) return s.error();
    }
    return Ok{};
  }

  Status opt_object(const Json& object, std::string_view key, const JsonPath& where) const {
    if (const Json* v = find_member(object, key); v != nullptr && !v->is_object()) {
      return where.member(key).error("expected an object, found " + describe_kind(*v));
    }
    return Ok{};
  }

  // An optional unsigned integer in [lo, hi].
  Result<std::optional<std::uint64_t>> opt_uint(const Json& object, std::string_view key, const JsonPath& where,
                                                std::uint64_t lo = 0,
                                                std::uint64_t hi = std::numeric_limits<std::uint64_t>::max()) const {
    const Json* v = find_member(object, key);
    if (v == nullptr) return std::optional<std::uint64_t>{};
    auto u = read_uint(*v, where.member(key));
    if (!u) return u.error();
    if (*u < lo || *u > hi) {
      return where.member(key).error("value " + std::to_string(*u) + " is out of range [" + std::to_string(lo) + ", " +
                                     std::to_string(hi) + "]");
    }
    return std::optional<std::uint64_t>{*u};
  }

  // An optional integer that must be one of `allowed`.
  Status opt_enum(const Json& object, std::string_view key, const JsonPath& where,
                  std::initializer_list<std::uint64_t> allowed) const {
    auto v = opt_uint(object, key, where);
    if (!v) return v.error();
    if (*v && std::find(allowed.begin(), allowed.end(), **v) == allowed.end()) {
      return where.member(key).error("value " + std::to_string(**v) + " is not one the glTF specification allows");
    }
    return Ok{};
  }

  Status opt_enum_string(const Json& object, std::string_view key, const JsonPath& where,
                         std::initializer_list<std::string_view> allowed) const {
    const Json* v = find_member(object, key);
    if (v == nullptr) return Ok{};
    auto s = read_string(*v, where.member(key));
    if (!s) return s.error();
    if (std::find(allowed.begin(), allowed.end(), std::string_view(*s)) == allowed.end()) {
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      return where.member(key).error("\"" + *s + "\" is not one of " + list);
    }
    return Ok{};
  }

  // An index into a collection of `size` elements.
  Status check_index(const Json& value, const JsonPath& where, std::string_view target, std::size_t size) const {
    auto u = read_uint(value, where);
    if (!u) return u.error();
    if (*u >= size) {
      return where.error("refers to " + std::string(target) + "[" + std::to_string(*u) + "], but the file has " +
                         std::to_string(size) + " " + std::string(target));
    }
    return Ok{};
  }
  Status opt_ref(const Json& object, std::string_view key, const JsonPath& where, std::string_view target,
                 std::size_t size) const {
    if (const Json* v = find_member(object, key)) return check_index(*v, where.member(key), target, size);
    return Ok{};
  }
  Status opt_ref(const Json& object, std::string_view key, const JsonPath& where, std::string_view collection) const {
    return opt_ref(object, key, where, collection, count(collection));
  }

  // An optional array of exactly n numbers, each in [lo, hi] (soft when `soft_range`).
  Status opt_numbers(const Json& object, std::string_view key, std::size_t n, const JsonPath& where,
                     double lo = -std::numeric_limits<double>::infinity(),
                     double hi = std::numeric_limits<double>::infinity(), bool soft_range = false) const {
    const Json* v = find_member(object, key);
    if (v == nullptr) return Ok{};
    auto a = read_float_array(*v, n, where.member(key));
    if (!a) return a.error();
    for (std::size_t i = 0; i < n; ++i) {
      const double x = static_cast<double>((*a)[i]);
      if (x < lo || x > hi) {
        const std::string message =
            "value " + std::to_string(x) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        if (!soft_range) return where.member(key).index(i).error(message);
        PROBEKIT_TRY(soft(where.member(key).index(i), message, "clamped"));
      }
    }
    return Ok{};
  }

  Status opt_number(const Json& object, std::string_view key, const JsonPath& where, double lo, double hi,
                    bool soft_range = false, bool exclusive_lo = false) const {
    const Json* v = find_member(object, key);
    if (v == nullptr) return Ok{};
    auto d = read_float(*v, where.member(key));
    if (!d) return d.error();
    const double x = static_cast<double>(*d);
    if (x < lo || x > hi || (exclusive_lo && x == lo)) {
      const std::string message = "value " + std::to_string(x) + " is out of range " + (exclusive_lo ? "(" : "[") +
                                  std::to_string(lo) + ", " + std::to_string(hi) + "]";
      if (!soft_range) return where.member(key).error(message);
      PROBEKIT_TRY(soft(where.member(key), message, "clamped"));
    }
    return Ok{};
  }

  // An optional array of unique indices into `target`.
  Status opt_index_list(const Json& object, std::string_view key, const JsonPath& where, std::string_view target,
                        std::size_t size) const {
    const Json* v = find_member(object, key);
    if (v == nullptr) return Ok{};
    const JsonPath p = where.member(key);
    if (!v->is_array()) return p.error("expected an array, found " + describe_kind(*v));
    std::vector<std::uint64_t> seen;
    seen.reserve(v->size());
    for (std::size_t i = 0; i < v->size(); ++i) {
      PROBEKIT_TRY(check_index((*v)[i], p.index(i), target, size));
      seen.push_back((*v)[i].get<std::uint64_t>());
    }
    std::sort(seen.begin(), seen.end());
    if (std::adjacent_find(seen.begin(), seen.end()) != seen.end())
      return p.error("lists the same " + std::string(target) + " twice");
    return Ok{};
  }

  // Common parts of every glTF object: name, extensions, extras.
  Status check_common(const Json& object, const JsonPath& where) const {
    PROBEKIT_TRY(opt_string(object, "name", where));
    PROBEKIT_TRY(opt_object(object, "extensions", where));
    return Ok{};
  }

  // ---- sections ----------------------------------------------------------------------------

  Status check_asset() const {
    const Json* asset = find_member(doc_, "asset");
    if (asset == nullptr) return root_.error("missing required property 'asset' (is this a glTF 2.0 file?)");
    const JsonPath p = root_.member("asset");
    if (!asset->is_object()) return p.error("expected an object, found " + describe_kind(*asset));
    PROBEKIT_TRY(require(*asset, "version", p));
    for (std::string_view key : {std::string_view("version"), std::string_view("minVersion")}) {
      const Json* v = find_member(*asset, key);
      if (v == nullptr) continue;
      if (v->is_number()) {
        // glTF 1.0 exporters wrote the version as a number.
        return p.member(key).error("unsupported: glTF version " + v->dump() +
                                       " (this importer reads glTF 2.x, whose version is a string such as \"2.0\")",
                                   ErrorKind::unsupported);
      }
      auto s = read_string(*v, p.member(key));
      if (!s) return s.error();
      // "major.minor"; only major version 2 exists and minor versions must stay compatible.
      const std::size_t dot = s->find('.');
      const std::string major = s->substr(0, dot);
      if (dot == std::string::npos || major.empty() || major.find_first_not_of("0123456789") != std::string::npos) {
        return p.member(key).error("\"" + *s + "\" is not a version of the form major.minor");
      }
      if (major != "2") {
        return p.member(key).error("unsupported: glTF version " + *s + " (this importer reads glTF 2.x)",
                                   ErrorKind::unsupported);
      }
      if (key == "minVersion" && s->substr(dot + 1) != "0") {
        return p.member(key).error("unsupported: the file needs glTF " + *s + "; this importer implements 2.0",
                                   ErrorKind::unsupported);
      }
    }
    return Ok{};
  }

  Status check_extensions() const {
    std::vector<std::string> used;
    for (std::string_view key : {std::string_view("extensionsUsed"), std::string_view("extensionsRequired")}) {
      const Json* v = find_member(doc_, key);
      if (v == nullptr) continue;
      const JsonPath p = root_.member(key);
      if (!v->is_array()) return p.error("expected an array of strings, found " + describe_kind(*v));
      for (std::size_t i = 0; i < v->size(); ++i) {
        auto s = read_string((*v)[i], p.index(i));
        if (!s) return s.error();
        if (key == "extensionsUsed") {
          used.push_back(*s);
          continue;
        }
        if (!is_supported_extension(*s)) {
          return p.index(i).error(
              "unsupported: the file requires extension " + *s + ", which this importer does not implement",
              ErrorKind::unsupported);
        }
        if (std::find(used.begin(), used.end(), *s) == used.end()) {
          PROBEKIT_TRY(soft(p.index(i), "required extension " + *s + " is not listed in extensionsUsed", "accepted"));
        }
      }
    }
    for (std::size_t i = 0; i < used.size(); ++i) {
      const std::string& name = used[i];
      // KHR_texture_transform is reported where a texture uses it (scene_build.cpp).
      if (!is_supported_extension(name)) {
        warn(root_.member("extensionsUsed").index(i), "extension " + name + " is not implemented and is ignored");
      }
    }
    if (const Json* ext = find_member(doc_, "extensions")) {
      const JsonPath p = root_.member("extensions");
      if (!ext->is_object()) return p.error("expected an object, found " + describe_kind(*ext));
      if (const Json* khr = find_member(*ext, "KHR_lights_punctual")) {
        const JsonPath kp = p.member("KHR_lights_punctual");
        if (!khr->is_object()) return kp.error("expected an object, found " + describe_kind(*khr));
        PROBEKIT_TRY(check_collection(*khr, "lights", kp));
      }
    }
    return Ok{};
  }

  // The buffer's EXT_meshopt_compression object, and the bytes a fallback buffer will take
  // (it is allocated at its byteLength and decoded into).
  Status check_meshopt_buffer(const Json& b, std::size_t i, std::uint64_t length, const JsonPath& p,
                              std::uint64_t& fallback_bytes) const {
    if (const Json* ext = find_member(b, "extensions")) {
      if (const Json* m = find_member(*ext, kMeshoptExtension)) {
        const JsonPath mp = p.member("extensions").member(kMeshoptExtension);
        if (!m->is_object()) return mp.error("expected an object, found " + describe_kind(*m));
        PROBEKIT_TRY(opt_bool(*m, "fallback", mp));
      }
    }
    if (!is_meshopt_fallback_buffer(doc_, i, ctx_.is_glb)) return Ok{};
    fallback_bytes += length;
    if (fallback_bytes > ctx_.max_decompressed_bytes) {
      return p.error("the EXT_meshopt_compression fallback buffers declare " + std::to_string(fallback_bytes) +
                         " bytes together, over the limit of " + std::to_string(ctx_.max_decompressed_bytes) +
                         " for decompressed data",
                     ErrorKind::limit);
    }
    return Ok{};
  }

  Status check_buffers() const {
    const JsonPath base = root_.member("buffers");
    std::uint64_t fallback_bytes = 0;
    for (std::size_t i = 0; i < count("buffers"); ++i) {
      const Json& b = item("buffers", i);
      const JsonPath p = base.index(i);
      PROBEKIT_TRY(check_common(b, p));
      PROBEKIT_TRY(require(b, "byteLength", p));
      auto length = opt_uint(b, "byteLength", p, 1);
      if (!length) return length.error();
      PROBEKIT_TRY(opt_string(b, "uri", p));
      PROBEKIT_TRY(check_meshopt_buffer(b, i, **length, p, fallback_bytes));
      if (find_member(b, "uri") != nullptr || is_meshopt_fallback_buffer(doc_, i, ctx_.is_glb)) continue;
      // No URI: the GLB's BIN chunk, which only the first buffer of a GLB may use.
      if (!ctx_.is_glb) return p.error("buffer has no uri (only the first buffer of a .glb may omit it)");
      if (i != 0) return p.error("only the first buffer of a .glb may omit its uri");
      if (!ctx_.glb_bin_size) return p.error("buffer refers to the GLB's BIN chunk, but the file has none");
      if (**length > *ctx_.glb_bin_size) {
        return p.error("byteLength " + std::to_string(**length) + " exceeds the GLB BIN chunk of " +
                       std::to_string(*ctx_.glb_bin_size) + " bytes");
      }
      if (*ctx_.glb_bin_size - **length > 3) {
        PROBEKIT_TRY(soft(p,
                          "the GLB BIN chunk is " + std::to_string(*ctx_.glb_bin_size) +
                              " bytes, more than byteLength " + std::to_string(**length) + " plus padding",
                          "the extra bytes are ignored"));
      }
    }
    return Ok{};
  }

  Status check_buffer_views() const {
    const JsonPath base = root_.member("bufferViews");
    for (std::size_t i = 0; i < count("bufferViews"); ++i) {
      const Json& v = item("bufferViews", i);
      const JsonPath p = base.index(i);
      PROBEKIT_TRY(check_common(v, p));
      PROBEKIT_TRY(require(v, "buffer", p));
      PROBEKIT_TRY(require(v, "byteLength", p));
      PROBEKIT_TRY(opt_ref(v, "buffer", p, "buffers"));
      auto offset = opt_uint(v, "byteOffset", p);
      if (!offset) return offset.error();
      auto length = opt_uint(v, "byteLength", p, 1);
      if (!length) return length.error();
      auto stride = opt_uint(v, "byteStride", p, 4, 252);
      if (!stride) return stride.error();
      if (*stride && **stride % 4 != 0) return p.member("byteStride").error("byteStride must be a multiple of 4");
      if (auto target = opt_uint(v, "target", p); !target) {
        return target.error();
      } else if (*target && **target != 34962 && **target != 34963) {
        PROBEKIT_TRY(
            soft(p.member("target"), "value " + std::to_string(**target) + " is not a buffer-view target", "ignored"));
      }
      const Json& buffer = item("buffers", v["buffer"].get<std::size_t>());
      const std::uint64_t buffer_length = buffer["byteLength"].get<std::uint64_t>();
      const std::uint64_t off = offset->value_or(0);
      if (!range_fits(off, **length, buffer_length)) {
        return p.error("bytes " + std::to_string(off) + " + " + std::to_string(**length) +
                       " run past the end of buffer " + std::to_string(v["buffer"].get<std::size_t>()) + " (" +
                       std::to_string(buffer_length) + " bytes)");
      }
      PROBEKIT_TRY(check_meshopt_view(v, **length, *stride, p));
    }
    return Ok{};
  }

  // A view's EXT_meshopt_compression object against the extension's rules, and a view in a
  // fallback buffer (which has no bytes of its own) against having one.
  Status check_meshopt_view(const Json& v, std::uint64_t length, std::optional<std::uint64_t> view_stride,
                            const JsonPath& p) const {
    const Json* ext = find_member(v, "extensions");
    const Json* m = ext != nullptr ? find_member(*ext, kMeshoptExtension) : nullptr;
    const auto buffer = v["buffer"].get<std::size_t>();
    if (m == nullptr) {
      if (is_meshopt_fallback_buffer(doc_, buffer, ctx_.is_glb)) {
        return p.error("refers to buffer " + std::to_string(buffer) +
                       ", an EXT_meshopt_compression fallback buffer without data, but is not compressed");
      }
      return Ok{};
    }
    const JsonPath mp = p.member("extensions").member(kMeshoptExtension);
    if (!m->is_object()) return mp.error("expected an object, found " + describe_kind(*m));
    for (std::string_view key : {"buffer", "byteLength", "byteStride", "count", "mode"})
      PROBEKIT_TRY(require(*m, key, mp));
    PROBEKIT_TRY(opt_ref(*m, "buffer", mp, "buffers"));
    PROBEKIT_TRY(opt_enum_string(*m, "mode", mp, {"ATTRIBUTES", "TRIANGLES", "INDICES"}));
    PROBEKIT_TRY(opt_enum_string(*m, "filter", mp, {"NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL"}));
    auto offset = opt_uint(*m, "byteOffset", mp);
    if (!offset) return offset.error();
    auto compressed = opt_uint(*m, "byteLength", mp, 1);
    if (!compressed) return compressed.error();
    auto stride_value = opt_uint(*m, "byteStride", mp, 1, 256);
    if (!stride_value) return stride_value.error();
    auto count_value = opt_uint(*m, "count", mp, 1);
    if (!count_value) return count_value.error();
    const std::uint64_t stride = **stride_value;
    const std::uint64_t n = **count_value;
    const std::string mode = (*m)["mode"].get<std::string>();
    const std::string filter = m->value("filter", std::string("NONE"));
    const JsonPath sp = mp.member("byteStride");
    if (mode == "ATTRIBUTES" && stride % 4 != 0) {
      return sp.error("byteStride " + std::to_string(stride) + " is not a multiple of 4 (mode ATTRIBUTES)");
    }
    if (mode != "ATTRIBUTES") {
      if (stride != 2 && stride != 4) return sp.error("byteStride must be 2 or 4 for index data (mode " + mode + ")");
      if (filter != "NONE") return mp.member("filter").error("mode " + mode + " allows no filter");
      if (mode == "TRIANGLES" && n % 3 != 0) {
        return mp.member("count").error("count " + std::to_string(n) + " is not a multiple of 3 (mode TRIANGLES)");
      }
    }
    if ((filter == "OCTAHEDRAL" && stride != 4 && stride != 8) || (filter == "QUATERNION" && stride != 8)) {
      return sp.error("byteStride " + std::to_string(stride) + " is not one the " + filter + " filter allows");
    }
    if (view_stride && *view_stride != stride) {
      return sp.error("byteStride " + std::to_string(stride) + " differs from the bufferView's " +
                      std::to_string(*view_stride));
    }
    if (auto size = checked_mul_add(n, stride, 0); !size || *size != length) {
      return mp.error("count x byteStride (" + std::to_string(n) + " x " + std::to_string(stride) +
                      ") is not the bufferView's byteLength " + std::to_string(length));
    }
    const auto source = (*m)["buffer"].get<std::size_t>();
    if (is_meshopt_fallback_buffer(doc_, source, ctx_.is_glb)) {
      return mp.member("buffer").error("refers to fallback buffer " + std::to_string(source) +
                                       ", which holds no compressed data");
    }
    const std::uint64_t source_length = item("buffers", source)["byteLength"].get<std::uint64_t>();
    if (!range_fits(offset->value_or(0), **compressed, source_length)) {
      return mp.error("compressed bytes " + std::to_string(offset->value_or(0)) + " + " + std::to_string(**compressed) +
                      " run past the end of buffer " + std::to_string(source) + " (" + std::to_string(source_length) +
                      " bytes)");
    }
    return Ok{};
  }

  Status check_accessors() const {
    const JsonPath base = root_.member("accessors");
    for (std::size_t i = 0; i < count("accessors"); ++i) {
      const Json& a = item("accessors", i);
      const JsonPath p = base.index(i);
      PROBEKIT_TRY(check_common(a, p));
      PROBEKIT_TRY(require(a, "componentType", p));
      PROBEKIT_TRY(require(a, "count", p));
      PROBEKIT_TRY(require(a, "type", p));
      PROBEKIT_TRY(opt_ref(a, "bufferView", p, "bufferViews"));
      PROBEKIT_TRY(opt_enum(a, "componentType", p, {5120, 5121, 5122, 5123, 5125, 5126}));
      PROBEKIT_TRY(opt_enum_string(a, "type", p, {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"}));
      auto n = opt_uint(a, "count", p, 1);
      if (!n) return n.error();
      auto offset = opt_uint(a, "byteOffset", p);
      if (!offset) return offset.error();
      if (*offset && find_member(a, "bufferView") == nullptr) {
        PROBEKIT_TRY(soft(p.member("byteOffset"), "byteOffset without a bufferView", "ignored"));
      }
      PROBEKIT_TRY(opt_bool(a, "normalized", p));
      const Json* normalized = find_member(a, "normalized");
      const auto component = a["componentType"].get<std::uint64_t>();
      if (normalized != nullptr && normalized->get<bool>() && (component == 5125 || component == 5126)) {
        PROBEKIT_TRY(
            soft(p.member("normalized"), "normalized is not allowed for FLOAT and UNSIGNED_INT components", "ignored"));
      }
      for (std::string_view key : {std::string_view("min"), std::string_view("max")}) {
        const Json* v = find_member(a, key);
        if (v != nullptr &&
            !(v->is_array() && std::all_of(v->begin(), v->end(), [](const Json& x) { return x.is_number(); }))) {
          return p.member(key).error("expected an array of numbers");
        }
      }
      if (const Json* sparse = find_member(a, "sparse")) {
        const JsonPath sp = p.member("sparse");
        if (!sparse->is_object()) return sp.error("expected an object, found " + describe_kind(*sparse));
        PROBEKIT_TRY(require(*sparse, "count", sp));
        PROBEKIT_TRY(require(*sparse, "indices", sp));
        PROBEKIT_TRY(require(*sparse, "values", sp));
        // tinygltf keeps the sparse count and offsets in an int.
        auto sparse_count = opt_uint(*sparse, "count", sp, 1, std::min<std::uint64_t>(**n, 0x7FFFFFFF));
        if (!sparse_count) return sparse_count.error();
        for (std::string_view part : {std::string_view("indices"), std::string_view("values")}) {
          const Json& o = (*sparse)[std::string(part)];
          const JsonPath pp = sp.member(part);
          if (!o.is_object()) return pp.error("expected an object, found " + describe_kind(o));
          PROBEKIT_TRY(require(o, "bufferView", pp));
          PROBEKIT_TRY(opt_ref(o, "bufferView", pp, "bufferViews"));
          auto off = opt_uint(o, "byteOffset", pp, 0, 0x7FFFFFFF);
          if (!off) return off.error();
          if (part == "indices") {
            PROBEKIT_TRY(require(o, "componentType", pp));
            PROBEKIT_TRY(opt_enum(o, "componentType", pp, {5121, 5123, 5125}));
          }
        }
      }
    }
    return Ok{};
  }

  Status check_images() const {
    const JsonPath base = root_.member("images");
    for (std::size_t i = 0; i < count("images"); ++i) {
      const Json& image = item("images", i);
      const JsonPath p = base.index(i);
      PROBEKIT_TRY(check_common(image, p));
      PROBEKIT_TRY(opt_string(image, "uri", p));
      PROBEKIT_TRY(opt_string(image, "mimeType", p));
      PROBEKIT_TRY(opt_ref(image, "bufferView", p, "bufferViews"));
      const bool has_uri = find_member(image, "uri") != nullptr;
      const bool has_view = find_member(image, "bufferView") != nullptr;
      if (has_uri == has_view) return p.error("an image needs exactly one of 'uri' and 'bufferView'");
      if (has_uri) {
        // tinygltf's base64 decoder stops quietly at the first bad character; check it here.
        const std::string& uri = image["uri"].get_ref<const std::string&>();
        if (is_data_uri(uri)) {
          if (auto size = data_uri_payload_size(uri); !size) {
            return p.member("uri").error("invalid data URI: " + size.error().message);
          } else if (*size == 0) {
            return p.member("uri").error("the data URI holds no bytes");
          } else if (*size > ctx_.max_data_uri_bytes) {
            return p.member("uri").error("the data URI holds " + std::to_string(*size) + " bytes, over the limit of " +
                                             std::to_string(ctx_.max_data_uri_bytes),
                                         ErrorKind::limit);
          }
        }
      }
      if (has_view && find_member(image, "mimeType") == nullptr) {
        PROBEKIT_TRY(soft(p, "an image in a bufferView needs a mimeType", "the format is recognised from the bytes"));
      }
    }
    return Ok{};
  }

  Status check_samplers() const {
    const JsonPath base = root_.member("samplers");
    for (std::size_t i = 0; i < count("samplers"); ++i) {
      const Json& s = item("samplers", i);
      const JsonPath p = base.index(i);
      PROBEKIT_TRY(check_common(s, p));
      PROBEKIT_TRY(opt_enum(s, "magFilter", p, {9728, 9729}));
      PROBEKIT_TRY(opt_enum(s, "minFilter", p, {9728, 9729, 9984, 9985, 9986, 9987}));
      PROBEKIT_TRY(opt_enum(s, "wrapS", p, {33071, 33648, 10497}));
      PROBEKIT_TRY(opt_enum(s, "wrapT", p, {33071, 33648, 10497}));
    }
    return Ok{};
  }

  Status check_textures() const {
    const JsonPath base = root_.member("textures");
    for (std::size_t i = 0; i < count("textures"); ++i) {
      const Json& t = item("textures", i);
      const JsonPath p = base.index(i);
      PROBEKIT_TRY(check_common(t, p));
      PROBEKIT_TRY(opt_ref(t, "sampler", p, "samplers"));
      PROBEKIT_TRY(opt_ref(t, "source", p, "images"));
      if (const Json* ext = find_member(t, "extensions")) {
        if (const Json* webp = find_member(*ext, "EXT_texture_webp")) {
          const JsonPath wp = p.member("extensions").member("EXT_texture_webp");
          if (!webp->is_object()) return wp.error("expected an object, found " + describe_kind(*webp));
          PROBEKIT_TRY(require(*webp, "source", wp));
          PROBEKIT_TRY(opt_ref(*webp, "source", wp, "images"));
        }
      }
    }
    return Ok{};
  }

  Status check_texture_info(const Json& object, std::string_view key, const JsonPath& where) const {
    const Json* info = find_member(object, key);
    if (info == nullptr) return Ok{};
    const JsonPath p = where.member(key);
    if (!info->is_object()) return p.error("expected an object, found " + describe_kind(*info));
    PROBEKIT_TRY(opt_object(*info, "extensions", p));
    PROBEKIT_TRY(require(*info, "index", p));
    PROBEKIT_TRY(opt_ref(*info, "index", p, "textures"));
    auto set = opt_uint(*info, "texCoord", p, 0, 1u << 16);
    if (!set) return set.error();
    for (std::string_view factor : {std::string_view("scale"), std::string_view("strength")}) {
      if (const Json* v = find_member(*info, factor)) {
        if (auto d = read_float(*v, p.member(factor)); !d) return d.error();
      }
    }
    return Ok{};
  }

  Status check_materials() const {
    const JsonPath base = root_.member("materials");
    for (std::size_t i = 0; i < count("materials"); ++i) {
      const Json& m = item("materials", i);
      const JsonPath p = base.index(i);
      PROBEKIT_TRY(check_common(m, p));
      if (const Json* pbr = find_member(m, "pbrMetallicRoughness")) {
        const JsonPath pp = p.member("pbrMetallicRoughness");
        if (!pbr->is_object()) return pp.error("expected an object, found " + describe_kind(*pbr));
        PROBEKIT_TRY(opt_numbers(*pbr, "baseColorFactor", 4, pp, 0.0, 1.0, true));
        PROBEKIT_TRY(opt_number(*pbr, "metallicFactor", pp, 0.0, 1.0, true));
        PROBEKIT_TRY(opt_number(*pbr, "roughnessFactor", pp, 0.0, 1.0, true));
        PROBEKIT_TRY(check_texture_info(*pbr, "baseColorTexture", pp));
        PROBEKIT_TRY(check_texture_info(*pbr, "metallicRoughnessTexture", pp));
      }
      PROBEKIT_TRY(check_texture_info(m, "normalTexture", p));
      PROBEKIT_TRY(check_texture_info(m, "occlusionTexture", p));
      PROBEKIT_TRY(check_texture_info(m, "emissiveTexture", p));
      PROBEKIT_TRY(opt_numbers(m, "emissiveFactor", 3, p, 0.0, 1.0, true));
      PROBEKIT_TRY(opt_enum_string(m, "alphaMode", p, {"OPAQUE", "MASK", "BLEND"}));
      PROBEKIT_TRY(opt_number(m, "alphaCutoff", p, 0.0, std::numeric_limits<double>::infinity(), true));
      PROBEKIT_TRY(opt_bool(m, "doubleSided", p));
      if (const Json* ext = find_member(m, "extensions")) {
        if (const Json* strength = find_member(*ext, "KHR_materials_emissive_strength")) {
          const JsonPath sp = p.member("extensions").member("KHR_materials_emissive_strength");
          if (!strength->is_object()) return sp.error("expected an object, found " + describe_kind(*strength));
          PROBEKIT_TRY(opt_number(*strength, "emissiveStrength", sp, 0.0, std::numeric_limits<double>::infinity()));
        }
        if (const Json* sg = find_member(*ext, "KHR_materials_pbrSpecularGlossiness")) {
          const JsonPath sp = p.member("extensions").member("KHR_materials_pbrSpecularGlossiness");
          if (!sg->is_object()) return sp.error("expected an object, found " + describe_kind(*sg));
          PROBEKIT_TRY(opt_numbers(*sg, "diffuseFactor", 4, sp, 0.0, 1.0, true));
          PROBEKIT_TRY(opt_numbers(*sg, "specularFactor", 3, sp, 0.0, 1.0, true));
          PROBEKIT_TRY(opt_number(*sg, "glossinessFactor", sp, 0.0, 1.0, true));
          PROBEKIT_TRY(check_texture_info(*sg, "diffuseTexture", sp));
          PROBEKIT_TRY(check_texture_info(*sg, "specularGlossinessTexture", sp));
        }
      }
    }
    return Ok{};
  }

  Status check_meshes() const {
    const JsonPath base = root_.member("meshes");
    const std::size_t accessors = count("accessors");
    for (std::size_t i = 0; i < count("meshes"); ++i) {
      const Json& mesh = item("meshes", i);
      const JsonPath p = base.index(i);
      PROBEKIT_TRY(check_common(mesh, p));
      PROBEKIT_TRY(require(mesh, "primitives", p));
      PROBEKIT_TRY(check_collection(mesh, "primitives", p));
      const Json& primitives = mesh["primitives"];
      if (primitives.empty()) return p.member("primitives").error("a mesh needs at least one primitive");
      if (const Json* w = find_member(mesh, "weights")) {
        if (!w->is_array()) return p.member("weights").error("expected an array of numbers");
      }
      for (std::size_t k = 0; k < primitives.size(); ++k) {
        const Json& prim = primitives[k];
        const JsonPath pp = p.member("primitives").index(k);
        PROBEKIT_TRY(opt_object(prim, "extensions", pp));
        PROBEKIT_TRY(require(prim, "attributes", pp));
        const Json& attributes = prim["attributes"];
        if (!attributes.is_object())
          return pp.member("attributes").error("expected an object, found " + describe_kind(attributes));
        for (auto it = attributes.begin(); it != attributes.end(); ++it) {
          PROBEKIT_TRY(check_index(it.value(), pp.member("attributes").member(it.key()), "accessors", accessors));
        }
        PROBEKIT_TRY(opt_ref(prim, "indices", pp, "accessors", accessors));
        PROBEKIT_TRY(opt_ref(prim, "material", pp, "materials"));
        if (auto mode = opt_uint(prim, "mode", pp, 0, 6); !mode) return mode.error();
        if (const Json* targets = find_member(prim, "targets")) {
          const JsonPath tp = pp.member("targets");
          if (!targets->is_array()) return tp.error("expected an array, found " + describe_kind(*targets));
          for (std::size_t t = 0; t < targets->size(); ++t) {
            const Json& target = (*targets)[t];
            if (!target.is_object()) return tp.index(t).error("expected an object, found " + describe_kind(target));
            for (auto it = target.begin(); it != target.end(); ++it) {
              PROBEKIT_TRY(check_index(it.value(), tp.index(t).member(it.key()), "accessors", accessors));
            }
          }
        }
        PROBEKIT_TRY(check_draco_primitive(prim, pp));
      }
    }
    return Ok{};
  }

  // A primitive's KHR_draco_mesh_compression object: the view with the compressed mesh, and
  // the Draco attribute ids of a subset of the primitive's attributes. Draco meshes are
  // triangle lists.
  Status check_draco_primitive(const Json& prim, const JsonPath& pp) const {
    const Json* ext = find_member(prim, "extensions");
    const Json* draco = ext != nullptr ? find_member(*ext, "KHR_draco_mesh_compression") : nullptr;
    if (draco == nullptr) return Ok{};
    const JsonPath dp = pp.member("extensions").member("KHR_draco_mesh_compression");
    if (!draco->is_object()) return dp.error("expected an object, found " + describe_kind(*draco));
    PROBEKIT_TRY(require(*draco, "bufferView", dp));
    PROBEKIT_TRY(require(*draco, "attributes", dp));
    PROBEKIT_TRY(opt_ref(*draco, "bufferView", dp, "bufferViews"));
    const Json& attributes = (*draco)["attributes"];
    const JsonPath ap = dp.member("attributes");
    if (!attributes.is_object()) return ap.error("expected an object, found " + describe_kind(attributes));
    for (auto it = attributes.begin(); it != attributes.end(); ++it) {
      if (auto id = read_uint(it.value(), ap.member(it.key())); !id) return id.error();
      if (find_member(prim["attributes"], it.key()) == nullptr) {
        return ap.member(it.key()).error("the primitive has no attribute " + it.key());
      }
    }
    if (const Json* mode = find_member(prim, "mode"); mode != nullptr && mode->get<std::uint64_t>() != 4) {
      return pp.member("mode").error("unsupported: a KHR_draco_mesh_compression primitive must be a triangle list",
                                     ErrorKind::unsupported);
    }
    return Ok{};
  }

  Status check_cameras() const {
    const JsonPath base = root_.member("cameras");
    for (std::size_t i = 0; i < count("cameras"); ++i) {
      const Json& c = item("cameras", i);
      const JsonPath p = base.index(i);
      PROBEKIT_TRY(check_common(c, p));
      PROBEKIT_TRY(require(c, "type", p));
      PROBEKIT_TRY(opt_enum_string(c, "type", p, {"perspective", "orthographic"}));
      const std::string type = c["type"].get<std::string>();
      PROBEKIT_TRY(require(c, type, p));
      const Json& proj = c[type];
      const JsonPath pp = p.member(type);
      if (!proj.is_object()) return pp.error("expected an object, found " + describe_kind(proj));
      constexpr double kInf = std::numeric_limits<double>::infinity();
      if (type == "perspective") {
        PROBEKIT_TRY(require(proj, "yfov", pp));
        PROBEKIT_TRY(require(proj, "znear", pp));
        PROBEKIT_TRY(opt_number(proj, "yfov", pp, 0.0, kPiD, false, true));
        PROBEKIT_TRY(opt_number(proj, "znear", pp, 0.0, kInf, false, true));
        PROBEKIT_TRY(opt_number(proj, "aspectRatio", pp, 0.0, kInf, false, true));
        PROBEKIT_TRY(opt_number(proj, "zfar", pp, 0.0, kInf, false, true));
      } else {
        for (std::string_view key : {"xmag", "ymag", "znear", "zfar"}) PROBEKIT_TRY(require(proj, key, pp));
        PROBEKIT_TRY(opt_number(proj, "xmag", pp, -kInf, kInf));
        PROBEKIT_TRY(opt_number(proj, "ymag", pp, -kInf, kInf));
        PROBEKIT_TRY(opt_number(proj, "znear", pp, 0.0, kInf));
        PROBEKIT_TRY(opt_number(proj, "zfar", pp, 0.0, kInf, false, true));
        if (proj["xmag"].get<double>() == 0.0 || proj["ymag"].get<double>() == 0.0) {
          return pp.error("xmag and ymag must not be zero");
        }
      }
      const Json* znear = find_member(proj, "znear");
      const Json* zfar = find_member(proj, "zfar");
      if (znear != nullptr && zfar != nullptr && !(zfar->get<double>() > znear->get<double>())) {
        return pp.error("zfar must be greater than znear");
      }
    }
    return Ok{};
  }

  Status check_lights() const {
    const JsonPath base = root_.member("extensions").member("KHR_lights_punctual").member("lights");
    const Json* ext = find_member(doc_, "extensions");
    if (ext == nullptr || light_count() == 0) return Ok{};
    const Json& lights = (*ext)["KHR_lights_punctual"]["lights"];
    for (std::size_t i = 0; i < lights.size(); ++i) {
      const Json& l = lights[i];
      const JsonPath p = base.index(i);
      PROBEKIT_TRY(check_common(l, p));
      PROBEKIT_TRY(require(l, "type", p));
      PROBEKIT_TRY(opt_enum_string(l, "type", p, {"directional", "point", "spot"}));
      PROBEKIT_TRY(opt_numbers(l, "color", 3, p, 0.0, 1.0, true));
      PROBEKIT_TRY(opt_number(l, "intensity", p, 0.0, std::numeric_limits<double>::infinity()));
      PROBEKIT_TRY(opt_number(l, "range", p, 0.0, std::numeric_limits<double>::infinity(), false, true));
      const bool spot = l["type"].get<std::string>() == "spot";
      if (spot) PROBEKIT_TRY(require(l, "spot", p));
      if (const Json* s = find_member(l, "spot")) {
        const JsonPath sp = p.member("spot");
        if (!s->is_object()) return sp.error("expected an object, found " + describe_kind(*s));
        PROBEKIT_TRY(opt_number(*s, "innerConeAngle", sp, 0.0, kPiD / 2));
        PROBEKIT_TRY(opt_number(*s, "outerConeAngle", sp, 0.0, kPiD / 2, false, true));
        const double inner = s->value("innerConeAngle", 0.0);
        const double outer = s->value("outerConeAngle", kPiD / 4);
        if (!(inner < outer)) return sp.error("innerConeAngle must be smaller than outerConeAngle");
      }
    }
    return Ok{};
  }

  Status check_quaternion(const Json& node, const JsonPath& p) const {
    const Json* r = find_member(node, "rotation");
    if (r == nullptr) return Ok{};
    double len2 = 0.0;
    for (const Json& x : *r) len2 += x.get<double>() * x.get<double>();
    const double len = std::sqrt(len2);
    if (!(len > 1e-6)) return p.member("rotation").error("rotation is the zero quaternion");
    if (std::fabs(len - 1.0) > kQuaternionTolerance) {
      PROBEKIT_TRY(soft(p.member("rotation"), "rotation is not a unit quaternion (length " + std::to_string(len) + ")",
                        "normalised"));
    }
    return Ok{};
  }

  Status check_nodes() const {
    const JsonPath base = root_.member("nodes");
    const std::size_t n = count("nodes");
    std::vector<std::int64_t> parent(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
      const Json& node = item("nodes", i);
      const JsonPath p = base.index(i);
      PROBEKIT_TRY(check_common(node, p));
      PROBEKIT_TRY(opt_ref(node, "mesh", p, "meshes"));
      PROBEKIT_TRY(opt_ref(node, "camera", p, "cameras"));
      PROBEKIT_TRY(opt_ref(node, "skin", p, "skins"));
      PROBEKIT_TRY(opt_numbers(node, "matrix", 16, p));
      PROBEKIT_TRY(opt_numbers(node, "translation", 3, p));
      PROBEKIT_TRY(opt_numbers(node, "rotation", 4, p));
      PROBEKIT_TRY(opt_numbers(node, "scale", 3, p));
      PROBEKIT_TRY(check_quaternion(node, p));
      if (const Json* w = find_member(node, "weights"); w != nullptr && !w->is_array()) {
        return p.member("weights").error("expected an array of numbers");
      }
      if (find_member(node, "matrix") != nullptr &&
          (find_member(node, "translation") != nullptr || find_member(node, "rotation") != nullptr ||
           find_member(node, "scale") != nullptr)) {
        PROBEKIT_TRY(soft(p, "a node has both a matrix and translation/rotation/scale", "the matrix is used"));
      }
      PROBEKIT_TRY(opt_index_list(node, "children", p, "nodes", n));
      if (const Json* children = find_member(node, "children")) {
        for (std::size_t k = 0; k < children->size(); ++k) {
          const auto child = (*children)[k].get<std::size_t>();
          if (child == i) return p.member("children").index(k).error("a node cannot be its own child");
          if (parent[child] >= 0) {
            return p.member("children")
                .index(k)
                .error("node " + std::to_string(child) + " already has parent node " + std::to_string(parent[child]) +
                       " (a node may have only one parent)");
          }
          parent[child] = static_cast<std::int64_t>(i);
        }
      }
      if (const Json* ext = find_member(node, "extensions")) {
        const JsonPath ep = p.member("extensions");
        if (const Json* light = find_member(*ext, "KHR_lights_punctual")) {
          const JsonPath lp = ep.member("KHR_lights_punctual");
          if (!light->is_object()) return lp.error("expected an object, found " + describe_kind(*light));
          PROBEKIT_TRY(require(*light, "light", lp));
          PROBEKIT_TRY(opt_ref(*light, "light", lp, "lights", light_count()));
        }
        if (const Json* inst = find_member(*ext, "EXT_mesh_gpu_instancing")) {
          const JsonPath ip = ep.member("EXT_mesh_gpu_instancing");
          if (!inst->is_object()) return ip.error("expected an object, found " + describe_kind(*inst));
          PROBEKIT_TRY(require(*inst, "attributes", ip));
          const Json& attributes = (*inst)["attributes"];
          if (!attributes.is_object())
            return ip.member("attributes").error("expected an object, found " + describe_kind(attributes));
          for (auto it = attributes.begin(); it != attributes.end(); ++it) {
            PROBEKIT_TRY(
                check_index(it.value(), ip.member("attributes").member(it.key()), "accessors", count("accessors")));
          }
          if (find_member(node, "mesh") == nullptr)
            warn(ip, "EXT_mesh_gpu_instancing on a node without a mesh is ignored");
        }
      }
    }
    if (auto on_cycle = node_on_cycle(parent)) {
      return base.index(*on_cycle).error("the node hierarchy has a cycle through this node");
    }
    parents_ = std::move(parent);
    return Ok{};
  }

  // With one parent per node, the graph is a forest unless it has a cycle. Each node is walked
  // up from once: a walk marks its nodes as on the path and stops at a root or at a node an
  // earlier walk finished (then the path is done), or at a node on its own path (a cycle). Linear
  // in the node count (a walk up from every node was quadratic on a deep chain: 300,000 nodes
  // took minutes). Returns the lowest index on a cycle, so the message does not depend on the
  // walk order.
  static std::optional<std::size_t> node_on_cycle(const std::vector<std::int64_t>& parent) {
    enum : std::uint8_t { unseen, on_path, done };
    std::vector<std::uint8_t> state(parent.size(), unseen);
    std::vector<std::size_t> path;
    for (std::size_t start = 0; start < parent.size(); ++start) {
      path.clear();
      std::int64_t at = static_cast<std::int64_t>(start);
      while (at >= 0 && state[static_cast<std::size_t>(at)] == unseen) {
        state[static_cast<std::size_t>(at)] = on_path;
        path.push_back(static_cast<std::size_t>(at));
        at = parent[static_cast<std::size_t>(at)];
      }
      if (at >= 0 && state[static_cast<std::size_t>(at)] == on_path) return lowest_on_cycle(parent, at);
      for (const std::size_t k : path) state[k] = done;
    }
    return std::nullopt;
  }

  static std::size_t lowest_on_cycle(const std::vector<std::int64_t>& parent, std::int64_t first) {
    auto lowest = static_cast<std::size_t>(first);
    for (std::int64_t at = parent[lowest]; at != first; at = parent[static_cast<std::size_t>(at)]) {
      lowest = std::min(lowest, static_cast<std::size_t>(at));
    }
    return lowest;
  }

  Status check_scenes() const {
    const JsonPath base = root_.member("scenes");
    const std::size_t n = count("nodes");
    for (std::size_t i = 0; i < count("scenes"); ++i) {
      const Json& s = item("scenes", i);
      const JsonPath p = base.index(i);
      PROBEKIT_TRY(check_common(s, p));
      PROBEKIT_TRY(opt_index_list(s, "nodes", p, "nodes", n));
      if (const Json* nodes = find_member(s, "nodes")) {
        for (std::size_t k = 0; k < nodes->size(); ++k) {
          const auto node = (*nodes)[k].get<std::size_t>();
          if (parents_[node] >= 0) {
            return p.member("nodes").index(k).error("node " + std::to_string(node) + " is a child of node " +
                                                    std::to_string(parents_[node]) + "; a scene lists root nodes only");
          }
        }
      }
    }
    PROBEKIT_TRY(opt_ref(doc_, "scene", root_, "scenes"));
    return Ok{};
  }

  const Json& doc_;
  const PreflightContext& ctx_;
  JsonPath root_;
  mutable std::vector<std::int64_t> parents_;
};

}  // namespace

bool is_supported_extension(std::string_view name) {
  return std::find(kSupportedExtensions.begin(), kSupportedExtensions.end(), name) != kSupportedExtensions.end();
}

Status preflight_gltf(const Json& doc, const PreflightContext& context) {
  try {
    return Preflight(doc, context).run();
  } catch (const std::exception& e) {
    // Every access above is type-checked first; this only turns a missed case into an Error.
    return Error{context.file != nullptr ? *context.file : std::string(), {}, std::string("invalid glTF: ") + e.what()};
  }
}

}  // namespace probekit::scene::detail
