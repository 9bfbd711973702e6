// The checks the glTF importer makes on the parsed JSON before tinygltf sees it.
//
// tinygltf 2.7 is lenient where probekit must be strict: a property of the wrong type is
// silently replaced by its default ("primitives": {} becomes a mesh without primitives,
// "indices": "0" a primitive without indices), references are mostly not range-checked until
// something dereferences them, and node graphs with cycles are accepted. The preflight walks
// the document once and checks, for every property the importer or tinygltf uses:
//  - its JSON type and value range (enums, counts, [0, 1] factors, unit quaternions);
//  - every reference (accessor, buffer view, buffer, image, sampler, texture, material, mesh,
//    camera, light, node, scene) against the size of the array it indexes;
//  - buffer-view ranges inside their buffers' declared byteLength (with the checked-range
//    helper), and a GLB-stored buffer against the BIN chunk;
//  - the node graph: every node has at most one parent, there are no cycles, scenes list
//    root nodes only, without repeats;
//  - asset.version 2.x, and every extension in extensionsRequired being one the importer
//    implements ("unsupported:" errors otherwise);
//  - the extension objects it implements: EXT_meshopt_compression on buffers and views (the
//    rules of meshopt_decode.h), KHR_draco_mesh_compression on primitives, EXT_texture_webp on
//    textures, KHR_materials_pbrSpecularGlossiness on materials.
// Accessor ranges inside buffer views are checked when an accessor is read (accessor_read.h),
// where the message can name the element that uses it.
//
// In lenient mode (ImportOptions::strict false) a few violations that have an obvious repair
// become warnings instead (see gltf_import.h for the list); all others stay errors.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "json_util.h"
#include "probekit/scene/scene.h"

namespace probekit::scene::detail {

struct PreflightContext {
  const std::string* file = nullptr;
  bool strict = true;
  bool is_glb = false;
  std::optional<std::size_t> glb_bin_size;  // size of the GLB BIN chunk when there is one
  ImportReport* report = nullptr;
  std::uint64_t max_data_uri_bytes = ~std::uint64_t{0};      // ImportOptions::max_data_uri_bytes
  std::uint64_t max_decompressed_bytes = ~std::uint64_t{0};  // ImportOptions::max_decompressed_bytes
};

// The extensions the importer implements (they may appear in extensionsRequired).
bool is_supported_extension(std::string_view name);

Status preflight_gltf(const Json& doc, const PreflightContext& context);

}  // namespace probekit::scene::detail
