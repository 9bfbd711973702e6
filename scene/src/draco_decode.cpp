// KHR_draco_mesh_compression meshes decoded with libdraco 1.5.5; see draco_decode.h.
#include "draco_decode.h"

#include <memory>

#include <draco/compression/decode.h>
#include <draco/mesh/mesh.h>

namespace probekit::scene::detail {
namespace {

Status read_attribute(const draco::Mesh& mesh, const DracoAttributeRequest& want, const std::string& file,
                      const std::string& element, std::vector<float>& out) {
  const std::string where = element + ".attributes." + want.name;
  const draco::PointAttribute* att = mesh.GetAttributeByUniqueId(want.id);
  if (att == nullptr) {
    return Error{file, where, "the Draco mesh has no attribute with id " + std::to_string(want.id)};
  }
  if (att->num_components() < want.components) {
    return Error{file, where,
                 "the Draco attribute has " + std::to_string(att->num_components()) + " components, the accessor " +
                     std::to_string(want.components)};
  }
  const std::size_t points = mesh.num_points();
  if (!att->is_mapping_identity() && att->indices_map_size() < points) {
    return Error{file, where, "the Draco attribute maps fewer points than the mesh has (corrupt data)"};
  }
  const auto components = static_cast<std::size_t>(want.components);
  out.assign(points * components, 0.0f);
  for (std::size_t p = 0; p < points; ++p) {
    const draco::AttributeValueIndex value = att->mapped_index(draco::PointIndex(static_cast<std::uint32_t>(p)));
    if (value.value() >= att->size() ||
        !att->ConvertValue<float>(value, static_cast<std::int8_t>(want.components), &out[p * components])) {
      return Error{file, where, "point " + std::to_string(p) + " has no value in the Draco attribute (corrupt data)"};
    }
  }
  return Ok{};
}

}  // namespace

Result<DracoGeometry> decode_draco_mesh(std::span<const std::uint8_t> bytes,
                                        const std::vector<DracoAttributeRequest>& wanted,
                                        const DracoExpectation& expected, const std::string& file,
                                        const std::string& element) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok()) return Error{file, element, "not a Draco stream: " + type.status().error_msg_string()};
  if (type.value() != draco::TRIANGULAR_MESH) {
    return Error{file, element, "the Draco stream holds a point cloud, not a triangle mesh"};
  }
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) {
    return Error{file, element, "Draco decoding failed (corrupt data): " + decoded.status().error_msg_string()};
  }
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  DracoGeometry out;
  out.vertex_count = mesh->num_points();
  if (out.vertex_count != expected.vertex_count) {
    return Error{file, element,
                 "the Draco mesh has " + std::to_string(out.vertex_count) + " points but the POSITION accessor " +
                     std::to_string(expected.vertex_count)};
  }
  const std::size_t faces = mesh->num_faces();
  if (expected.index_count != 0 && expected.index_count != 3 * static_cast<std::uint64_t>(faces)) {
    return Error{file, element,
                 "the Draco mesh has " + std::to_string(faces) + " triangles but the indices accessor " +
                     std::to_string(expected.index_count) + " indices"};
  }
  for (const DracoAttributeRequest& want : wanted) {
    if (auto s = read_attribute(*mesh, want, file, element, out.attributes[want.name]); !s) return s.error();
  }
  out.indices.reserve(3 * faces);
  for (std::uint32_t f = 0; f < faces; ++f) {
    const draco::Mesh::Face& face = mesh->face(draco::FaceIndex(f));
    for (std::size_t c = 0; c < 3; ++c) {
      const std::uint32_t index = face[c].value();
      if (index >= out.vertex_count) {
        return Error{file, element,
                     "triangle " + std::to_string(f) + " refers to point " + std::to_string(index) + " of " +
                         std::to_string(out.vertex_count) + " (corrupt data)"};
      }
      out.indices.push_back(index);
    }
  }
  return out;
}

}  // namespace probekit::scene::detail
