// A whole frame of a Khronos sample (BoxTextured: one textured, single-sided box) drawn from
// the orbit camera at 320x180: not blank, covering exactly the pixels the box projects to (a
// CPU rasterisation of the same triangles with the same matrices at pixel centres), textured,
// and byte-identical when rendered again (llvmpipe with LP_NUM_THREADS fixed by the test
// environment). Skips without ../shared or without an OpenGL 4.5 context.
#include <algorithm>
#include <cmath>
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

const std::string kBoxTextured = "data/scenes/khronos-gltf-sample-assets/BoxTextured/glTF/BoxTextured.gltf";
constexpr Extent kSize{320, 180};

struct Point2 {
  float x, y;
};

float edge(const Point2& a, const Point2& b, const Point2& p) {
  return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

// Pixels (GL row order) whose centre lies inside a projected triangle of the scene.
std::vector<bool> cpu_coverage(const scene::Scene& s, const CameraView& camera) {
  const Mat4 m = camera.clip_from_world(static_cast<float>(kSize.width) / static_cast<float>(kSize.height));
  std::vector<bool> covered(static_cast<std::size_t>(kSize.width * kSize.height), false);
  for (const scene::Mesh& mesh : s.meshes) {
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
      Point2 p[3];
      for (int k = 0; k < 3; ++k) {
        const auto c = transform_point(m, mesh.positions[mesh.indices[3 * t + static_cast<std::size_t>(k)]]);
        EXPECT_GT(c[3], 0.0f);  // in front of the camera
        p[k] = {(c[0] / c[3] * 0.5f + 0.5f) * static_cast<float>(kSize.width),
                (c[1] / c[3] * 0.5f + 0.5f) * static_cast<float>(kSize.height)};
      }
      for (int y = 0; y < kSize.height; ++y) {
        for (int x = 0; x < kSize.width; ++x) {
          const Point2 c{static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f};
          const float e0 = edge(p[0], p[1], c), e1 = edge(p[1], p[2], c), e2 = edge(p[2], p[0], c);
          if ((e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0)) {
            covered[static_cast<std::size_t>(y * kSize.width + x)] = true;
          }
        }
      }
    }
  }
  return covered;
}

TEST(KhronosFrame, BoxTexturedIsDrawnWhereItProjectsAndRerunsToTheSameBytes) {
  PROBEKIT_REQUIRE_SHARED(kBoxTextured);
  PROBEKIT_REQUIRE_GL();
  GlContext& context = *testing::shared_context();
  (void)context.take_debug_messages();
  auto imported = scene::import_gltf(probekit::testing::shared_path(kBoxTextured));
  ASSERT_TRUE(imported.ok()) << imported.error().to_string();
  SceneFrameSettings settings;
  settings.size = kSize;
  settings.camera = CameraChoice::orbit;
  auto renderer = SceneRenderer::create(*imported, context, settings);
  ASSERT_TRUE(renderer.ok()) << renderer.error().to_string();
  auto timings = (*renderer)->render();
  ASSERT_TRUE(timings.ok()) << timings.error().to_string();
  for (const PassTiming& p : timings->passes) {
    std::printf("pass %-8s cpu %.3f ms, gpu %s ms\n", p.name.c_str(), p.cpu_ms,
                p.gpu_ms ? std::to_string(*p.gpu_ms).c_str() : "n/a");
  }
  ASSERT_EQ(timings->passes.size(), 2u);
  EXPECT_EQ(timings->passes[0].name, "scene");
  EXPECT_EQ(timings->passes[1].name, "tonemap");

  // Coverage: the HDR target's alpha against the CPU rasterisation.
  const std::vector<float> hdr = read_rgba32f(*(*renderer)->targets().find("hdr"));
  const std::vector<bool> expected = cpu_coverage(*imported, (*renderer)->camera());
  std::size_t covered = 0, mismatched = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const bool drawn = hdr[4 * i + 3] > 0.5f;
    covered += expected[i] ? 1 : 0;
    mismatched += drawn != expected[i] ? 1 : 0;
  }
  std::printf("covered %zu of %zu pixels, %zu differ from the CPU rasterisation\n", covered, expected.size(),
              mismatched);
  EXPECT_GT(covered, expected.size() / 10);      // the orbit camera frames the box
  EXPECT_LT(covered, expected.size() * 9 / 10);  // and background remains
  EXPECT_LE(mismatched, covered / 200);          // only pixel centres on an edge may differ

  // Not blank, and textured: many distinct colours on the box, background elsewhere.
  const io::ImageRgb8 image = (*renderer)->display_image();
  ASSERT_EQ(image.width, kSize.width);
  std::set<std::uint32_t> colours;
  double sum = 0.0;
  for (std::size_t y = 0; y < static_cast<std::size_t>(kSize.height); ++y) {
    for (std::size_t x = 0; x < static_cast<std::size_t>(kSize.width); ++x) {
      const std::size_t gl_row = static_cast<std::size_t>(kSize.height) - 1 - y;
      if (!expected[gl_row * static_cast<std::size_t>(kSize.width) + x]) continue;
      const std::uint8_t* px = image.pixels.data() + 3 * (y * static_cast<std::size_t>(kSize.width) + x);
      colours.insert(static_cast<std::uint32_t>(px[0]) | (px[1] << 8) | (px[2] << 16));
      sum += (px[0] + px[1] + px[2]) / 3.0;
    }
  }
  const double mean = sum / static_cast<double>(covered);
  std::printf("%zu distinct colours on the box, mean value %.1f\n", colours.size(), mean);
  EXPECT_GT(colours.size(), 64u);
  EXPECT_GT(mean, 30.0);
  EXPECT_LT(mean, 240.0);

  // Reruns: the same renderer again, and a fresh one, give the same PNG bytes.
  auto png = io::encode_png(image);
  ASSERT_TRUE(png.ok());
  ASSERT_TRUE((*renderer)->render().ok());
  EXPECT_EQ(io::encode_png((*renderer)->display_image()).value(), *png);
  auto fresh = SceneRenderer::create(*imported, context, settings);
  ASSERT_TRUE(fresh.ok());
  ASSERT_TRUE((*fresh)->render().ok());
  EXPECT_EQ(io::encode_png((*fresh)->display_image()).value(), *png);

  for (const DebugMessage& m : context.take_debug_messages()) {
    EXPECT_NE(m.type, "error") << m.text;
  }
  if (const char* out = std::getenv("PROBEKIT_RENDER_TEST_OUT")) {
    ASSERT_TRUE(io::write_png(std::filesystem::path(out) / "box_textured.png", image).ok());
  }
}

}  // namespace
}  // namespace probekit::render
