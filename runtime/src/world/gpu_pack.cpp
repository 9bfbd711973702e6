// Packing volumes into a 3D texture atlas (shelf packing in layers) and the CPU reference of the
// shader lookup, GL_LINEAR filtering included (OpenGL 4.5 core profile, section 8.14.2).
#include "probekit/runtime/world/gpu_pack.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>
#include <string>

#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/half.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/world/overrides.h"
#include "probekit/runtime/world/visibility.h"

namespace probekit {

namespace {

std::array<float, 27> content_coefficients(const RadianceSh& sh, GpuShContent content) {
  return content == GpuShContent::irradiance ? gpu_coefficients(convolve_cosine(sh)) : gpu_coefficients(sh);
}

// 27 coefficients and a validity into 7 vec4s.
std::array<float, 28> pack_texels(const std::array<float, 27>& f, float validity) {
  std::array<float, 28> t{};
  std::copy(f.begin(), f.end(), t.begin());
  t[27] = validity;
  return t;
}

void store(std::uint8_t* dst, float v, GpuTexelFormat format) {
  if (format == GpuTexelFormat::rgba16f) {
    const std::uint16_t h = float_to_half(v);
    dst[0] = static_cast<std::uint8_t>(h & 0xffu);
    dst[1] = static_cast<std::uint8_t>(h >> 8);
  } else {
    const auto u = std::bit_cast<std::uint32_t>(v);
    for (std::size_t k = 0; k < 4; ++k) dst[k] = static_cast<std::uint8_t>((u >> (8 * k)) & 0xffu);
  }
}

struct Placement {
  std::uint32_t volume;
  std::array<std::uint32_t, 3> origin;
};

// Each volume's block: density + 1 texels per axis (a zero gap on the high side).
struct BlockExtents {
  std::vector<std::array<std::uint32_t, 3>> extent;
  std::uint64_t area = 0;  // sum of the blocks' x * y
  std::uint32_t widest = 0;
};

Result<BlockExtents> block_extents(const ProbeWorld& world, std::uint32_t max_edge) {
  BlockExtents b;
  b.extent.resize(world.volumes.size());
  for (std::size_t v = 0; v < world.volumes.size(); ++v) {
    const ProbeGridDims& d = world.volumes[v].density;
    std::array<std::uint32_t, 3>& e = b.extent[v];
    e = {d.x + 1, d.y + 1, d.z + 1};
    for (int a = 0; a < 3; ++a) {
      if (e[static_cast<std::size_t>(a)] + 1 > max_edge) {
        return Error{"", "volumes[" + std::to_string(v) + "]",
                     "density does not fit in a " + std::to_string(max_edge) + "-texel texture", ErrorKind::limit};
      }
    }
    b.area += std::uint64_t{e[0]} * e[1];
    b.widest = std::max(b.widest, e[0]);
  }
  return b;
}

// Where shelf packing put each block, and the extent it used.
struct ShelfLayout {
  std::vector<Placement> placed;
  std::uint32_t used_w = 1, used_h = 1;
  std::uint32_t depth = 1;  // of one slab
};

// Shelves in rows of at most `width`, rows in layers of at most max_edge; the atlas starts with
// a gap. Tallest-first order keeps rows and layers tight; ties by index keep it deterministic.
ShelfLayout pack_shelves(const BlockExtents& blocks, std::uint32_t max_edge) {
  const auto& extent = blocks.extent;
  std::vector<std::uint32_t> order(extent.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    if (extent[a][2] != extent[b][2]) return extent[a][2] > extent[b][2];
    if (extent[a][1] != extent[b][1]) return extent[a][1] > extent[b][1];
    return extent[a][0] > extent[b][0];
  });
  const auto width = static_cast<std::uint32_t>(std::min<std::uint64_t>(
      max_edge,
      std::max<std::uint64_t>(blocks.widest + 1,
                              static_cast<std::uint64_t>(std::ceil(std::sqrt(static_cast<double>(blocks.area)))) + 1)));
  ShelfLayout l;
  std::uint32_t x = 1, y = 1, z = 1, row_h = 0, layer_d = 0;
  for (const std::uint32_t v : order) {
    const auto& e = extent[v];
    if (x + e[0] > width) {
      x = 1;
      y += row_h;
      row_h = 0;
    }
    if (y + e[1] > max_edge) {
      z += layer_d;
      x = 1;
      y = 1;
      row_h = 0;
      layer_d = 0;
    }
    l.placed.push_back({v, {x, y, z}});
    x += e[0];
    row_h = std::max(row_h, e[1]);
    layer_d = std::max(layer_d, e[2]);
    l.used_w = std::max(l.used_w, x);
    l.used_h = std::max(l.used_h, y + e[1]);
  }
  l.depth = extent.empty() ? 1 : z + layer_d;
  return l;
}

// One volume's probes into its block: probe texel s lies in slab s.
void write_block(GpuVolumeAtlas& atlas, const ProbeVolume& vol, const Placement& pl, GpuShContent content) {
  const std::size_t bpt = atlas.bytes_per_texel(), channel = bpt / 4;
  const std::uint32_t depth = atlas.slab_depth;
  for (std::uint32_t k = 0; k < vol.density.z; ++k) {
    for (std::uint32_t j = 0; j < vol.density.y; ++j) {
      for (std::uint32_t i = 0; i < vol.density.x; ++i) {
        const std::size_t p = vol.probe_index(i, j, k);
        const float valid = vol.validity[p] != 0 ? 1.0f : 0.0f;
        std::array<float, 27> f = content_coefficients(vol.probes[p], content);
        for (float& c : f) c *= valid;  // premultiplied: an invalid probe is all zeros
        const std::array<float, 28> t = pack_texels(f, valid);
        for (std::uint32_t s = 0; s < kGpuTexelsPerProbe; ++s) {
          const std::size_t tx = pl.origin[0] + i, ty = pl.origin[1] + j, tz = pl.origin[2] + k + s * depth;
          std::uint8_t* dst = atlas.texels.data() + ((tz * atlas.size[1] + ty) * atlas.size[0] + tx) * bpt;
          for (std::size_t c = 0; c < 4; ++c) store(dst + c * channel, t[4 * s + c], atlas.format);
        }
      }
    }
  }
}

// One volume's plane words into the visibility texture: word o in slab o.
void write_visibility_block(GpuVolumeAtlas& atlas, const ProbeVolume& vol, const Placement& pl) {
  const std::uint32_t depth = atlas.slab_depth;
  for (std::uint32_t k = 0; k < vol.density.z; ++k) {
    for (std::uint32_t j = 0; j < vol.density.y; ++j) {
      for (std::uint32_t i = 0; i < vol.density.x; ++i) {
        const std::size_t p = vol.probe_index(i, j, k);
        for (std::uint32_t o = 0; o < kOctantsPerProbe; ++o) {
          const std::size_t tx = pl.origin[0] + i, ty = pl.origin[1] + j, tz = pl.origin[2] + k + o * depth;
          atlas.visibility[(tz * atlas.size[1] + ty) * atlas.size[0] + tx] = vol.visibility[p * kOctantsPerProbe + o];
        }
      }
    }
  }
}

// The shader's constants of one volume whose block starts at `block`.
GpuVolumeConstants volume_constants(const ProbeVolume& vol, const std::array<std::uint32_t, 3>& block,
                                    GpuShContent content) {
  GpuVolumeConstants c;
  const Mat3 r = to_mat3(normalize(vol.box.rotation));
  for (int a = 0; a < 3; ++a) {
    const auto au = static_cast<std::size_t>(a);
    const Vec3 axis = r.column(a) * (1.0f / vol.box.half_extents[a]);
    c.world_to_unit[4 * au + 0] = axis.x;
    c.world_to_unit[4 * au + 1] = axis.y;
    c.world_to_unit[4 * au + 2] = axis.z;
    c.world_to_unit[4 * au + 3] = -dot(axis, vol.box.centre);
    c.fade_scale[au] = vol.box.half_extents[a] / vol.fade_distance[a];
    c.grid_scale[au] = 0.5f * static_cast<float>(vol.density[a] - 1);
    c.atlas_origin[au] = static_cast<float>(block[au]) + 0.5f;
  }
  c.info = {vol.priority, vol.environment_map, 0, 0};
  if (!vol.visibility.empty()) {
    c.info[2] |= kGpuVolumeHasVisibility;
    const Vec3 spacing = probe_spacing(vol);
    const float diagonal = length(spacing);
    for (std::size_t a = 0; a < 3; ++a) {
      const bool single = vol.density[static_cast<int>(a)] == 1;
      c.cell[a] = single ? 0.0f : spacing[static_cast<int>(a)];
      c.slice[a] = single ? vol.box.half_extents[static_cast<int>(a)] : 0.0f;
    }
    c.cell[3] = diagonal;
    c.slice[3] = 1.0f / (kVisibilityBand * diagonal);
  }
  const RadianceSh constant = constant_override_sh(vol.overrides);
  if (!(vol.overrides.directional.empty() && vol.overrides.ambient.empty())) {
    c.info[2] |= kGpuVolumeHasOverride;
    const std::array<float, 28> t = pack_texels(content_coefficients(constant, content), 0.0f);
    std::copy(t.begin(), t.end(), c.override_sh.begin());
  }
  return c;
}

// The atlas-wide constants and the draw order (highest priority first, ties by index).
void finish_atlas(GpuVolumeAtlas& atlas, const ProbeWorld& world, GpuShContent content) {
  const std::size_t n = world.volumes.size();
  atlas.draw_order.resize(n);
  std::iota(atlas.draw_order.begin(), atlas.draw_order.end(), 0u);
  std::stable_sort(atlas.draw_order.begin(), atlas.draw_order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return world.volumes[a].priority > world.volumes[b].priority;
  });
  GpuAtlasConstants& g = atlas.atlas;
  g.inv_size = {1.0f / static_cast<float>(atlas.size[0]), 1.0f / static_cast<float>(atlas.size[1]),
                1.0f / static_cast<float>(atlas.size[2]), 1.0f / static_cast<float>(kGpuTexelsPerProbe)};
  g.params = {1.0f / world.settings.validity_fade, 0, 0, 0};
  g.counts = {static_cast<std::uint32_t>(n), atlas.slab_depth, static_cast<std::uint32_t>(content), 0};
  const std::array<float, 28> gs = pack_texels(content_coefficients(world.global_probe, content), 0.0f);
  std::copy(gs.begin(), gs.end(), g.global_sh.begin());
}

}  // namespace

