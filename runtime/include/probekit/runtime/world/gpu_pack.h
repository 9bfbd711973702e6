// GPU layout of a probe world: every volume's probes in one 3D texture atlas, plus the constants
// a shader needs to light a pixel from them, plus a CPU function that does exactly what the
// shader does (hardware trilinear filtering included) so the renderer can test its GLSL against it.
//
// Texture (docs/probe-world.md, "GPU layout", has the byte offsets and the GLSL):
//  - One 3D texture, RGBA16F (8 bytes a texel) or RGBA32F (16), size (W, H, 7 D). It holds 7
//    slabs of depth D along z; slab k holds texel k of every probe, so probe (i, j, l) of a volume
//    whose block starts at texel (ox, oy, oz) has its texel k at (ox + i, oy + j, oz + l + k D).
//  - A probe's 27 coefficients, coefficient-major (f[3 i + c] = coefficient i of colour c, the
//    order a shader reads RGB triples in), go 4 to a texel: texel k = f[4k .. 4k+3] for k < 6,
//    texel 6 = (f[24], f[25], f[26], validity). Values are premultiplied by validity (an invalid
//    probe is 28 zeros), so hardware trilinear filtering yields sum_valid t_i L_i and, in texel
//    6's alpha, V = sum_valid t_i: dividing by V is the renormalisation of world/lookup.h, and
//    V also drives the fade-out where a cell goes invalid. Content is irradiance SH
//    (convolve_cosine folded in: E(n) = sum_i c_i Y_i(n)) unless radiance is asked for.
//  - Blocks are separated by one zero texel on every side, so filtering never reads a neighbour.
//  - Texel data is x fastest, then y, then z; channels R, G, B, A; little-endian halves/floats.
//  - Volumes with probe visibility (world/visibility.h) put their plane words in a second 3D
//    texture, R32UI, (W, H, 8 D): word o of probe (i, j, l) at (ox + i, oy + j, oz + l + o D).
//    The shader then tests the 8 corners of the point's cell; where a plane hides one it reads
//    the 8 probes with texelFetch and weighs each by its visibility (the CPU lookup's rule),
//    elsewhere one filtered fetch per texel as before.
// Constants: GpuAtlasConstants once, GpuVolumeConstants per volume (std140, 256 bytes). The
// shader loops over the volumes in `draw_order` (priority descending, then index) and combines
// them with the layering rule of world/lookup.h; the constant overrides (directional and
// ambient) ride in the volume constants. Area-light overrides and environment maps are not part
// of the GPU path (a renderer draws area lights as lights and picks reflections per object).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/sh/types.h"
#include "probekit/runtime/world/probe_world.h"

