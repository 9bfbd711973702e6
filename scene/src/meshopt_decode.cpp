// EXT_meshopt_compression buffer views decoded with meshoptimizer 0.18; see meshopt_decode.h.
#include "meshopt_decode.h"

#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include <meshoptimizer.h>

#include "probekit/runtime/core/bytes.h"

namespace probekit::scene::detail {
namespace {

bool uses_meshopt(const Json& doc) {
  const Json* used = find_member(doc, "extensionsUsed");
  if (used == nullptr || !used->is_array()) return false;
  for (const Json& name : *used) {
    if (name.is_string() && name.get_ref<const std::string&>() == kMeshoptExtension) return true;
  }
  return false;
}

const Json* meshopt_object(const Json& element) {
  const Json* ext = find_member(element, "extensions");
  return ext != nullptr && ext->is_object() ? find_member(*ext, kMeshoptExtension) : nullptr;
}

std::uint64_t uint_member(const Json& object, const char* key, std::uint64_t fallback = 0) {
  const Json* v = find_member(object, key);
  return v != nullptr ? v->get<std::uint64_t>() : fallback;
}

std::string string_member(const Json& object, const char* key, const char* fallback) {
  const Json* v = find_member(object, key);
  return v != nullptr ? v->get<std::string>() : std::string(fallback);
}

// One view, preflight-checked: `out` holds exactly count * stride bytes.
int decode_view(const std::string& mode, const std::string& filter, std::span<const std::uint8_t> in,
                std::span<std::uint8_t> out, std::size_t count, std::size_t stride) {
  if (mode == "ATTRIBUTES") {
    const int rc = meshopt_decodeVertexBuffer(out.data(), count, stride, in.data(), in.size());
    if (rc != 0) return rc;
    if (filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out.data(), count, stride);
    if (filter == "QUATERNION") meshopt_decodeFilterQuat(out.data(), count, stride);
    if (filter == "EXPONENTIAL") meshopt_decodeFilterExp(out.data(), count, stride);
    return 0;
  }
  if (mode == "TRIANGLES") return meshopt_decodeIndexBuffer(out.data(), count, stride, in.data(), in.size());
  return meshopt_decodeIndexSequence(out.data(), count, stride, in.data(), in.size());
}

}  // namespace

bool is_meshopt_fallback_buffer(const Json& doc, std::size_t index, bool is_glb) {
  const Json* buffers = find_member(doc, "buffers");
  if (buffers == nullptr || !buffers->is_array() || index >= buffers->size()) return false;
  const Json& buffer = (*buffers)[index];
  const bool has_uri = find_member(buffer, "uri") != nullptr;
  if (is_glb && index == 0 && !has_uri) return false;  // the BIN chunk
  if (const Json* ext = meshopt_object(buffer); ext != nullptr && ext->is_object()) {
    const Json* fallback = find_member(*ext, "fallback");
    if (fallback != nullptr && fallback->is_boolean() && fallback->get<bool>()) return true;
  }
  return !has_uri && uses_meshopt(doc);
}

Status decode_meshopt_views(const Json& doc, tinygltf::Model& model, const std::string& file) {
  const Json* views = find_member(doc, "bufferViews");
  if (views == nullptr) return Ok{};
  std::vector<std::uint8_t> scratch;
  for (std::size_t i = 0; i < views->size() && i < model.bufferViews.size(); ++i) {
    const Json* ext = meshopt_object((*views)[i]);
    if (ext == nullptr) continue;
    const std::string element = "bufferViews[" + std::to_string(i) + "].extensions." + kMeshoptExtension;
    const std::uint64_t source = uint_member(*ext, "buffer");
    const std::uint64_t count = uint_member(*ext, "count");
    const std::uint64_t stride = uint_member(*ext, "byteStride");
    const tinygltf::BufferView& view = model.bufferViews[i];
    if (source >= model.buffers.size() || view.buffer < 0 ||
        static_cast<std::size_t>(view.buffer) >= model.buffers.size()) {
      return Error{file, element, "refers to a missing buffer"};
    }
    auto in =
        checked_subspan(model.buffers[source].data, uint_member(*ext, "byteOffset"), uint_member(*ext, "byteLength"));
    if (!in) return Error{file, element, "the compressed bytes run past the end of buffer " + std::to_string(source)};
    std::vector<std::uint8_t>& target = model.buffers[static_cast<std::size_t>(view.buffer)].data;
    const auto size = checked_mul_add(count, stride, 0);
    if (!size || *size != view.byteLength || !range_fits(view.byteOffset, view.byteLength, target.size())) {
      return Error{file, element, "count x byteStride does not fit the bufferView"};
    }
    // Decoding into the view directly, unless source and target share a buffer (the decoder
    // must not overwrite bytes it has still to read).
    const bool same_buffer = source == static_cast<std::uint64_t>(view.buffer);
    std::span<std::uint8_t> out(target.data() + view.byteOffset, view.byteLength);
    if (same_buffer) scratch.assign(view.byteLength, 0);
    const int rc = decode_view(string_member(*ext, "mode", "ATTRIBUTES"), string_member(*ext, "filter", "NONE"), *in,
                               same_buffer ? std::span<std::uint8_t>(scratch) : out, count, stride);
    if (rc != 0) {
      return Error{
          file, element,
          "the compressed data is corrupt or truncated (meshoptimizer decoder error " + std::to_string(rc) + ")"};
    }
    if (same_buffer) std::memcpy(out.data(), scratch.data(), scratch.size());
  }
  return Ok{};
}

}  // namespace probekit::scene::detail