float GpuVolumeAtlas::texel(std::uint32_t x, std::uint32_t y, std::uint32_t z, int c) const {
  PROBEKIT_ASSERT(x < size[0] && y < size[1] && z < size[2] && c >= 0 && c < 4, "texel outside the atlas");
  const std::size_t index = (static_cast<std::size_t>(z) * size[1] + y) * size[0] + x;
  const std::size_t channel_bytes = bytes_per_texel() / 4;
  const std::uint8_t* p = texels.data() + index * bytes_per_texel() + static_cast<std::size_t>(c) * channel_bytes;
  if (format == GpuTexelFormat::rgba16f) return half_to_float(static_cast<std::uint16_t>(p[0] | (p[1] << 8)));
  const std::uint32_t u = static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                          (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
  return std::bit_cast<float>(u);
}

Result<GpuVolumeAtlas> pack_volumes_for_gpu(const ProbeWorld& world, const GpuPackSettings& settings) {
  if (Status st = validate_world(world); !st) return st.error();
  const std::uint32_t max_edge = settings.max_texture_size;
  const std::size_t n = world.volumes.size();
  Result<BlockExtents> blocks = block_extents(world, max_edge);
  if (!blocks) return blocks.error();
  const ShelfLayout layout = pack_shelves(*blocks, max_edge);
  const std::uint32_t depth = layout.depth;
  const bool any_visibility = std::any_of(world.volumes.begin(), world.volumes.end(),
                                          [](const ProbeVolume& v) { return !v.visibility.empty(); });
  // The visibility texture has 8 slabs to the atlas's 7: it sets the depth when there is one.
  const std::uint64_t slabs = any_visibility ? kOctantsPerProbe : kGpuTexelsPerProbe;
  if (std::uint64_t{depth} * slabs > max_edge) {
    return Error{"", "atlas",
                 "the volumes need " + std::to_string(std::uint64_t{depth} * slabs) + " texels of depth (" +
                     std::to_string(slabs) + " slabs of " + std::to_string(depth) + "), more than " +
                     std::to_string(max_edge),
                 ErrorKind::limit};
  }
  GpuVolumeAtlas atlas;
  atlas.format = settings.format;
  atlas.content = settings.content;
  atlas.size = {layout.used_w, layout.used_h, depth * kGpuTexelsPerProbe};
  atlas.slab_depth = depth;
  const std::size_t texel_count = static_cast<std::size_t>(atlas.size[0]) * atlas.size[1] * atlas.size[2];
  atlas.texels.assign(texel_count * atlas.bytes_per_texel(), 0);
  if (any_visibility) atlas.visibility.assign(texel_count / kGpuTexelsPerProbe * kOctantsPerProbe, 0u);
  atlas.blocks.assign(n, {0, 0, 0});
  atlas.volumes.assign(n, GpuVolumeConstants{});
  for (const Placement& pl : layout.placed) {
    atlas.blocks[pl.volume] = pl.origin;
    write_block(atlas, world.volumes[pl.volume], pl, settings.content);
    if (!world.volumes[pl.volume].visibility.empty()) write_visibility_block(atlas, world.volumes[pl.volume], pl);
  }
  for (std::size_t v = 0; v < n; ++v)
    atlas.volumes[v] = volume_constants(world.volumes[v], atlas.blocks[v], settings.content);
  finish_atlas(atlas, world, settings.content);
  return atlas;
}

namespace {

// occluder_visibility (world/visibility.h) as the shader computes it, from the constants' D and
// 1 / (band D).
float gpu_occluder_visibility(std::uint32_t word, const Vec3& d, float diagonal, float inv_band) {
  if (word == kClearOctant) return 1.0f;
  const OccluderPlane plane = decode_occluder_plane(word, diagonal);
  return std::clamp(1.0f + (dot(plane.normal, d) + plane.offset) * inv_band, 0.0f, 1.0f);
}

// texture(sampler3D, coord) with GL_LINEAR and GL_CLAMP_TO_EDGE, all four channels.
std::array<float, 4> filter_linear(const GpuVolumeAtlas& atlas, const std::array<float, 3>& coord,
                                   const GpuFilterModel& model) {
  std::array<std::uint32_t, 3> i0{}, i1{};
  std::array<float, 3> frac{};
  for (std::size_t a = 0; a < 3; ++a) {
    const float size = static_cast<float>(atlas.size[a]);
    const float u = coord[a] * size - 0.5f;  // texel space, texel centres at integers
    const float fl = std::floor(u);
    float f = u - fl;
    if (model.weight_bits > 0) {
      const float steps = std::ldexp(1.0f, model.weight_bits);
      f = std::round(f * steps) / steps;
    }
    const auto clampi = [&](float t) { return static_cast<std::uint32_t>(std::clamp(t, 0.0f, size - 1.0f)); };
    i0[a] = clampi(fl);
    i1[a] = clampi(fl + 1.0f);
    frac[a] = f;
  }
  std::array<float, 4> out{};
  for (int corner = 0; corner < 8; ++corner) {
    const std::uint32_t x = (corner & 1) ? i1[0] : i0[0];
    const std::uint32_t y = (corner & 2) ? i1[1] : i0[1];
    const std::uint32_t z = (corner & 4) ? i1[2] : i0[2];
    const float w = ((corner & 1) ? frac[0] : 1 - frac[0]) * ((corner & 2) ? frac[1] : 1 - frac[1]) *
                    ((corner & 4) ? frac[2] : 1 - frac[2]);
    if (w == 0.0f) continue;
    for (int c = 0; c < 4; ++c) out[static_cast<std::size_t>(c)] += w * atlas.texel(x, y, z, c);
  }
  return out;
}

// The shader's probe-visibility branch (probe_lookup.glsl, pk_hidden_corners): for a volume with
// planes, the 8 corners' visibility of the point; when one of them is below 1, t gets the 8
// probes' texels (texelFetch) weighted by trilinear weight times visibility, with t[27] the
// validity the trilinear weights alone give, and t[0..26] divided by the weighted validity
// already folded into a renormalisation by t[27] (so the caller's division by t[27] gives the
// visibility-weighted mean). Returns false (t untouched) where no plane hides a corner, or
// where the hidden corners leave no weight: the filtered fetch then applies.
bool hidden_corners_fetch(const GpuVolumeAtlas& atlas, const GpuVolumeConstants& c, const std::array<float, 3>& u,
                          std::array<float, 28>& t) {
  if ((c.info[2] & kGpuVolumeHasVisibility) == 0) return false;
  std::array<float, 3> f{};
  std::array<std::uint32_t, 3> cell{};
  for (std::size_t a = 0; a < 3; ++a) {
    const float g = std::clamp((u[a] + 1.0f) * c.grid_scale[a], 0.0f, 2.0f * c.grid_scale[a]);
    const float top = std::max(2.0f * c.grid_scale[a] - 1.0f, 0.0f);
    const float i = std::min(std::floor(g), top);
    cell[a] = static_cast<std::uint32_t>(i);
    f[a] = g - i;
  }
  const std::uint32_t depth = atlas.slab_depth;
  std::array<float, 8> trilinear{}, visible{};
  std::array<std::array<std::uint32_t, 3>, 8> texel{};
  bool hidden = false;
  for (std::uint32_t corner = 0; corner < 8; ++corner) {
    Vec3 d;
    int octant = 0;
    float w = 1.0f;
    for (std::size_t a = 0; a < 3; ++a) {
      const std::uint32_t bit = (corner >> a) & 1u;
      d[static_cast<int>(a)] = (f[a] - static_cast<float>(bit)) * c.cell[a] + u[a] * c.slice[a];
      const bool positive = c.slice[a] > 0.0f ? u[a] >= 0.0f : bit == 0;
      octant |= positive ? 1 << a : 0;
      w *= bit ? f[a] : 1.0f - f[a];
      texel[corner][a] = static_cast<std::uint32_t>(c.atlas_origin[a] - 0.5f) + cell[a] + bit;
    }
    const std::uint32_t z = texel[corner][2] + static_cast<std::uint32_t>(octant) * depth;
    const std::uint32_t word =
        atlas.visibility[(std::size_t{z} * atlas.size[1] + texel[corner][1]) * atlas.size[0] + texel[corner][0]];
    trilinear[corner] = w;
    visible[corner] = gpu_occluder_visibility(word, d, c.cell[3], c.slice[3]);
    hidden = hidden || visible[corner] < 1.0f;
  }
  if (!hidden) return false;
  std::array<float, 28> sum{};
  float weighted_validity = 0.0f, validity = 0.0f;
  for (std::size_t corner = 0; corner < 8; ++corner) {
    const float w = trilinear[corner] * visible[corner];
    for (std::uint32_t k = 0; k < kGpuTexelsPerProbe; ++k) {
      const std::uint32_t z = texel[corner][2] + k * depth;
      for (int ch = 0; ch < 4; ++ch) {
        sum[4 * k + static_cast<std::size_t>(ch)] += w * atlas.texel(texel[corner][0], texel[corner][1], z, ch);
      }
    }
    validity += trilinear[corner] * atlas.texel(texel[corner][0], texel[corner][1], texel[corner][2] + 6 * depth, 3);
  }
  weighted_validity = sum[27];
  if (!(weighted_validity > 0.0f)) return false;
  const float scale = validity / weighted_validity;
  for (std::size_t k = 0; k < 27; ++k) t[k] = sum[k] * scale;
  t[27] = validity;
  return true;
}

}  // namespace

GpuVolumeSample gpu_reference_sample_volume(const GpuVolumeAtlas& atlas, std::uint32_t volume, const Vec3& p,
                                            const GpuFilterModel& filter) {
  const GpuVolumeConstants& c = atlas.volumes[volume];
  GpuVolumeSample out;
  std::array<float, 3> u{};
  for (std::size_t a = 0; a < 3; ++a) {
    const float* row = &c.world_to_unit[4 * a];
    u[a] = row[0] * p.x + row[1] * p.y + row[2] * p.z + row[3];
  }
  float fade = 1.0f;
  for (std::size_t a = 0; a < 3; ++a) {
    const float ua = std::fabs(u[a]);
    if (!(ua < 1.0f)) return out;
    fade *= fade_curve((1.0f - ua) * c.fade_scale[a]);
  }
  out.fade = fade;
  if (!(fade > 0.0f)) return out;
  std::array<float, 3> coord{};
  for (std::size_t a = 0; a < 3; ++a) {
    const float g = std::clamp((u[a] + 1.0f) * c.grid_scale[a], 0.0f, 2.0f * c.grid_scale[a]);
    coord[a] = (c.atlas_origin[a] + g) * atlas.atlas.inv_size[a];
  }
  std::array<float, 28> t{};
  if (!hidden_corners_fetch(atlas, c, u, t)) {
    for (std::size_t k = 0; k < kGpuTexelsPerProbe; ++k) {
      const std::array<float, 3> ck = {coord[0], coord[1], coord[2] + static_cast<float>(k) * atlas.atlas.inv_size[3]};
      const std::array<float, 4> texel = filter_linear(atlas, ck, filter);
      for (std::size_t ch = 0; ch < 4; ++ch) t[4 * k + ch] = texel[ch];
    }
  }
  out.validity = t[27];
  if (!(out.validity > 0.0f)) return out;
  out.weight = fade * std::min(1.0f, out.validity * atlas.atlas.params[0]);
  const float inv = 1.0f / out.validity;
  for (std::size_t k = 0; k < 27; ++k) out.sh[k] = t[k] * inv;
  return out;
}

std::array<float, 27> gpu_reference_sample(const GpuVolumeAtlas& atlas, const Vec3& p, const GpuFilterModel& filter) {
  std::array<float, 27> acc{}, layer{}, overrides{};
  float transmit = 1.0f, layer_sum = 0.0f;
  bool open = false;
  std::int32_t priority = 0;
  auto flush = [&]() {
    if (layer_sum > 0.0f) {
      const float cover = std::min(1.0f, layer_sum);
      const float scale = transmit * cover / layer_sum;
      for (std::size_t k = 0; k < 27; ++k) acc[k] += scale * layer[k];
      transmit *= 1.0f - cover;
    }
    layer.fill(0.0f);
    layer_sum = 0.0f;
  };
  for (const std::uint32_t v : atlas.draw_order) {
    const GpuVolumeConstants& c = atlas.volumes[v];
    if (open && c.info[0] != priority) flush();
    open = true;
    priority = c.info[0];
    const GpuVolumeSample s = gpu_reference_sample_volume(atlas, v, p, filter);
    if ((c.info[2] & kGpuVolumeHasOverride) != 0 && s.fade > 0.0f) {
      for (std::size_t k = 0; k < 27; ++k) overrides[k] += s.fade * c.override_sh[k];
    }
    if (s.weight > 0.0f) {
      for (std::size_t k = 0; k < 27; ++k) layer[k] += s.weight * s.sh[k];
      layer_sum += s.weight;
    }
  }
  flush();
  for (std::size_t k = 0; k < 27; ++k) acc[k] += transmit * atlas.atlas.global_sh[k] + overrides[k];
  return acc;
}

}  // namespace probekit
