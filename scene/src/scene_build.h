// Building the flattened Scene from a checked glTF document and the tinygltf model loaded from
// it: node traversal, meshes and instancing, materials and textures, lights, cameras, volumes.
#pragma once

#include <string>

#include "json_util.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/scene/scene.h"
#include "tinygltf_config.h"

namespace probekit::scene::detail {

struct BuildContext {
  const Json* doc = nullptr;               // the preflight-checked JSON (extras, extensions)
  const tinygltf::Model* model = nullptr;  // the same document as tinygltf loaded it
  const ImportOptions* options = nullptr;
  const ResourceReader* resources = nullptr;
  const std::string* file = nullptr;
};

// Fills scene (whose report may already hold preflight warnings).
Status build_scene(const BuildContext& context, Scene& scene);

}  // namespace probekit::scene::detail
