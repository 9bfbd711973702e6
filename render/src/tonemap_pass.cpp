// The tone-mapping pass: a full-screen triangle, one source texel per output pixel.
#include "probekit/render/tonemap_pass.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include <epoxy/gl.h>

#include "blocks.h"
#include "probekit/render/hdr_target.h"

namespace probekit::render {
namespace {

gpu::TonemapConstants constants_for(const TonemapPassSettings& s, float exposure) {
  gpu::TonemapConstants c{};
  c.exposure = {exposure, s.tonemap.white, 0.0f, 0.0f};
  c.tone_operator = {static_cast<std::int32_t>(s.tonemap.op), 0, 0, 0};
  const HableParams& h = s.tonemap.hable;
  c.hable_abcd = {h.a, h.b, h.c, h.d};
  c.hable_efw = {h.e, h.f, h.white, 0.0f};
  return c;
}

}  // namespace

Result<std::unique_ptr<TonemapPass>> TonemapPass::create(const TonemapPassSettings& settings) {
  const ShaderFile files[] = {{ShaderStage::vertex, "fullscreen.vert"}, {ShaderStage::fragment, "tonemap.frag"}};
  const HdrTarget* target = find_hdr_target(settings.source_encoding);
  if (target == nullptr) return Error{"", "target", "not a render-target format", ErrorKind::invalid_argument};
  Result<ShaderProgram> program = build_program(files, shader_sources_for_target(*target));
  if (!program) return program.error();
  return std::unique_ptr<TonemapPass>(new TonemapPass(settings, std::move(*program)));
}

TonemapPass::TonemapPass(TonemapPassSettings settings, ShaderProgram program)
    : settings_(std::move(settings)),
      program_(std::move(program)),
      vao_(create_vertex_array()),
      constants_(create_buffer()) {
  GLint alignment = 0;
  glGetIntegerv(GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT, &alignment);
  const auto a = static_cast<std::size_t>(std::max(alignment, 1));
  constants_stride_ = (sizeof(gpu::TonemapConstants) + a - 1) / a * a;
  glNamedBufferStorage(constants_.get(), static_cast<GLsizeiptr>(constants_stride_ * PK_MAX_VIEWS), nullptr,
                       GL_DYNAMIC_STORAGE_BIT);
}

Status TonemapPass::run(TargetSet& targets) {
  Result<const Target*> source = targets.get(settings_.source);
  if (!source) return source.error();
  const Extent size = (*source)->size;
  if (Status s = targets.ensure(settings_.output, settings_.output_format, size); !s) return s;
  const Target* output = targets.find(settings_.output);
  if (!framebuffer_ || framebuffer_texture_ != output->texture.get()) {
    const Target* colors[] = {output};
    Result<GlObject> fbo = make_framebuffer(colors, nullptr);
    if (!fbo) return fbo.error();
    framebuffer_ = std::move(*fbo);
    framebuffer_texture_ = output->texture.get();
  }
  std::vector<TonemapPassSettings::View> views = settings_.views;
  if (views.empty()) views.push_back({{0, 0, size.width, size.height}, settings_.exposure});
  if (views.size() > PK_MAX_VIEWS) {
    return Error{"", "views", "at most " + std::to_string(PK_MAX_VIEWS) + " views", ErrorKind::invalid_argument};
  }
  std::vector<std::uint8_t> blocks(views.size() * constants_stride_, 0);
  for (std::size_t v = 0; v < views.size(); ++v) {
    const gpu::TonemapConstants c = constants_for(settings_, views[v].exposure);
    std::memcpy(blocks.data() + v * constants_stride_, &c, sizeof(c));
  }
  glNamedBufferSubData(constants_.get(), 0, static_cast<GLsizeiptr>(blocks.size()), blocks.data());

  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer_.get());
  if (settings_.output_format == TargetFormat::srgb8_alpha8) {
    glEnable(GL_FRAMEBUFFER_SRGB);
  } else {
    glDisable(GL_FRAMEBUFFER_SRGB);
  }
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glUseProgram(program_.id());
  glBindTextureUnit(PK_UNIT_SOURCE, (*source)->texture.get());
  glBindSampler(PK_UNIT_SOURCE, 0);
  glBindVertexArray(vao_.get());
  for (std::size_t v = 0; v < views.size(); ++v) {
    const Viewport& r = views[v].viewport;
    glViewport(r.x, r.y, r.width, r.height);
    glBindBufferRange(GL_UNIFORM_BUFFER, PK_BINDING_TONEMAP, constants_.get(),
                      static_cast<GLintptr>(v * constants_stride_), sizeof(gpu::TonemapConstants));
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  glDisable(GL_FRAMEBUFFER_SRGB);
  return Ok{};
}

}  // namespace probekit::render
