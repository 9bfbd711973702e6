// The per-view log-average luminance reduction (shaders/exposure.comp).
#include "probekit/render/exposure_pass.h"

#include <array>

#include <epoxy/gl.h>

#include "blocks.h"
#include "probekit/render/hdr_target.h"

namespace probekit::render {

Result<std::unique_ptr<ExposurePass>> ExposurePass::create(const ExposurePassSettings& settings) {
  const HdrTarget* target = find_hdr_target(settings.target);
  if (target == nullptr) return Error{"", "target", "not a render-target format", ErrorKind::invalid_argument};
  const ShaderFile files[] = {{ShaderStage::compute, "exposure.comp"}};
  Result<ShaderProgram> program = build_program(files, shader_sources_for_target(*target));
  if (!program) return program.error();
  return std::unique_ptr<ExposurePass>(new ExposurePass(settings, std::move(*program)));
}

ExposurePass::ExposurePass(ExposurePassSettings settings, ShaderProgram program)
    : settings_(std::move(settings)), program_(std::move(program)), results_(create_buffer()) {
  glNamedBufferStorage(results_.get(), 16 * PK_MAX_VIEWS, nullptr, 0);
}

Status ExposurePass::run(TargetSet& targets) {
  Result<const Target*> source = targets.get(settings_.source);
  if (!source) return source.error();
  std::vector<Viewport> views = settings_.views;
  if (views.empty()) views.push_back({0, 0, (*source)->size.width, (*source)->size.height});
  if (views.size() > PK_MAX_VIEWS) {
    return Error{"", "views", "at most " + std::to_string(PK_MAX_VIEWS) + " views", ErrorKind::invalid_argument};
  }
  std::array<GLint, 4 * PK_MAX_VIEWS> rects{};
  for (std::size_t v = 0; v < views.size(); ++v) {
    rects[4 * v] = views[v].x;
    rects[4 * v + 1] = views[v].y;
    rects[4 * v + 2] = views[v].width;
    rects[4 * v + 3] = views[v].height;
  }
  const GLuint p = program_.id();
  glUseProgram(p);
  glUniform4iv(glGetUniformLocation(p, "viewports"), PK_MAX_VIEWS, rects.data());
  glUniform1f(glGetUniformLocation(p, "delta"), settings_.delta);
  glBindTextureUnit(PK_UNIT_SOURCE, (*source)->texture.get());
  glBindSampler(PK_UNIT_SOURCE, 0);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, PK_STORAGE_EXPOSURE, results_.get());
  glDispatchCompute(static_cast<GLuint>(views.size()), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  measured_views_ = views.size();
  return Ok{};
}

std::vector<ViewLuminance> ExposurePass::results() const {
  std::vector<float> raw(4 * measured_views_);
  if (!raw.empty()) {
    glGetNamedBufferSubData(results_.get(), 0, static_cast<GLsizeiptr>(raw.size() * sizeof(float)), raw.data());
  }
  std::vector<ViewLuminance> out(measured_views_);
  for (std::size_t v = 0; v < measured_views_; ++v) {
    out[v] = {raw[4 * v], static_cast<std::size_t>(raw[4 * v + 1]), static_cast<std::size_t>(raw[4 * v + 2])};
  }
  return out;
}

}  // namespace probekit::render
