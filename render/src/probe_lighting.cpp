// Upload of the probe atlas (world/gpu_pack.h) for probe_lookup.glsl.
#include "probekit/render/probe_lighting.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <epoxy/gl.h>

#include "blocks.h"
#include "bounds.h"
#include "probekit/runtime/world/visibility.h"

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
              offsetof(gpu::ProbeVolume, cell) == offsetof(GpuVolumeConstants, cell) &&
              offsetof(gpu::ProbeVolume, slice) == offsetof(GpuVolumeConstants, slice));

namespace {

// The world box of a volume from its world-to-unit map u = A p + b: the unit cube's corners
// mapped back, p = A^-1 (u - b).
Aabb unit_box_bounds(const GpuVolumeConstants& c) {
  const float* m = c.world_to_unit.data();
  const Vec3 r0{m[0], m[1], m[2]}, r1{m[4], m[5], m[6]}, r2{m[8], m[9], m[10]};
  const Vec3 b{m[3], m[7], m[11]};
  // Rows of A^-1 = the cross products of A's rows over the determinant, as columns.
  const Vec3 c0 = cross(r1, r2), c1 = cross(r2, r0), c2 = cross(r0, r1);
  const float det = dot(r0, c0);
  Aabb out{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 u = Vec3{(corner & 1) ? 1.0f : -1.0f, (corner & 2) ? 1.0f : -1.0f, (corner & 4) ? 1.0f : -1.0f} - b;
    const Vec3 p = (c0 * u.x + c1 * u.y + c2 * u.z) * (1.0f / det);
    out.min = {std::min(out.min.x, p.x), std::min(out.min.y, p.y), std::min(out.min.z, p.z)};
    out.max = {std::max(out.max.x, p.x), std::max(out.max.y, p.y), std::max(out.max.z, p.z)};
  }
  // Rounding in the inverse must not cut off the box's faces.
  const Vec3 pad = out.size() * 1e-4f + Vec3{1e-3f, 1e-3f, 1e-3f};
  return {out.min - pad, out.max + pad};
}

// The plane words as an R32UI texture read with texelFetch (one zero texel when no volume has
// any, so the sampler the shader declares is always complete).
GlObject upload_visibility(const GpuVolumeAtlas& atlas) {
  GlObject texture = create_texture(GL_TEXTURE_3D);
  const bool any = !atlas.visibility.empty();
  const std::uint32_t zero = 0;
  const std::uint32_t one = 1;
  const auto w = static_cast<GLsizei>(any ? atlas.size[0] : one);
  const auto h = static_cast<GLsizei>(any ? atlas.size[1] : one);
  const auto d = static_cast<GLsizei>(any ? atlas.slab_depth * kOctantsPerProbe : one);
  glTextureStorage3D(texture.get(), 1, GL_R32UI, w, h, d);
  glTextureSubImage3D(texture.get(), 0, 0, 0, 0, w, h, d, GL_RED_INTEGER, GL_UNSIGNED_INT,
                      any ? atlas.visibility.data() : &zero);
  glTextureParameteri(texture.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(texture.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return texture;
}

}  // namespace

Result<GpuProbeWorld> GpuProbeWorld::upload(const GpuVolumeAtlas& atlas) {
  GLint max_edge = 0;
  glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max_edge);
  // The visibility texture is 8 slabs deep to the atlas's 7.
  const std::uint32_t visibility_depth = atlas.visibility.empty() ? 1 : atlas.slab_depth * kOctantsPerProbe;
  for (const std::uint32_t edge : {atlas.size[0], atlas.size[1], atlas.size[2], visibility_depth}) {
    if (edge == 0 || edge > static_cast<std::uint32_t>(max_edge)) {
      return Error{"", "probe atlas",
                   "a texture edge of " + std::to_string(edge) +
                       " texels is outside this driver's 3D texture limit of " + std::to_string(max_edge),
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
  out.visibility_ = upload_visibility(atlas);
  out.texture_bytes_ += atlas.visibility.size() * sizeof(std::uint32_t);

  out.constants_ = create_buffer();
  glNamedBufferStorage(out.constants_.get(), sizeof(GpuAtlasConstants), &atlas.atlas, 0);

  // Storage buffers of size 0 cannot be bound: an empty world keeps one zero element.
  std::vector<GpuVolumeConstants> ordered;
  ordered.reserve(atlas.draw_order.size() + 1);
  for (const std::uint32_t v : atlas.draw_order) {
    ordered.push_back(atlas.volumes[v]);
    out.bounds_.push_back(unit_box_bounds(atlas.volumes[v]));
  }
  out.volume_count_ = ordered.size();
  std::vector<std::uint32_t> all(std::max<std::size_t>(ordered.size(), 1), 0);
  for (std::uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  out.all_volumes_ = create_buffer();
  glNamedBufferStorage(out.all_volumes_.get(), static_cast<GLsizeiptr>(all.size() * 4), all.data(), 0);
  if (ordered.empty()) ordered.emplace_back();
  out.volumes_ = create_buffer();
  glNamedBufferStorage(out.volumes_.get(), static_cast<GLsizeiptr>(ordered.size() * sizeof(GpuVolumeConstants)),
                       ordered.data(), 0);
  return out;
}

void GpuProbeWorld::bind() const {
  glBindTextureUnit(PK_UNIT_PROBE_ATLAS, texture_.get());
  glBindSampler(PK_UNIT_PROBE_ATLAS, 0);
  glBindTextureUnit(PK_UNIT_PROBE_VISIBILITY, visibility_.get());
  glBindSampler(PK_UNIT_PROBE_VISIBILITY, 0);
  glBindBufferBase(GL_UNIFORM_BUFFER, PK_BINDING_PROBE_ATLAS, constants_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, PK_STORAGE_PROBE_VOLUMES, volumes_.get());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, PK_STORAGE_VOLUME_LIST, all_volumes_.get());
}

void GpuProbeWorld::volumes_touching(const Aabb& box, std::vector<std::uint32_t>& out) const {
  for (std::uint32_t i = 0; i < bounds_.size(); ++i) {
    if (overlaps(bounds_[i], box)) out.push_back(i);
  }
}

}  // namespace probekit::render
