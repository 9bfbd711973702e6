// Render targets and framebuffers, created with direct state access (immutable storage).
#include "probekit/render/targets.h"

#include <cstring>

#include <epoxy/gl.h>

#include "probekit/runtime/core/assert.h"

namespace probekit::render {
namespace {

GLenum internal_format(TargetFormat f) {
  switch (f) {
    case TargetFormat::rgba16f: return GL_RGBA16F;
    case TargetFormat::rgba32f: return GL_RGBA32F;
    case TargetFormat::srgb8_alpha8: return GL_SRGB8_ALPHA8;
    case TargetFormat::depth32f: return GL_DEPTH_COMPONENT32F;
    case TargetFormat::rgba8: return GL_RGBA8;
    case TargetFormat::rgb10_a2: return GL_RGB10_A2;
    case TargetFormat::r11g11b10f: return GL_R11F_G11F_B10F;
  }
  return GL_RGBA16F;
}

// The client format and type that transfer a target's texels as read_words() lays them out.
struct PixelTransfer {
  GLenum format, type;
};
PixelTransfer raw_transfer(TargetFormat f) {
  switch (f) {
    case TargetFormat::rgba16f: return {GL_RGBA, GL_HALF_FLOAT};
    case TargetFormat::rgba32f: return {GL_RGBA, GL_FLOAT};
    case TargetFormat::srgb8_alpha8:
    case TargetFormat::rgba8: return {GL_RGBA, GL_UNSIGNED_BYTE};
    case TargetFormat::depth32f: return {GL_DEPTH_COMPONENT, GL_FLOAT};
    case TargetFormat::rgb10_a2: return {GL_RGBA, GL_UNSIGNED_INT_2_10_10_10_REV};
    case TargetFormat::r11g11b10f: return {GL_RGB, GL_UNSIGNED_INT_10F_11F_11F_REV};
  }
  return {GL_RGBA, GL_UNSIGNED_BYTE};
}

std::size_t pixel_count(const Target& t) {
  return static_cast<std::size_t>(t.size.width) * static_cast<std::size_t>(t.size.height);
}

std::string status_name(GLenum status) {
  switch (status) {
    case GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT: return "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT";
    case GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT: return "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT";
    case GL_FRAMEBUFFER_UNSUPPORTED: return "GL_FRAMEBUFFER_UNSUPPORTED";
    default: return "status " + std::to_string(status);
  }
}

}  // namespace

std::string_view to_string(TargetFormat format) {
  switch (format) {
    case TargetFormat::rgba16f: return "rgba16f";
    case TargetFormat::rgba32f: return "rgba32f";
    case TargetFormat::srgb8_alpha8: return "srgb8_alpha8";
    case TargetFormat::depth32f: return "depth32f";
    case TargetFormat::rgba8: return "rgba8";
    case TargetFormat::rgb10_a2: return "rgb10_a2";
    case TargetFormat::r11g11b10f: return "r11g11b10f";
  }
  return "?";
}

std::size_t words_per_pixel(TargetFormat format) {
  switch (format) {
    case TargetFormat::rgba16f: return 2;
    case TargetFormat::rgba32f: return 4;
    default: return 1;
  }
}

Status TargetSet::ensure(const std::string& name, TargetFormat format, Extent size) {
  if (size.width <= 0 || size.height <= 0) {
    return Error{"", name, "target size must be positive", ErrorKind::invalid_argument};
  }
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (size.width > max_size || size.height > max_size) {
    return Error{"", name, "target is larger than GL_MAX_TEXTURE_SIZE " + std::to_string(max_size), ErrorKind::limit};
  }
  auto it = targets_.find(name);
  if (it != targets_.end() && it->second.format == format && it->second.size == size) return Ok{};
  Target t{name, format, size, create_texture(GL_TEXTURE_2D)};
  glTextureStorage2D(t.texture.get(), 1, internal_format(format), size.width, size.height);
  glTextureParameteri(t.texture.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t.texture.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTextureParameteri(t.texture.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.texture.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  targets_.insert_or_assign(name, std::move(t));
  return Ok{};
}

const Target* TargetSet::find(const std::string& name) const {
  auto it = targets_.find(name);
  return it == targets_.end() ? nullptr : &it->second;
}

Result<const Target*> TargetSet::get(const std::string& name) const {
  const Target* t = find(name);
  if (t == nullptr) return Error{"", name, "no render target of this name", ErrorKind::invalid_argument};
  return t;
}

Result<GlObject> make_framebuffer(std::span<const Target* const> colors, const Target* depth) {
  GlObject fbo = create_framebuffer();
  std::vector<GLenum> buffers;
  for (std::size_t i = 0; i < colors.size(); ++i) {
    const auto attachment = static_cast<GLenum>(GL_COLOR_ATTACHMENT0 + i);
    glNamedFramebufferTexture(fbo.get(), attachment, colors[i]->texture.get(), 0);
    buffers.push_back(attachment);
  }
  if (depth != nullptr) glNamedFramebufferTexture(fbo.get(), GL_DEPTH_ATTACHMENT, depth->texture.get(), 0);
  glNamedFramebufferDrawBuffers(fbo.get(), static_cast<GLsizei>(buffers.size()), buffers.data());
  const GLenum status = glCheckNamedFramebufferStatus(fbo.get(), GL_DRAW_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    return Error{"", colors.empty() ? "framebuffer" : colors[0]->name, "framebuffer incomplete: " + status_name(status),
                 ErrorKind::internal};
  }
  return fbo;
}

std::vector<float> read_rgba32f(const Target& target) {
  std::vector<float> out(pixel_count(target) * 4);
  glGetTextureImage(target.texture.get(), 0, GL_RGBA, GL_FLOAT, static_cast<GLsizei>(out.size() * sizeof(float)),
                    out.data());
  return out;
}

void upload_rgba32f(const Target& target, std::span<const float> rgba) {
  PROBEKIT_ASSERT(rgba.size() == pixel_count(target) * 4, "upload needs 4 floats per pixel");
  glTextureSubImage2D(target.texture.get(), 0, 0, 0, target.size.width, target.size.height, GL_RGBA, GL_FLOAT,
                      rgba.data());
}

std::vector<std::uint32_t> read_words(const Target& target) {
  std::vector<std::uint32_t> out(pixel_count(target) * words_per_pixel(target.format));
  const PixelTransfer t = raw_transfer(target.format);
  // Rows of every format are a multiple of 4 bytes, so the default pack alignment fits.
  glGetTextureImage(target.texture.get(), 0, t.format, t.type, static_cast<GLsizei>(out.size() * sizeof(std::uint32_t)),
                    out.data());
  return out;
}

void upload_words(const Target& target, std::span<const std::uint32_t> words) {
  PROBEKIT_ASSERT(words.size() == pixel_count(target) * words_per_pixel(target.format),
                  "upload needs words_per_pixel(format) words per pixel");
  const PixelTransfer t = raw_transfer(target.format);
  glTextureSubImage2D(target.texture.get(), 0, 0, 0, target.size.width, target.size.height, t.format, t.type,
                      words.data());
}

io::ImageRgb8 read_display_image(const Target& target) {
  std::vector<std::uint8_t> rgba(pixel_count(target) * 4);
  glGetTextureImage(target.texture.get(), 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(rgba.size()), rgba.data());
  io::ImageRgb8 image(target.size.width, target.size.height);
  const auto w = static_cast<std::size_t>(target.size.width), h = static_cast<std::size_t>(target.size.height);
  for (std::size_t y = 0; y < h; ++y) {
    const std::uint8_t* src = rgba.data() + (h - 1 - y) * w * 4;  // GL row 0 is the bottom
    std::uint8_t* dst = image.pixels.data() + y * w * 3;
    for (std::size_t x = 0; x < w; ++x) std::memcpy(dst + 3 * x, src + 4 * x, 3);
  }
  return image;
}

}  // namespace probekit::render
