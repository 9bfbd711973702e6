// Reading glTF accessors into plain arrays, with every byte range checked.
//
// An accessor's elements are read from its buffer view (byteOffset + i * stride), or are zero
// when it has no buffer view, and then its sparse substitutions (if any) are applied. Before
// anything is read the whole range is checked with the checked-range helper: the accessor must
// lie inside its buffer view (offset + stride * (count - 1) + element size <= byteLength), the
// stride must hold one element, the sparse index and value blocks must lie inside theirs, and
// sparse indices must be increasing and below count. Messages name the element that uses the
// accessor: "meshes[2].primitives[0].indices: accessor 7 reads past the end of bufferView 3".
//
// Components are converted to float: FLOAT as is, integer types as their value, or (normalized)
// mapped to [0, 1] / [-1, 1] as glTF 2.0 section 3.11 defines. That covers KHR_mesh_quantization
// too. Indices are read as unsigned integers of their own width.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "tinygltf_config.h"

namespace probekit::scene::detail {

struct AccessorContext {
  const tinygltf::Model* model = nullptr;
  const std::string* file = nullptr;
};

// Reads accessor `index` as floats, `components` per element (1 SCALAR .. 4 VEC4), allowing
// only the listed component types. `element` names the referring property for messages.
// out receives count * components values.
Status read_accessor_floats(const AccessorContext& context, int index, int components,
                            std::initializer_list<int> allowed_component_types, const std::string& element,
                            std::vector<float>& out);

// Reads accessor `index` as unsigned integers (SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or
// UNSIGNED_INT).
Status read_accessor_indices(const AccessorContext& context, int index, const std::string& element,
                             std::vector<std::uint32_t>& out);

// Element count of accessor `index` (already checked to exist by the preflight).
std::size_t accessor_count(const AccessorContext& context, int index);

}  // namespace probekit::scene::detail
