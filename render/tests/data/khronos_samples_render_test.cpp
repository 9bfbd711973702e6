// Every Khronos sample of ../shared and the Cornell box render without error and without GL
// error messages into a picture that is not blank (the scene covers a real share of the frame
// and its pixels vary). PROBEKIT_RENDER_TEST_OUT=<folder> also writes the pictures there.
#include <cstdio>
#include <cstdlib>
#include <set>

#include <gtest/gtest.h>

#include "gl/gl_test_util.h"
#include "probekit/io/png.h"
#include "probekit/render/scene_renderer.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/testing/shared_data.h"

namespace probekit::render {
namespace {

struct Sample {
  const char* name;
  const char* path;
};

const Sample kSamples[] = {
    {"box", "data/scenes/khronos-gltf-sample-assets/Box/glTF-Binary/Box.glb"},
    {"emissive_strength",
     "data/scenes/khronos-gltf-sample-assets/EmissiveStrengthTest/glTF-Binary/EmissiveStrengthTest.glb"},
    {"lights_punctual_lamp", "data/scenes/khronos-gltf-sample-assets/LightsPunctualLamp/glTF/LightsPunctualLamp.gltf"},
    {"metal_rough_spheres",
     "data/scenes/khronos-gltf-sample-assets/MetalRoughSpheresNoTextures/glTF-Binary/MetalRoughSpheresNoTextures.glb"},
    {"orientation", "data/scenes/khronos-gltf-sample-assets/OrientationTest/glTF-Binary/OrientationTest.glb"},
    {"simple_instancing", "data/scenes/khronos-gltf-sample-assets/SimpleInstancing/glTF-Binary/SimpleInstancing.glb"},
    {"cornell_box", "data/scenes/cornell-box/CornellBox-Original.gltf"},
};

class KhronosSample : public ::testing::TestWithParam<Sample> {};

TEST_P(KhronosSample, RendersAPictureThatIsNotBlank) {
  const Sample& sample = GetParam();
  PROBEKIT_REQUIRE_SHARED(sample.path);
  PROBEKIT_REQUIRE_GL();
  GlContext& context = *testing::shared_context();
  (void)context.take_debug_messages();
  auto imported = scene::import_gltf(probekit::testing::shared_path(sample.path));
  ASSERT_TRUE(imported.ok()) << imported.error().to_string();
  SceneFrameSettings settings;
  settings.camera = CameraChoice::orbit;
  auto renderer = SceneRenderer::create(*imported, context, settings);
  ASSERT_TRUE(renderer.ok()) << renderer.error().to_string();
  ASSERT_TRUE((*renderer)->render().ok());
  const std::vector<float> hdr = read_rgba32f(*(*renderer)->targets().find("hdr"));
  std::size_t covered = 0;
  for (std::size_t i = 3; i < hdr.size(); i += 4) covered += hdr[i] > 0.0f ? 1 : 0;
  const io::ImageRgb8 image = (*renderer)->display_image();
  std::set<std::uint32_t> colours;
  for (std::size_t i = 0; i + 2 < image.pixels.size(); i += 3) {
    colours.insert(image.pixels[i] | (image.pixels[i + 1] << 8) | (image.pixels[i + 2] << 16));
  }
  std::printf("%s: %zu triangles, %zu of %zu pixels covered, %zu colours\n", sample.name,
              (*renderer)->gpu_scene().triangle_count(), covered, hdr.size() / 4, colours.size());
  EXPECT_GT(covered, hdr.size() / 4 / 20);
  EXPECT_GE(colours.size(), 3u);  // the background and two differently lit surfaces at least (flat boxes have few)
  for (const DebugMessage& m : context.take_debug_messages()) EXPECT_NE(m.type, "error") << m.text;
  if (const char* out = std::getenv("PROBEKIT_RENDER_TEST_OUT")) {
    ASSERT_TRUE(io::write_png(std::filesystem::path(out) / (std::string(sample.name) + ".png"), image).ok());
  }
}

INSTANTIATE_TEST_SUITE_P(Shared, KhronosSample, ::testing::ValuesIn(kSamples),
                         [](const ::testing::TestParamInfo<Sample>& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace probekit::render
