// Running tinygltf on bytes the importer has already checked (gltf_preflight.h), with every
// external byte served by the importer instead of tinygltf's own file access.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "tinygltf_config.h"

namespace probekit::scene::detail {

struct TinyGltfInput {
  std::span<const std::uint8_t> bytes;  // JSON text, or a whole GLB container
  bool binary = false;
  // The bytes of the buffers that tinygltf will ask its file callback for, in the order it asks:
  // every buffer with a URI, in index order (files, and data URIs decoded by the importer and
  // replaced by placeholder names). Moved into the model as they are served.
  std::vector<std::vector<std::uint8_t>> callback_buffers;
};

// Loads the model. Data-URI images are kept undecoded in Image::image (Image::as_is set);
// images in buffer views and files are left empty for the importer to fetch. Never throws.
Result<tinygltf::Model> load_with_tinygltf(TinyGltfInput& input, const std::string& file);

}  // namespace probekit::scene::detail
