// sh.glsl's pk_sh_glossy, the glossy reflection the mesh shader takes from irradiance SH,
// against the C++ it reduces to: at roughness 0 the lobe keeps every band, so the result is the
// radiance SH evaluated along r (eval_radiance of runtime sh/eval.h); otherwise each band is
// scaled by exp(-l^2 / (2 s)), s = max(2 / roughness^4 - 2, 1), computed here in double; at
// roughness 1 that is a Phong lobe of exponent 1: the reflection still varies with direction,
// less than the mirror's. Negative results are clamped, as on both
// sides. Tolerance 1e-5 of the largest radiance coefficient (float against double).
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include "blocks.h"
#include "gl/gl_test_util.h"
#include "probekit/render/shader.h"
#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/lights.h"
#include "probekit/runtime/world/gpu_pack.h"

namespace probekit::render {
namespace {

const char* kShader = R"(#version 450 core
layout(local_size_x = 64) in;
#include "blocks.h"
#include "sh.glsl"
layout(std430, binding = 5) readonly buffer Dirs { vec4 dirs[]; };   // xyz direction, w roughness
layout(std430, binding = 6) writeonly buffer Out { vec4 results[]; };
uniform uint count;
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= count) return;
  results[i] = vec4(pk_sh_glossy(frame.environment_sh, dirs[i].xyz, dirs[i].w), 0.0);
}
)";

// The band factors of the lobe, in double: g_l / A_l.
Vec3 expected_glossy(const RadianceSh& radiance, const Vec3& r, double roughness) {
  const double alpha = std::max(roughness * roughness, 1e-3);
  const double s = std::max(2.0 / (alpha * alpha) - 2.0, 1.0);
  const double g[3] = {1.0, std::exp(-0.5 / s), std::exp(-2.0 / s)};
  const auto y = sh_basis(r);
  Vec3 out{};
  for (int c = 0; c < 3; ++c) {
    double sum = 0.0;
    for (int i = 0; i < kShCoeffCount; ++i) {
      const int l = i == 0 ? 0 : (i < 4 ? 1 : 2);
      sum += g[l] * static_cast<double>(radiance.at(c, i)) * static_cast<double>(y[static_cast<std::size_t>(i)]);
    }
    out[c] = static_cast<float>(std::max(sum, 0.0));
  }
  return out;
}

TEST(ShGlossyTwin, MatchesTheBandScaledRadianceAndItsLimits) {
  PROBEKIT_REQUIRE_GL();
  RadianceSh radiance = sh_hemisphere_light({0, 1, 0}, {0.5f, 0.6f, 0.8f}, {0.1f, 0.08f, 0.06f});
  radiance += sh_directional_light(normalize(Vec3{0.4f, 0.7f, -0.6f}), {4.0f, 3.6f, 3.0f});
  float scale = 0.0f;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) scale = std::max(scale, std::fabs(radiance.at(c, i)));
  }
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<float> dirs;
  std::vector<Vec3> rs;
  std::vector<float> roughness;
  for (int k = 0; k < 512; ++k) {
    const Vec3 r = normalize(Vec3{g(rng), g(rng), g(rng)});
    const float rough = k % 4 == 0 ? 0.0f : (k % 4 == 1 ? 1.0f : static_cast<float>(k % 97) / 96.0f);
    rs.push_back(r);
    roughness.push_back(rough);
    dirs.insert(dirs.end(), {r.x, r.y, r.z, rough});
  }
  ShaderSources sources = ShaderSources::embedded();
  sources.add("glossy_twin.comp", kShader);
  const ShaderFile files[] = {{ShaderStage::compute, "glossy_twin.comp"}};
  Result<ShaderProgram> program = build_program(files, sources);
  ASSERT_TRUE(program.ok()) << program.error().to_string();
  gpu::FrameConstants frame{};
  const std::array<float, 27> packed = gpu_coefficients(convolve_cosine(radiance));
  for (std::size_t k = 0; k < 27; ++k) (&frame.environment_sh[k / 4].x)[k % 4] = packed[k];
  GlObject ubo = create_buffer(), in = create_buffer(), out = create_buffer();
  glNamedBufferStorage(ubo.get(), sizeof(frame), &frame, 0);
  glNamedBufferStorage(in.get(), static_cast<GLsizeiptr>(dirs.size() * 4), dirs.data(), 0);
  glNamedBufferStorage(out.get(), static_cast<GLsizeiptr>(rs.size() * 16), nullptr, 0);
  glUseProgram(program->id());
  glBindBufferBase(GL_UNIFORM_BUFFER, PK_BINDING_FRAME, ubo.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, in.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, out.get());
  glUniform1ui(glGetUniformLocation(program->id(), "count"), static_cast<GLuint>(rs.size()));
  glDispatchCompute(static_cast<GLuint>((rs.size() + 63) / 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<float> result(rs.size() * 4);
  glGetNamedBufferSubData(out.get(), 0, static_cast<GLsizeiptr>(result.size() * 4), result.data());

  float worst = 0.0f;
  float rough_low = INFINITY, rough_high = 0.0f, mirror_low = INFINITY, mirror_high = 0.0f;
  for (std::size_t k = 0; k < rs.size(); ++k) {
    const Vec3 expected = expected_glossy(radiance, rs[k], roughness[k]);
    // The limits, from the runtime's own evaluation.
    if (roughness[k] == 0.0f) {
      const Vec3 mirror = eval_radiance(radiance, rs[k]);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(expected[c], std::max(mirror[c], 0.0f), 2e-3f * scale) << k;
    }
    if (roughness[k] == 1.0f) {
      rough_low = std::min(rough_low, result[4 * k + 1]);
      rough_high = std::max(rough_high, result[4 * k + 1]);
      mirror_low = std::min(mirror_low, std::max(eval_radiance(radiance, rs[k])[1], 0.0f));
      mirror_high = std::max(mirror_high, std::max(eval_radiance(radiance, rs[k])[1], 0.0f));
    }
    for (int c = 0; c < 3; ++c) {
      const float err = std::fabs(result[4 * k + static_cast<std::size_t>(c)] - expected[c]);
      worst = std::max(worst, err);
      EXPECT_LE(err, 1e-5f * scale) << "direction " << k << " roughness " << roughness[k];
    }
  }
  // At roughness 1 the reflection still follows the light (not the uniform mean of a lobe that
  // keeps band 0 only), and varies less than the mirror's.
  const float mean = radiance.at(1, 0) * 0.282095f;
  EXPECT_GT(rough_high - rough_low, 0.1f * mean);
  EXPECT_LT(rough_high - rough_low, mirror_high - mirror_low);
  std::printf("max |GLSL - C++| = %.3g of a largest coefficient %.3g\n", static_cast<double>(worst),
              static_cast<double>(scale));
}

}  // namespace
}  // namespace probekit::render