namespace probekit {

inline constexpr int kGpuTexelsPerProbe = 7;

enum class GpuTexelFormat : std::uint32_t { rgba16f = 0, rgba32f = 1 };
enum class GpuShContent : std::uint32_t { irradiance = 0, radiance = 1 };

struct GpuPackSettings {
  GpuTexelFormat format = GpuTexelFormat::rgba16f;
  GpuShContent content = GpuShContent::irradiance;
  // The largest 3D texture edge the target supports (GL_MAX_3D_TEXTURE_SIZE is at least 2048).
  std::uint32_t max_texture_size = 2048;
};

// Per-volume constants, std140 (a uniform or storage buffer array element). Offsets in bytes.
struct GpuVolumeConstants {
  std::array<float, 12> world_to_unit{};  //   0: rows of a 3x4 matrix, u = M [p, 1]; inside when |u| < 1
  std::array<float, 4> fade_scale{};      //  48: xyz = half extent / fade distance, w = 0
  std::array<float, 4> grid_scale{};      //  64: xyz = (n - 1) / 2, w = 0
  std::array<float, 4> atlas_origin{};    //  80: xyz = texel coordinate of probe (0,0,0)'s centre (block + 0.5), w = 0
  std::array<std::int32_t, 4> info{};     //  96: x = priority, y = environment map (-1 none), z = flags, w = 0
  std::array<float, 28>
      override_sh{};  // 112: constant override SH, 7 vec4, same packing as the texels (w of the last = 0)
  // Probe visibility (world/visibility.h; zero without it): the box-local offset in metres from
  // corner c of a cell to a point at fractional position f is (f - bit(c)) * cell.xyz + u * slice.xyz.
  std::array<float, 4> cell{};   // 224: xyz = probe spacing (0 on an axis of one slice), w = cell diagonal D
  std::array<float, 4> slice{};  // 240: xyz = half extent on an axis of one slice (else 0), w = 1 / (kVisibilityBand D)
};
inline constexpr std::int32_t kGpuVolumeHasOverride = 1;    // info.z flag: override_sh is not zero
inline constexpr std::int32_t kGpuVolumeHasVisibility = 2;  // info.z flag: its planes are in the visibility texture

// Atlas-wide constants, std140.
struct GpuAtlasConstants {
  std::array<float, 4> inv_size{};  //   0: xyz = 1 / texture size (W, H, 7 D), w = slab step D / (7 D) in texture z
  std::array<float, 4> params{};    //  16: x = 1 / validity_fade, yzw = 0
  std::array<std::uint32_t, 4> counts{};  //  32: x = volume count, y = slab depth D, z = content (GpuShContent), w = 0
  std::array<float, 28> global_sh{};      //  48: the global probe, 7 vec4, same packing
};

static_assert(sizeof(GpuVolumeConstants) == 256, "std140 volume constants are 256 bytes");
static_assert(offsetof(GpuVolumeConstants, fade_scale) == 48 && offsetof(GpuVolumeConstants, grid_scale) == 64 &&
                  offsetof(GpuVolumeConstants, atlas_origin) == 80 && offsetof(GpuVolumeConstants, info) == 96 &&
                  offsetof(GpuVolumeConstants, override_sh) == 112 && offsetof(GpuVolumeConstants, cell) == 224 &&
                  offsetof(GpuVolumeConstants, slice) == 240,
              "GpuVolumeConstants offsets are part of the documented layout");
static_assert(sizeof(GpuAtlasConstants) == 160 && offsetof(GpuAtlasConstants, params) == 16 &&
                  offsetof(GpuAtlasConstants, counts) == 32 && offsetof(GpuAtlasConstants, global_sh) == 48,
              "GpuAtlasConstants offsets are part of the documented layout");

struct GpuVolumeAtlas {
  GpuTexelFormat format = GpuTexelFormat::rgba16f;
  GpuShContent content = GpuShContent::irradiance;
  std::array<std::uint32_t, 3> size{};  // texture size in texels: W, H, 7 D
  std::uint32_t slab_depth = 0;         // D
  std::vector<std::uint8_t> texels;     // W * H * 7D texels of 8 or 16 bytes, x fastest
  // Probe visibility, when a volume has it (else empty): one R32UI 3D texture of size (W, H, 8 D)
  // in the same block layout, slab o holding octant o's plane word of every probe (0 elsewhere).
  std::vector<std::uint32_t> visibility;
  GpuAtlasConstants atlas;
  std::vector<GpuVolumeConstants> volumes;           // one per world volume, in world order
  std::vector<std::array<std::uint32_t, 3>> blocks;  // each volume's block origin (texels, slab 0)
  std::vector<std::uint32_t> draw_order;             // volume indices: priority descending, then index

  std::size_t bytes_per_texel() const { return format == GpuTexelFormat::rgba16f ? 8 : 16; }
  // Channel c (0..3) of texel (x, y, z) as float (decoding halves). Coordinates must be in range.
  float texel(std::uint32_t x, std::uint32_t y, std::uint32_t z, int c) const;
};

// Packs every volume of a valid world. Fails (naming the limit) when the atlas does not fit in
// max_texture_size per edge. Deterministic. The texel count is at most about
// sum over volumes of (n_x + 1)(n_y + 1)(n_z + 1) * 7, plus shelf-packing slack.
Result<GpuVolumeAtlas> pack_volumes_for_gpu(const ProbeWorld& world, const GpuPackSettings& settings = {});

// How the reference models the texture unit.
struct GpuFilterModel {
  // Bits of sub-texel precision in the filter weights: 0 = exact float weights; 8 models the
  // 8-bit fractions that most desktop GPUs use (weights are round(f * 256) / 256).
  int weight_bits = 0;
};

// One volume as the shader sees it at world point p.
struct GpuVolumeSample {
  float fade = 0.0f;           // f
  float validity = 0.0f;       // V, from texel 6's alpha
  float weight = 0.0f;         // f * min(1, V / validity_fade)
  std::array<float, 27> sh{};  // coefficient-major (f[3 i + c]), renormalised by V (0 where V = 0)
};

// The shader's per-volume math, step for step, in float, with the texture unit modelled as
// GL_LINEAR filtering with clamp-to-edge on texel centres.
GpuVolumeSample gpu_reference_sample_volume(const GpuVolumeAtlas& atlas, std::uint32_t volume, const Vec3& p,
                                            const GpuFilterModel& filter = {});

// The shader's whole lookup at p: volumes in draw_order layered as in world/lookup.h, constant
// overrides added by fade, the global probe beneath. Returns the 27 coefficients
// coefficient-major, of the atlas's content (irradiance SH unless packed as radiance).
std::array<float, 27> gpu_reference_sample(const GpuVolumeAtlas& atlas, const Vec3& p,
                                           const GpuFilterModel& filter = {});

// The coefficient-major packing used by the texels and constants (f[3 i + c] = sh.at(c, i)).
template <ShMeaning M>
constexpr std::array<float, 27> gpu_coefficients(const ShRgb<M>& sh) {
  std::array<float, 27> f{};
  for (int i = 0; i < kShCoeffCount; ++i) {
    for (int c = 0; c < 3; ++c) f[static_cast<std::size_t>(3 * i + c)] = sh.at(c, i);
  }
  return f;
}

}  // namespace probekit
