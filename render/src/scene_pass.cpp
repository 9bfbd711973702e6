// The forward scene pass into the HDR target (reverse-Z depth, glTF material states).
#include "probekit/render/scene_pass.h"

#include <algorithm>

#include <epoxy/gl.h>

#include "blocks.h"
#include "probekit/runtime/world/gpu_pack.h"

namespace probekit::render {
namespace {

gpu::mat4 to_gpu(const Mat4& m) {
  gpu::mat4 out{};
  for (int c = 0; c < 4; ++c) {
    out.columns[c] = {m.at(0, c), m.at(1, c), m.at(2, c), m.at(3, c)};
  }
  return out;
}

gpu::FrameConstants frame_constants(const ScenePassSettings& s) {
  gpu::FrameConstants f{};
  const float aspect = static_cast<float>(s.size.width) / static_cast<float>(s.size.height);
  f.clip_from_world = to_gpu(s.camera.clip_from_world(aspect));
  f.camera_position = {s.camera.position.x, s.camera.position.y, s.camera.position.z, 0.0f};
  // The atlas texels' packing (world/gpu_pack.h): f[3 i + c], 4 to a vec4.
  const std::array<float, 27> sh = gpu_coefficients(s.lighting.environment);
  for (std::size_t k = 0; k < 28; ++k) {
    float* v = &f.environment_sh[k / 4].x;
    v[k % 4] = k < 27 ? sh[k] : 0.0f;
  }
  const std::size_t n = std::min<std::size_t>(s.lighting.realtime.size(), PK_MAX_DIRECTIONAL_LIGHTS);
  for (std::size_t i = 0; i < n; ++i) {
    const DirectionalLight& l = s.lighting.realtime[i];
    f.light_direction[i] = {l.direction.x, l.direction.y, l.direction.z, 0.0f};
    f.light_illuminance[i] = {l.illuminance.x, l.illuminance.y, l.illuminance.z, 0.0f};
  }
  f.counts = {static_cast<std::uint32_t>(n), 0, 0, 0};
  return f;
}

}  // namespace

Result<std::unique_ptr<ScenePass>> ScenePass::create(const GpuScene& scene, const ScenePassSettings& settings) {
  const ShaderFile files[] = {{ShaderStage::vertex, "mesh.vert"}, {ShaderStage::fragment, "mesh.frag"}};
  Result<ShaderProgram> program = build_program(files);
  if (!program) return program.error();
  return std::unique_ptr<ScenePass>(new ScenePass(scene, settings, std::move(*program)));
}

ScenePass::ScenePass(const GpuScene& scene, ScenePassSettings settings, ShaderProgram program)
    : scene_(scene), settings_(std::move(settings)), program_(std::move(program)), frame_constants_(create_buffer()) {
  glNamedBufferStorage(frame_constants_.get(), sizeof(gpu::FrameConstants), nullptr, GL_DYNAMIC_STORAGE_BIT);
}

void ScenePass::upload_frame_constants() {
  const gpu::FrameConstants f = frame_constants(settings_);
  glNamedBufferSubData(frame_constants_.get(), 0, sizeof(f), &f);
}

void ScenePass::draw(const GpuScene::Draw& d) {
  const GpuScene::MaterialState& m = scene_.materials()[d.material];
  if (m.double_sided) {
    glDisable(GL_CULL_FACE);
  } else {
    glEnable(GL_CULL_FACE);
  }
  glBindBufferRange(GL_UNIFORM_BUFFER, PK_BINDING_MATERIAL, scene_.material_buffer(),
                    static_cast<GLintptr>(d.material * scene_.material_stride()), sizeof(gpu::MaterialConstants));
  glBindTextureUnit(PK_UNIT_BASE_COLOR, m.base_color_texture != 0 ? m.base_color_texture : scene_.white_texture());
  glBindSampler(PK_UNIT_BASE_COLOR, m.base_color_sampler);
  glBindTextureUnit(PK_UNIT_EMISSIVE, m.emissive_texture != 0 ? m.emissive_texture : scene_.white_texture());
  glBindSampler(PK_UNIT_EMISSIVE, m.emissive_sampler);
  glDrawElementsBaseVertex(GL_TRIANGLES, static_cast<GLsizei>(d.index_count), GL_UNSIGNED_INT,
                           reinterpret_cast<const void*>(static_cast<std::uintptr_t>(d.first_index) * 4u),
                           d.base_vertex);
}

Status ScenePass::run(TargetSet& targets) {
  if (Status s = targets.ensure(settings_.color, TargetFormat::rgba16f, settings_.size); !s) return s;
  if (Status s = targets.ensure(settings_.depth, TargetFormat::depth32f, settings_.size); !s) return s;
  const Target* color = targets.find(settings_.color);
  if (!framebuffer_ || framebuffer_texture_ != color->texture.get()) {
    const Target* colors[] = {color};
    Result<GlObject> fbo = make_framebuffer(colors, targets.find(settings_.depth));
    if (!fbo) return fbo.error();
    framebuffer_ = std::move(*fbo);
    framebuffer_texture_ = color->texture.get();
  }
  upload_frame_constants();

  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer_.get());
  glViewport(0, 0, settings_.size.width, settings_.size.height);
  glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
  const Vec3& bg = settings_.lighting.background;
  const float clear_color[4] = {bg.x, bg.y, bg.z, 0.0f};
  const float clear_depth = 0.0f;  // reverse-Z: 0 is the far plane
  glDepthMask(GL_TRUE);
  glClearNamedFramebufferfv(framebuffer_.get(), GL_COLOR, 0, clear_color);
  glClearNamedFramebufferfv(framebuffer_.get(), GL_DEPTH, 0, &clear_depth);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glDisable(GL_BLEND);
  glUseProgram(program_.id());
  glBindBufferBase(GL_UNIFORM_BUFFER, PK_BINDING_FRAME, frame_constants_.get());
  glBindVertexArray(scene_.vertex_array());

  std::vector<const GpuScene::Draw*> blended;
  for (const GpuScene::Draw& d : scene_.draws()) {
    if (scene_.materials()[d.material].blend) {
      blended.push_back(&d);
    } else {
      draw(d);
    }
  }
  if (!blended.empty()) {
    const Vec3 eye = settings_.camera.position;
    std::stable_sort(blended.begin(), blended.end(),
                     [&](const auto* a, const auto* b) { return length(a->centre - eye) > length(b->centre - eye); });
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    for (const GpuScene::Draw* d : blended) draw(*d);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  return Ok{};
}

}  // namespace probekit::render
