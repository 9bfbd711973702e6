// KHR_draco_mesh_compression: a primitive whose vertices and triangles are stored as one Draco
// mesh in a buffer view (Khronos glTF extension KHR_draco_mesh_compression; decoded by
// Debian's libdraco 1.5.5, draco::Decoder::DecodeMeshFromBuffer).
//
// The extension maps glTF attribute names (POSITION, NORMAL, TEXCOORD_0, ...) to Draco
// attribute unique ids. Each is read for every Draco point as float, dequantised and (for
// normalized integer attributes) mapped to [0, 1] or [-1, 1] by Draco itself; the triangles are
// the Draco faces. The accessors of the primitive keep their role as the declaration: the
// decoded mesh must have as many points as the POSITION accessor's count and three indices per
// face as the indices accessor's count, and each attribute at least the components its accessor
// type asks for. Anything else (a stream Draco refuses, a point cloud, a missing attribute id, a
// point mapped past its attribute's values, a face index past the points) is an Error naming
// the primitive's extension object.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"

namespace probekit::scene::detail {

struct DracoAttributeRequest {
  std::string name;      // glTF attribute name, e.g. "NORMAL"
  std::uint32_t id = 0;  // Draco unique id from the extension object
  int components = 0;    // the accessor type's components (1..4)
};

struct DracoGeometry {
  std::size_t vertex_count = 0;
  std::map<std::string, std::vector<float>> attributes;  // vertex_count x components floats each
  std::vector<std::uint32_t> indices;                    // three per triangle, each < vertex_count
};

struct DracoExpectation {
  std::uint64_t vertex_count = 0;  // the POSITION accessor's count
  std::uint64_t index_count = 0;   // the indices accessor's count (0 when the primitive has none)
};

// Decodes a Draco mesh held in `bytes`; `element` ("meshes[0].primitives[1].extensions.
// KHR_draco_mesh_compression") and `file` name errors. Never throws (bad_alloc aside).
Result<DracoGeometry> decode_draco_mesh(std::span<const std::uint8_t> bytes,
                                        const std::vector<DracoAttributeRequest>& wanted,
                                        const DracoExpectation& expected, const std::string& file,
                                        const std::string& element);

}  // namespace probekit::scene::detail
