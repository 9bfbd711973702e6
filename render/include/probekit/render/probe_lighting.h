// The probe world on the GPU: the atlas of world/gpu_pack.h uploaded as a 3D texture, its
// constants as a uniform block and its volumes as a storage buffer, for shaders that include
// probe_lookup.glsl (per-pixel probe lighting; the GLSL twin of gpu_reference_sample).
//
// The texture is RGBA16F or RGBA32F as packed, one mip level, GL_LINEAR with clamp-to-edge on
// every axis (what gpu_reference_sample models). Volumes are uploaded in the atlas's draw order.
//
// Volume lists: the shader walks a list of volume indices (probe_lookup.glsl). bind() binds the
// list of all volumes; a renderer binds its own lists per draw, built with volumes_touching(),
// so that a pixel tests only the few volumes near what is drawn.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "probekit/render/gl_object.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/world/gpu_pack.h"

namespace probekit::render {

class GpuProbeWorld {
 public:
  // Needs a current context. Errors: limit when an atlas edge exceeds GL_MAX_3D_TEXTURE_SIZE.
  static Result<GpuProbeWorld> upload(const GpuVolumeAtlas& atlas);

  // Binds the texture (PK_UNIT_PROBE_ATLAS), the constants (PK_BINDING_PROBE_ATLAS) and the
  // volumes (PK_STORAGE_PROBE_VOLUMES).
  void bind() const;

  std::size_t volume_count() const { return volume_count_; }
  // Appends to `out` the indices (draw order, ascending) of the volumes whose boxes touch `box`.
  void volumes_touching(const Aabb& box, std::vector<std::uint32_t>& out) const;
  // The world-space bounds of each volume's box, in draw order.
  const std::vector<Aabb>& volume_bounds() const { return bounds_; }
  std::size_t texture_bytes() const { return texture_bytes_; }

 private:
  GlObject texture_, visibility_, constants_, volumes_, all_volumes_;
  std::vector<Aabb> bounds_;
  std::size_t volume_count_ = 0;
  std::size_t texture_bytes_ = 0;
};

}  // namespace probekit::render
