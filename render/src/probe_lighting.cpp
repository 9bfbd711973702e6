// Upload of the probe atlas (world/gpu_pack.h) for probe_lookup.glsl.
#include "probekit/render/probe_lighting.h"

#include <string>
#include <vector>

#include <epoxy/gl.h>

#include "blocks.h"

namespace probekit::render {

// The GLSL blocks are the runtime's structures byte for byte: the atlas constants and volume
// constants are copied, not translated.
static_assert(sizeof(gpu::ProbeAtlasConstants) == sizeof(GpuAtlasConstants));
static_assert(offsetof(gpu::ProbeAtlasConstants, params) == offsetof(GpuAtlasConstants, params) &&
              offsetof(gpu::ProbeAtlasConstants, counts) == offsetof(GpuAtlasConstants, counts) &&
              offsetof(gpu::ProbeAtlasConstants, global_sh) == offsetof(GpuAtlasConstants, global_sh));
static_assert(sizeof(gpu::ProbeVolume) == sizeof(GpuVolumeConstants));
static_assert(offsetof(gpu::ProbeVolume, fade_scale) == offsetof(GpuVolumeConstants, fade_scale) &&
              offsetof(gpu::ProbeVolume, grid_scale) == offsetof(GpuVolumeConstants, grid_scale) &&
              offsetof(gpu::ProbeVolume, atlas_origin) == offsetof(GpuVolumeConstants, atlas_origin) &&
              offsetof(gpu::ProbeVolume, info) == offsetof(GpuVolumeConstants, info) &&
              offsetof(gpu::ProbeVolume, override_sh) == offsetof(GpuVolumeConstants, override_sh) &&
              offsetof(gpu::ProbeVolume, reserved) == offsetof(GpuVolumeConstants, reserved));

Result<GpuProbeWorld> GpuProbeWorld::upload(const GpuVolumeAtlas& atlas) {
  GLint max_edge = 0;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max_edge);
  for (const std::uint32_t edge : atlas.size) {
    if (edge == 0 || edge > static_cast<std::uint32_t>(max_edge)) {
      return Error{"", "probe atlas",
                   "a texture edge of " + std::to_string(edge) + " texels is outside this driver's 3D texture limit of " +
                       std::to_string(max_edge),
                   ErrorKind::limit};
    }
  }
  GpuProbeWorld out;
  const bool half = atlas.format == GpuTexelFormat::rgba16f;
  out.texture_ = create_texture(GL_TEXTURE_3D);
  const GLuint tex = out.texture_.get();
  const auto w = static_cast<GLsizei>(atlas.size[0]), h = static_cast<GLsizei>(atlas.size[1]),
             d = static_cast<GLsizei>(atlas.size[2]);
  glTextureStorage3D(tex, 1, half ? GL_RGBA16F : GL_RGBA32F, w, h, d);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage3D(tex, 0, 0, 0, 0, w, h, d, GL_RGBA, half ? GL_HALF_FLOAT : GL_FLOAT, atlas.texels.data());
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTextureParameteri(tex, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(tex, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  for (const GLenum wrap : {GLenum{GL_TEXTURE_WRAP_S}, GLenum{GL_TEXTURE_WRAP_T}, GLenum{GL_TEXTURE_WRAP_R}}) {
    glTextureParameteri(tex, wrap, GL_CLAMP_TO_EDGE);
  }
  out.texture_bytes_ = atlas.texels.size();

  out.constants_ = create_buffer();
  glNamedBufferStorage(out.constants_.get(), sizeof(GpuAtlasConstants), &atlas.atlas, 0);

  // Storage buffers of size 0 cannot be bound: an empty world keeps one zero element.
  std::vector<GpuVolumeConstants> ordered;
  ordered.reserve(atlas.draw_order.size() + 1);
  for (const std::uint32_t v : atlas.draw_order) ordered.push_back(atlas.volumes[v]);
  out.volume_count_ = ordered.size();
  if (ordered.empty()) ordered.emplace_back();
  out.volumes_ = create_buffer();
  glNamedBufferStorage(out.volumes_.get(), static_cast<GLsizeiptr>(ordered.size() * sizeof(GpuVolumeConstants)),
                       ordered.data(), 0);
  return out;
}

void GpuProbeWorld::bind() const {
  glBindTextureUnit(PK_UNIT_PROBE_ATLAS, texture_.get());
  glBindSampler(PK_UNIT_PROBE_ATLAS, 0);
  glBindBufferBase(GL_UNIFORM_BUFFER, PK_BINDING_PROBE_ATLAS, constants_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, PK_STORAGE_PROBE_VOLUMES, volumes_.get());
}

}  // namespace probekit::render
