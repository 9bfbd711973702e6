// Deep node hierarchies, generated here: a chain of 300,000 nodes imports, its cycle is found,
// and 20,000 lights deep in the chain take their bake mode from its root. The import work is
// linear in the node count; the checks that walked up from every node (the cycle check, each
// light's probekit_light lookup) were quadratic and took minutes on these files, so a regression
// shows as a test that runs for minutes.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gltf_test_builder.h"
#include "probekit/scene/gltf_import.h"

namespace probekit::scene {
namespace {

using testing::import_bytes;

constexpr std::size_t kDepth = 300000;
constexpr std::size_t kLights = 20000;

// nodes[i] is the only child of nodes[i - 1]; the last kLights nodes carry light 0; the root is
// at (1, 2, 3) and says its lights are realtime. With `cycle`, the last node's child is the root.
std::vector<std::uint8_t> chain_gltf(bool cycle) {
  std::string j = R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_lights_punctual"],)"
                  R"("extensions":{"KHR_lights_punctual":{"lights":[{"type":"point","intensity":1}]}},)"
                  R"("scene":0,"scenes":[{"nodes":[0]}],"nodes":[)";
  j.reserve(kDepth * 64);
  for (std::size_t i = 0; i < kDepth; ++i) {
    if (i > 0) j += ',';
    j += '{';
    if (i == 0) j += R"("translation":[1,2,3],"extras":{"probekit_light":"realtime"},)";
    if (i + kLights >= kDepth) j += R"("extensions":{"KHR_lights_punctual":{"light":0}},)";
    if (i + 1 < kDepth) {
      j += R"("children":[)" + std::to_string(i + 1) + "]";
    } else {
      j += cycle ? R"("children":[0])" : R"("name":"leaf")";
    }
    j += '}';
  }
  j += "]}";
  return {j.begin(), j.end()};
}

TEST(GltfDeepHierarchy, AChainOf300000NodesImportsWithItsLights) {
  auto scene = import_bytes(chain_gltf(false));
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  ASSERT_EQ(scene->lights.size(), kLights);
  for (const Light& light : scene->lights) {
    ASSERT_FALSE(light.baked);  // from the root's extras, 280,000 nodes up
    ASSERT_EQ(light.position, (Vec3{1, 2, 3}));
  }
  EXPECT_EQ(scene->lights.back().node, static_cast<std::int32_t>(kDepth - 1));
}

TEST(GltfDeepHierarchy, ACycleThroughTheWholeChainIsFound) {
  auto scene = import_bytes(chain_gltf(true));
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.error().kind, ErrorKind::malformed);
  EXPECT_EQ(scene.error().element, "nodes[0]");  // the lowest index on the cycle
}

}  // namespace
}  // namespace probekit::scene
