// shaders/sh.glsl against runtime sh/eval.h: the irradiance of an SH environment, packed as the
// frame block packs it (the atlas's f[3 i + c], 4 to a vec4), evaluated per pixel for normals
// read from a float target, compared with eval_irradiance().
//
// Tolerance: 1e-6 of the environment's scale (the sum of the coefficients' magnitudes): both
// sides are float, the C++ sums the nine terms as a tree and the GLSL in order, and the driver
// may fuse multiply-adds, so they agree to a few float ulps of the largest term (measured on
// llvmpipe: 4.3e-6 at a scale of 45, 9.5e-8 of it).
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include "blocks.h"
#include "gl/gl_test_util.h"
#include "probekit/render/shader.h"
#include "probekit/render/targets.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/lights.h"
#include "probekit/runtime/world/gpu_pack.h"

namespace probekit::render {
namespace {

constexpr int kWidth = 64, kHeight = 32;

const char* kTwinShader = R"(#version 450 core
#include "blocks.h"
#include "sh.glsl"
layout(binding = PK_UNIT_SOURCE) uniform sampler2D source;
layout(location = 0) out vec4 out_color;
void main() {
  vec3 n = texelFetch(source, ivec2(gl_FragCoord.xy), 0).xyz;
  out_color = vec4(pk_sh_irradiance(frame.environment_sh, n), 1.0);
}
)";

// Unit normals spread over the sphere (a latitude-longitude grid, poles included).
std::vector<float> normals() {
  std::vector<float> rgba;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const float theta = 3.14159265f * static_cast<float>(y) / static_cast<float>(kHeight - 1);
      const float phi = 6.2831853f * static_cast<float>(x) / static_cast<float>(kWidth);
      rgba.insert(rgba.end(),
                  {std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi), 0.0f});
    }
  }
  return rgba;
}

TEST(ShTwin, IrradianceMatchesEvalIrradiance) {
  PROBEKIT_REQUIRE_GL();
  // A sky, a sun and random higher-order detail, so every coefficient is non-zero.
  RadianceSh radiance = sh_hemisphere_light({0.0f, 1.0f, 0.0f}, {0.6f, 0.7f, 0.9f}, {0.2f, 0.15f, 0.1f});
  radiance += sh_directional_light(normalize(Vec3{0.3f, 0.8f, -0.5f}), {3.0f, 2.5f, 2.0f});
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) radiance.at(c, i) += u(rng);
  }
  const IrradianceSh irradiance = convolve_cosine(radiance);
  float scale = 0.0f;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) scale += std::fabs(irradiance.at(c, i));
  }

  ShaderSources sources = ShaderSources::embedded();
  sources.add("sh_twin.frag", kTwinShader);
  const ShaderFile files[] = {{ShaderStage::vertex, "fullscreen.vert"}, {ShaderStage::fragment, "sh_twin.frag"}};
  Result<ShaderProgram> program = build_program(files, sources);
  ASSERT_TRUE(program.ok()) << program.error().to_string();

  TargetSet targets;
  ASSERT_TRUE(targets.ensure("normals", TargetFormat::rgba32f, {kWidth, kHeight}).ok());
  ASSERT_TRUE(targets.ensure("out", TargetFormat::rgba32f, {kWidth, kHeight}).ok());
  const std::vector<float> n = normals();
  upload_rgba32f(*targets.find("normals"), n);
  const Target* colours[] = {targets.find("out")};
  Result<GlObject> fbo = make_framebuffer(colours, nullptr);
  ASSERT_TRUE(fbo.ok());

  gpu::FrameConstants frame{};
  const std::array<float, 27> packed = gpu_coefficients(irradiance);
  for (std::size_t k = 0; k < 27; ++k) (&frame.environment_sh[k / 4].x)[k % 4] = packed[k];
  GlObject ubo = create_buffer();
  glNamedBufferStorage(ubo.get(), sizeof(frame), &frame, 0);
  GlObject vao = create_vertex_array();
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo->get());
  glViewport(0, 0, kWidth, kHeight);
  glUseProgram(program->id());
  glBindBufferBase(GL_UNIFORM_BUFFER, PK_BINDING_FRAME, ubo.get());
  glBindTextureUnit(PK_UNIT_SOURCE, targets.find("normals")->texture.get());
  glBindVertexArray(vao.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  const std::vector<float> out = read_rgba32f(*targets.find("out"));

  float worst = 0.0f;
  for (std::size_t p = 0; p < n.size() / 4; ++p) {
    const Vec3 expected = eval_irradiance(irradiance, Vec3{n[4 * p], n[4 * p + 1], n[4 * p + 2]});
    for (int c = 0; c < 3; ++c) {
      const float err = std::fabs(out[4 * p + static_cast<std::size_t>(c)] - expected[c]);
      worst = std::max(worst, err);
      EXPECT_LE(err, 1e-6f * scale) << "pixel " << p << " channel " << c;
    }
  }
  std::printf("max |GLSL - C++| = %.3g (scale %.3g: %.3g relative)\n", static_cast<double>(worst),
              static_cast<double>(scale), static_cast<double>(worst / scale));
}

}  // namespace
}  // namespace probekit::render
