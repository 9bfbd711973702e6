// Uploading a scene's meshes, materials and textures with direct state access, and the scene's
// default light as irradiance SH (runtime sh/lights.h).
#include "probekit/render/gpu_scene.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>

#include <epoxy/gl.h>

#include "blocks.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/lights.h"

namespace probekit::render {
namespace {

struct Vertex {
  float position[3];
  float normal[3];
  float uv0[2];
  float uv1[2];
  float color[4];
};
static_assert(sizeof(Vertex) == 56, "the vertex layout mesh.vert reads");

void append_vertices(const scene::Mesh& mesh, std::vector<Vertex>& out) {
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    Vertex v{};
    const Vec3& p = mesh.positions[i];
    v.position[0] = p.x;
    v.position[1] = p.y;
    v.position[2] = p.z;
    if (!mesh.normals.empty()) {  // else zero: the shader then uses the geometric normal
      v.normal[0] = mesh.normals[i].x;
      v.normal[1] = mesh.normals[i].y;
      v.normal[2] = mesh.normals[i].z;
    }
    if (!mesh.uvs[0].empty()) {
      v.uv0[0] = mesh.uvs[0][i].u;
      v.uv0[1] = mesh.uvs[0][i].v;
    }
    if (!mesh.uvs[1].empty()) {
      v.uv1[0] = mesh.uvs[1][i].u;
      v.uv1[1] = mesh.uvs[1][i].v;
    }
    const scene::Rgba c = mesh.colors.empty() ? scene::Rgba{} : mesh.colors[i];
    v.color[0] = c.r;
    v.color[1] = c.g;
    v.color[2] = c.b;
    v.color[3] = c.a;
    out.push_back(v);
  }
}

void set_vertex_format(GLuint vao) {
  struct Attribute {
    GLuint location;
    GLint size;
    GLuint offset;
  };
  const Attribute attributes[] = {{0, 3, offsetof(Vertex, position)},
                                  {1, 3, offsetof(Vertex, normal)},
                                  {2, 2, offsetof(Vertex, uv0)},
                                  {3, 2, offsetof(Vertex, uv1)},
                                  {4, 4, offsetof(Vertex, color)}};
  for (const Attribute& a : attributes) {
    glEnableVertexArrayAttrib(vao, a.location);
    glVertexArrayAttribFormat(vao, a.location, a.size, GL_FLOAT, GL_FALSE, a.offset);
    glVertexArrayAttribBinding(vao, a.location, 0);
  }
  // The per-vertex light stream lives in a buffer of its own (binding 1), bound per draw by
  // whoever computes it; disabled, the attribute reads as zero.
  glVertexArrayAttribFormat(vao, PK_ATTRIBUTE_VERTEX_LIGHT, 3, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(vao, PK_ATTRIBUTE_VERTEX_LIGHT, 1);
  glDisableVertexArrayAttrib(vao, PK_ATTRIBUTE_VERTEX_LIGHT);
}

GLint gl_wrap(scene::WrapMode mode) {
  switch (mode) {
    case scene::WrapMode::repeat: return GL_REPEAT;
    case scene::WrapMode::clamp_to_edge: return GL_CLAMP_TO_EDGE;
    case scene::WrapMode::mirrored_repeat: return GL_MIRRORED_REPEAT;
  }
  return GL_REPEAT;
}

GlObject make_sampler(const scene::TextureSampler& s) {
  GlObject sampler = create_sampler();
  glSamplerParameteri(sampler.get(), GL_TEXTURE_WRAP_S, gl_wrap(s.wrap_s));
  glSamplerParameteri(sampler.get(), GL_TEXTURE_WRAP_T, gl_wrap(s.wrap_t));
  glSamplerParameteri(sampler.get(), GL_TEXTURE_MAG_FILTER,
                      s.filter == scene::TextureFilter::nearest ? GL_NEAREST : GL_LINEAR);
  glSamplerParameteri(sampler.get(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  return sampler;
}

Result<GlObject> upload_texture(const scene::TextureImage& t, GLint max_size) {
  const scene::ImageRgba8& image = t.image;
  if (image.width > max_size || image.height > max_size) {
    return Error{"", t.name, "texture is larger than GL_MAX_TEXTURE_SIZE " + std::to_string(max_size),
                 ErrorKind::limit};
  }
  GlObject texture = create_texture(GL_TEXTURE_2D);
  const auto longest = static_cast<unsigned>(std::max(image.width, image.height));
  const auto levels = static_cast<GLsizei>(std::bit_width(longest));
  glTextureStorage2D(texture.get(), levels, t.encoding == scene::ColorEncoding::srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8,
                     image.width, image.height);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  // glTF's UV (0, 0) is the first stored row, and GL's t = 0 is the first uploaded row: no flip.
  glTextureSubImage2D(texture.get(), 0, 0, 0, image.width, image.height, GL_RGBA, GL_UNSIGNED_BYTE,
                      image.pixels.data());
  glGenerateTextureMipmap(texture.get());
  return texture;
}

GlObject make_white_texture() {
  GlObject texture = create_texture(GL_TEXTURE_2D);
  const std::uint8_t white[4] = {255, 255, 255, 255};
  glTextureStorage2D(texture.get(), 1, GL_RGBA8, 1, 1);
  glTextureSubImage2D(texture.get(), 0, 0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, white);
  return texture;
}

gpu::MaterialConstants material_constants(const scene::Material& m) {
  gpu::MaterialConstants c{};
  c.base_color_factor = {m.base_color_factor.r, m.base_color_factor.g, m.base_color_factor.b, m.base_color_factor.a};
  const Vec3 e = m.emission_factor();
  c.emission = {e.x, e.y, e.z, 0.0f};
  std::uint32_t flags = 0;
  if (m.base_color_texture.present()) flags |= PK_MATERIAL_BASE_TEXTURE;
  if (m.emissive_texture.present()) flags |= PK_MATERIAL_EMISSIVE_TEXTURE;
  if (m.double_sided) flags |= PK_MATERIAL_DOUBLE_SIDED;
  const std::uint32_t alpha = m.alpha_mode == scene::AlphaMode::mask    ? PK_ALPHA_MASK
                              : m.alpha_mode == scene::AlphaMode::blend ? PK_ALPHA_BLEND
                                                                        : PK_ALPHA_OPAQUE;
  c.flags = {flags, alpha, m.base_color_texture.uv_set, m.emissive_texture.uv_set};
  c.alpha = {m.alpha_cutoff, m.metallic_factor, m.roughness_factor, 0.0f};
  return c;
}

}  // namespace

SceneLighting lighting_for_scene(const scene::Scene& scene) {
  const Vec3 sky = scene.sky ? scene.sky->sky_radiance : Vec3{0.55f, 0.62f, 0.75f};
  const Vec3 ground = scene.sky ? scene.sky->ground_radiance : Vec3{0.25f, 0.22f, 0.2f};
  RadianceSh radiance = sh_hemisphere_light({0.0f, 1.0f, 0.0f}, sky, ground);
  SceneLighting lighting;
  for (const scene::Light& light : scene.lights) {
    if (light.type != scene::LightType::directional) continue;
    const DirectionalLight d{-light.direction, light.color * light.intensity};
    if (!light.baked && lighting.realtime.size() < PK_MAX_DIRECTIONAL_LIGHTS) {
      lighting.realtime.push_back(d);
    } else {
      radiance += sh_directional_light(d.direction, d.illuminance);
    }
  }
  if (!scene.sky && scene.lights.empty()) {
    radiance += sh_directional_light(normalize(Vec3{0.4f, 0.8f, 0.45f}), Vec3{2.0f, 2.0f, 2.0f});
  }
  lighting.environment = convolve_cosine(radiance);
  lighting.background = sky;
  return lighting;
}

Result<GpuScene> GpuScene::upload(const scene::Scene& scene) {
  if (scene.vertex_count() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()) ||
      scene.triangle_count() * 3 > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    return Error{scene.source, "meshes", "more than 2^31 vertices or indices", ErrorKind::limit};
  }
  GpuScene g;
  std::vector<Vertex> vertices;
  std::vector<std::uint32_t> indices;
  vertices.reserve(scene.vertex_count());
  indices.reserve(scene.triangle_count() * 3);
  for (const scene::Mesh& mesh : scene.meshes) {
    g.draws_.push_back({static_cast<std::uint32_t>(mesh.indices.size()), static_cast<std::uint32_t>(indices.size()),
                        static_cast<std::int32_t>(vertices.size()), mesh.material,
                        (mesh.bounds.min + mesh.bounds.max) * 0.5f, mesh.bounds});
    append_vertices(mesh, vertices);
    indices.insert(indices.end(), mesh.indices.begin(), mesh.indices.end());
  }
  g.triangles_ = indices.size() / 3;
  g.vertex_count_ = vertices.size();
  g.vertices_ = create_buffer();
  g.indices_ = create_buffer();
  glNamedBufferStorage(g.vertices_.get(),
                       static_cast<GLsizeiptr>(std::max<std::size_t>(vertices.size(), 1) * sizeof(Vertex)),
                       vertices.empty() ? nullptr : vertices.data(), 0);
  glNamedBufferStorage(g.indices_.get(), static_cast<GLsizeiptr>(std::max<std::size_t>(indices.size(), 1) * 4),
                       indices.empty() ? nullptr : indices.data(), 0);
  g.vao_ = create_vertex_array();
  glVertexArrayVertexBuffer(g.vao_.get(), 0, g.vertices_.get(), 0, sizeof(Vertex));
  glVertexArrayElementBuffer(g.vao_.get(), g.indices_.get());
  set_vertex_format(g.vao_.get());

  GLint max_size = 0, alignment = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  glGetIntegerv(GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT, &alignment);
  for (const scene::TextureImage& t : scene.textures) {
    Result<GlObject> texture = upload_texture(t, max_size);
    if (!texture) {
      Error e = texture.error();
      e.file = scene.source;
      return e;
    }
    g.textures_.push_back(std::move(*texture));
  }
  g.white_ = make_white_texture();

  const auto align = static_cast<std::size_t>(std::max(alignment, 1));
  g.material_stride_ = (sizeof(gpu::MaterialConstants) + align - 1) / align * align;
  std::vector<std::uint8_t> blocks(std::max<std::size_t>(scene.materials.size(), 1) * g.material_stride_, 0);
  for (std::size_t i = 0; i < scene.materials.size(); ++i) {
    const scene::Material& m = scene.materials[i];
    const gpu::MaterialConstants c = material_constants(m);
    std::memcpy(blocks.data() + i * g.material_stride_, &c, sizeof(c));
    MaterialState state;
    state.double_sided = m.double_sided;
    state.blend = m.alpha_mode == scene::AlphaMode::blend;
    state.alpha_mask = m.alpha_mode == scene::AlphaMode::mask;
    if (m.base_color_texture.present()) {
      state.base_color_texture = g.textures_[static_cast<std::size_t>(m.base_color_texture.texture)].get();
      g.samplers_.push_back(make_sampler(m.base_color_texture.sampler));
      state.base_color_sampler = g.samplers_.back().get();
    }
    if (m.emissive_texture.present()) {
      state.emissive_texture = g.textures_[static_cast<std::size_t>(m.emissive_texture.texture)].get();
      g.samplers_.push_back(make_sampler(m.emissive_texture.sampler));
      state.emissive_sampler = g.samplers_.back().get();
    }
    g.materials_.push_back(state);
  }
  g.material_buffer_ = create_buffer();
  glNamedBufferStorage(g.material_buffer_.get(), static_cast<GLsizeiptr>(blocks.size()), blocks.data(), 0);
  return g;
}

void GpuScene::bind_vertex_light(std::uint32_t buffer, std::size_t offset) const {
  if (buffer == 0) {
    glDisableVertexArrayAttrib(vao_.get(), PK_ATTRIBUTE_VERTEX_LIGHT);
    return;
  }
  glVertexArrayVertexBuffer(vao_.get(), 1, buffer, static_cast<GLintptr>(offset), 3 * sizeof(float));
  glEnableVertexArrayAttrib(vao_.get(), PK_ATTRIBUTE_VERTEX_LIGHT);
}

}  // namespace probekit::render
