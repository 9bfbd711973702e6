// Creation and deletion of GL objects through direct state access.
#include "probekit/render/gl_object.h"

#include <epoxy/gl.h>

namespace probekit::render {

void GlObject::reset() {
  if (name_ == 0) return;
  const GLuint n = name_;
  switch (type_) {
    case GlObjectType::buffer: glDeleteBuffers(1, &n); break;
    case GlObjectType::texture: glDeleteTextures(1, &n); break;
    case GlObjectType::framebuffer: glDeleteFramebuffers(1, &n); break;
    case GlObjectType::vertex_array: glDeleteVertexArrays(1, &n); break;
    case GlObjectType::sampler: glDeleteSamplers(1, &n); break;
    case GlObjectType::query: glDeleteQueries(1, &n); break;
    case GlObjectType::program: glDeleteProgram(n); break;
    case GlObjectType::shader: glDeleteShader(n); break;
  }
  name_ = 0;
}

GlObject create_buffer() {
  GLuint n = 0;
  glCreateBuffers(1, &n);
  return {GlObjectType::buffer, n};
}
GlObject create_texture(std::uint32_t target) {
  GLuint n = 0;
  glCreateTextures(target, 1, &n);
  return {GlObjectType::texture, n};
}
GlObject create_framebuffer() {
  GLuint n = 0;
  glCreateFramebuffers(1, &n);
  return {GlObjectType::framebuffer, n};
}
GlObject create_vertex_array() {
  GLuint n = 0;
  glCreateVertexArrays(1, &n);
  return {GlObjectType::vertex_array, n};
}
GlObject create_sampler() {
  GLuint n = 0;
  glCreateSamplers(1, &n);
  return {GlObjectType::sampler, n};
}
GlObject create_query(std::uint32_t target) {
  GLuint n = 0;
  glCreateQueries(target, 1, &n);
  return {GlObjectType::query, n};
}

}  // namespace probekit::render
