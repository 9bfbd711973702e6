// Builds small glTF 2.0 files in memory for the importer's unit tests: a JSON document the test
// edits freely, and one binary buffer that the helpers append typed data to. The result can be
// written as .gltf with the buffer as a data URI, as .gltf with an external buffer file, or as
// .glb.
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "probekit/scene/gltf_import.h"

namespace probekit::scene::testing {

using Json = nlohmann::json;

inline std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t{bytes[i]} << 16) | (std::uint32_t{bytes[i + 1]} << 8) | bytes[i + 2];
    for (int k = 3; k >= 0; --k) out += kAlphabet[(v >> (6 * k)) & 63];
  }
  if (i + 1 == bytes.size()) {
    const std::uint32_t v = std::uint32_t{bytes[i]} << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const std::uint32_t v = (std::uint32_t{bytes[i]} << 16) | (std::uint32_t{bytes[i + 1]} << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

inline std::vector<std::uint8_t> to_bytes(const std::string& s) { return {s.begin(), s.end()}; }

class GltfBuilder {
 public:
  Json json = {{"asset", {{"version", "2.0"}}}};
  std::vector<std::uint8_t> bin;

  // Appends bytes (4-byte aligned) and returns a new bufferView over them.
  int add_view(const void* data, std::size_t size, int stride = 0) {
    while (bin.size() % 4 != 0) bin.push_back(0);
    const std::size_t offset = bin.size();
    const auto* p = static_cast<const std::uint8_t*>(data);
    bin.insert(bin.end(), p, p + size);
    Json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}};
    if (stride != 0) view["byteStride"] = stride;
    json["bufferViews"].push_back(view);
    return static_cast<int>(json["bufferViews"].size() - 1);
  }

  int add_accessor(int view, int component_type, std::size_t count, const char* type, bool normalized = false) {
    Json a = {{"bufferView", view}, {"componentType", component_type}, {"count", count}, {"type", type}};
    if (normalized) a["normalized"] = true;
    json["accessors"].push_back(a);
    return static_cast<int>(json["accessors"].size() - 1);
  }

  // Float accessor of `components` per element (1..4).
  int add_floats(const std::vector<float>& values, int components) {
    static const char* kTypes[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4"};
    const int view = add_view(values.data(), values.size() * 4);
    return add_accessor(view, 5126, values.size() / static_cast<std::size_t>(components), kTypes[components]);
  }

  int add_indices(const std::vector<std::uint32_t>& values) {
    const int view = add_view(values.data(), values.size() * 4);
    return add_accessor(view, 5125, values.size(), "SCALAR");
  }
  int add_indices16(const std::vector<std::uint16_t>& values) {
    const int view = add_view(values.data(), values.size() * 2);
    return add_accessor(view, 5123, values.size(), "SCALAR");
  }

  // A mesh of one primitive; returns the mesh index. attributes maps names to accessors.
  int add_mesh(const Json& primitive) {
    json["meshes"].push_back({{"primitives", Json::array({primitive})}});
    return static_cast<int>(json["meshes"].size() - 1);
  }

  // A triangle list mesh from positions (3 floats each) and optional indices and normals.
  int add_triangles(const std::vector<float>& positions, const std::vector<std::uint32_t>& indices = {},
                    const std::vector<float>& normals = {}, int material = -1) {
    Json prim = {{"attributes", {{"POSITION", add_floats(positions, 3)}}}};
    if (!normals.empty()) prim["attributes"]["NORMAL"] = add_floats(normals, 3);
    if (!indices.empty()) prim["indices"] = add_indices(indices);
    if (material >= 0) prim["material"] = material;
    return add_mesh(prim);
  }

  // A node (the given JSON, e.g. {{"mesh", 0}}) listed in scene 0 unless it is a child.
  int add_node(const Json& node, bool root = true) {
    json["nodes"].push_back(node);
    const int index = static_cast<int>(json["nodes"].size() - 1);
    if (root) {
      if (!json.contains("scenes")) json["scenes"] = Json::array({Json::object()});
      json["scenes"][0]["nodes"].push_back(index);
      json["scene"] = 0;
    }
    return index;
  }

  // The document with buffer 0 embedded as a data URI.
  std::vector<std::uint8_t> gltf() const {
    Json doc = json;
    if (!bin.empty() && !doc.contains("buffers")) {
      doc["buffers"] =
          Json::array({{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    }
    return to_bytes(doc.dump());
  }

  // The document with buffer 0 in an external file named `uri`.
  std::vector<std::uint8_t> gltf_external(const std::string& uri) const {
    Json doc = json;
    if (!doc.contains("buffers")) doc["buffers"] = Json::array({{{"byteLength", bin.size()}, {"uri", uri}}});
    return to_bytes(doc.dump());
  }

  // The document as a GLB with buffer 0 in the BIN chunk.
  std::vector<std::uint8_t> glb() const {
    Json doc = json;
    if (!bin.empty() && !doc.contains("buffers")) doc["buffers"] = Json::array({{{"byteLength", bin.size()}}});
    std::string text = doc.dump();
    while (text.size() % 4 != 0) text += ' ';
    std::vector<std::uint8_t> padded = bin;
    while (padded.size() % 4 != 0) padded.push_back(0);
    std::vector<std::uint8_t> out;
    auto put32 = [&](std::uint32_t v) {
      for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
    };
    const std::size_t total = 12 + 8 + text.size() + (padded.empty() ? 0 : 8 + padded.size());
    put32(0x46546C67u);
    put32(2);
    put32(static_cast<std::uint32_t>(total));
    put32(static_cast<std::uint32_t>(text.size()));
    put32(0x4E4F534Au);
    out.insert(out.end(), text.begin(), text.end());
    if (!padded.empty()) {
      put32(static_cast<std::uint32_t>(padded.size()));
      put32(0x004E4942u);
      out.insert(out.end(), padded.begin(), padded.end());
    }
    return out;
  }
};

// A resource reader over an in-memory map of relative paths to bytes.
inline ResourceReader map_reader(std::map<std::string, std::vector<std::uint8_t>> files) {
  return [files = std::move(files)](const std::string& path) -> Result<std::vector<std::uint8_t>> {
    auto it = files.find(path);
    if (it == files.end()) return Error{path, {}, "no such file", ErrorKind::io};
    return it->second;
  };
}

inline Result<Scene> import_bytes(const std::vector<std::uint8_t>& bytes, const ImportOptions& options = {},
                                  const ResourceReader& reader = no_resource_reader(),
                                  const std::string& name = "test.gltf") {
  return import_gltf_from_memory(bytes, name, reader, options);
}

// One unit right triangle in the z = 0 plane, counter-clockwise seen from +z.
inline std::vector<float> unit_triangle() { return {0, 0, 0, 1, 0, 0, 0, 1, 0}; }

}  // namespace probekit::scene::testing
