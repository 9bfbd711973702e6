// Owning handles for OpenGL objects, created with direct state access (glCreate*) and deleted
// when the handle goes. Names are plain integers here so that headers need no GL header; the
// functions that make and use them are in src/ and expect the creating context to be current.
#pragma once

#include <cstdint>
#include <utility>

namespace probekit::render {

enum class GlObjectType { buffer, texture, framebuffer, vertex_array, sampler, query, program, shader };

class GlObject {
 public:
  GlObject() = default;
  GlObject(GlObjectType type, std::uint32_t name) : type_(type), name_(name) {}
  GlObject(GlObject&& o) noexcept : type_(o.type_), name_(std::exchange(o.name_, 0)) {}
  GlObject& operator=(GlObject&& o) noexcept {
    if (this != &o) {
      reset();
      type_ = o.type_;
      name_ = std::exchange(o.name_, 0);
    }
    return *this;
  }
  GlObject(const GlObject&) = delete;
  GlObject& operator=(const GlObject&) = delete;
  ~GlObject() { reset(); }

  std::uint32_t get() const { return name_; }
  explicit operator bool() const { return name_ != 0; }
  void reset();

 private:
  GlObjectType type_ = GlObjectType::buffer;
  std::uint32_t name_ = 0;
};

// glCreate* for each kind; texture and query take their GL target (GL_TEXTURE_2D, GL_TIME_ELAPSED).
GlObject create_buffer();
GlObject create_texture(std::uint32_t target);
GlObject create_framebuffer();
GlObject create_vertex_array();
GlObject create_sampler();
GlObject create_query(std::uint32_t target);

}  // namespace probekit::render
