// GLSL twin of gpu_reference_sample (runtime world/gpu_pack.h), which is itself the CPU lookup
// (world/lookup.h) as a texture unit computes it: the probe world's SH at a world point, from
// the 3D atlas of every volume's probes. Needs blocks.h included first.
//
// Per volume: the box test, the smoothstep fade on each axis, trilinear filtering of the seven
// premultiplied texels (the filter's alpha is the validity V of the eight probes, dividing by it
// renormalises over the valid ones), the validity fade. In a volume with probe visibility, a
// cell where a plane hides a probe from the point reads its 8 probes itself and weighs each by
// its visibility (world/visibility.h). Over the volumes in draw order: layers of
// equal priority, each covering what lies beneath by min(1, sum of its weights), the global probe
// under everything, the constant overrides added by fade.
//
// A point walks a list of volumes (indices into the draw-ordered volumes, ascending): the ones
// whose boxes touch the bounds of what is being drawn (the scene pass builds one list per draw),
// or all of them. Volumes left out cannot reach the point, so the result is the same. The walk
// has two steps: box tests over the list find the volumes that contain the point (at most
// PK_MAX_VOLUMES_AT_A_POINT, the first in draw order; the CPU lookup has no such limit), then
// only those are sampled. On a SIMD rasteriser such as llvmpipe a loop runs as long as its
// slowest lane and masked-off lanes still fetch, so sampling inside the list loop would cost
// seven 3D fetches per list entry instead of per volume that matters.
#define PK_MAX_VOLUMES_AT_A_POINT 8

layout(binding = PK_UNIT_PROBE_ATLAS) uniform sampler3D pk_probe_atlas_texture;
layout(binding = PK_UNIT_PROBE_VISIBILITY) uniform usampler3D pk_probe_visibility_texture;
layout(std430, binding = PK_STORAGE_PROBE_VOLUMES) readonly buffer ProbeVolumes {
  ProbeVolume pk_probe_volumes[];
};
layout(std430, binding = PK_STORAGE_VOLUME_LIST) readonly buffer ProbeVolumeList {
  uint pk_probe_volume_list[];
};

// fade_curve of world/volume.h: smoothstep on [0, 1].
vec3 pk_fade_curve(vec3 t) {
  t = clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// occluder_visibility of world/visibility.h: the octahedral normal and the offset of a plane word,
// and the probe's weight for a point at box-local offset d from it.
float pk_occluder_visibility(uint word, vec3 d, float diagonal, float inv_band) {
  if (word == 0u) return 1.0;
  vec2 e = vec2(float(word & 1023u), float((word >> 10) & 1023u)) * (2.0 / 1023.0) - 1.0;
  vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
  float t = max(-n.z, 0.0);
  n.xy -= t * vec2(e.x < 0.0 ? -1.0 : 1.0, e.y < 0.0 ? -1.0 : 1.0);
  n = normalize(n);
  float offset = diagonal * ((float(word >> 20) - 1.0) * (2.0 / 4094.0) - 1.0);
  return clamp(1.0 + (dot(n, d) + offset) * inv_band, 0.0, 1.0);
}

// The CPU lookup's visibility rule for volume v at unit point u, grid point g (gpu_pack.cpp's
// hidden_corners_fetch): when a plane hides one of the cell's 8 probes, sh gets the 8 probes
// read with texelFetch, each weighted by trilinear weight times visibility, renormalised by
// that weight and multiplied by the validity V the trilinear weights alone give (sh[6].w = V),
// and true is returned; otherwise (no hidden corner, or nothing left visible) false.
bool pk_hidden_corners(uint v, vec3 u, vec3 g, out vec4 sh[7]) {
  for (int k = 0; k < 7; ++k) sh[k] = vec4(0.0);
  vec3 grid = pk_probe_volumes[v].grid_scale.xyz;
  vec3 cell = min(floor(g), max(2.0 * grid - 1.0, vec3(0.0)));
  vec3 f = g - cell;
  vec4 c = pk_probe_volumes[v].cell;
  vec4 s = pk_probe_volumes[v].slice;
  ivec3 first = ivec3(pk_probe_volumes[v].atlas_origin.xyz - 0.5) + ivec3(cell);
  int depth = int(probe_atlas.counts.y);
  float trilinear[8], visible[8];
  bool hidden = false;
  for (int corner = 0; corner < 8; ++corner) {
    vec3 bit = vec3(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
    vec3 d = (f - bit) * c.xyz + u * s.xyz;
    bvec3 positive = bvec3(s.x > 0.0 ? u.x >= 0.0 : bit.x == 0.0, s.y > 0.0 ? u.y >= 0.0 : bit.y == 0.0,
                           s.z > 0.0 ? u.z >= 0.0 : bit.z == 0.0);
    int octant = (positive.x ? 1 : 0) | (positive.y ? 2 : 0) | (positive.z ? 4 : 0);
    vec3 w3 = mix(1.0 - f, f, bit);
    trilinear[corner] = w3.x * w3.y * w3.z;
    uint word = texelFetch(pk_probe_visibility_texture, first + ivec3(bit) + ivec3(0, 0, octant * depth), 0).r;
    visible[corner] = pk_occluder_visibility(word, d, c.w, s.w);
    hidden = hidden || visible[corner] < 1.0;
  }
  if (!hidden) return false;
  float validity = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    ivec3 at = first + ivec3(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
    float w = trilinear[corner] * visible[corner];
    for (int k = 0; k < 7; ++k) sh[k] += w * texelFetch(pk_probe_atlas_texture, at + ivec3(0, 0, k * depth), 0);
    validity += trilinear[corner] * texelFetch(pk_probe_atlas_texture, at + ivec3(0, 0, 6 * depth), 0).w;
  }
  float weighted = sh[6].w;
  if (!(weighted > 0.0)) return false;
  for (int k = 0; k < 7; ++k) sh[k] *= validity / weighted;
  sh[6].w = validity;
  return true;
}

// Volume v at world point p: returns its weight (fade times the validity fade); `fade` is the
// box fade alone (the constant overrides use it), `sh` the renormalised coefficients.
float pk_sample_probe_volume(uint v, vec3 p, out float fade, out vec4 sh[7]) {
  fade = 0.0;
  for (int k = 0; k < 7; ++k) sh[k] = vec4(0.0);
  vec3 u = vec3(dot(pk_probe_volumes[v].world_to_unit[0].xyz, p) + pk_probe_volumes[v].world_to_unit[0].w,
                dot(pk_probe_volumes[v].world_to_unit[1].xyz, p) + pk_probe_volumes[v].world_to_unit[1].w,
                dot(pk_probe_volumes[v].world_to_unit[2].xyz, p) + pk_probe_volumes[v].world_to_unit[2].w);
  vec3 a = abs(u);
  if (!all(lessThan(a, vec3(1.0)))) return 0.0;  // outside, or NaN
  vec3 s = pk_fade_curve((1.0 - a) * pk_probe_volumes[v].fade_scale.xyz);
  fade = s.x * s.y * s.z;
  if (!(fade > 0.0)) return 0.0;
  vec3 grid = pk_probe_volumes[v].grid_scale.xyz;
  vec3 g = clamp((u + 1.0) * grid, vec3(0.0), 2.0 * grid);
  if ((pk_probe_volumes[v].info.z & 2) == 0 || !pk_hidden_corners(v, u, g, sh)) {
    vec3 coord = (pk_probe_volumes[v].atlas_origin.xyz + g) * probe_atlas.inv_size.xyz;
    for (int k = 0; k < 7; ++k) {
      sh[k] = textureLod(pk_probe_atlas_texture, coord + vec3(0.0, 0.0, float(k) * probe_atlas.inv_size.w), 0.0);
    }
  }
  float validity = sh[6].w;
  if (!(validity > 0.0)) return 0.0;
  float inv = 1.0 / validity;
  for (int k = 0; k < 7; ++k) sh[k] *= inv;
  return fade * min(1.0, validity * probe_atlas.params.x);
}

// The world's SH at p over the volumes pk_probe_volume_list[first .. first + count - 1], 27
// floats coefficient-major packed 4 to a vec4 (result[6].w = 0), of the atlas's content:
// irradiance SH unless it was packed as radiance.
void pk_probe_world_sh(vec3 p, uint first, uint count, out vec4 result[7]) {
  vec4 acc[7], layer[7], overrides[7];
  for (int k = 0; k < 7; ++k) {
    acc[k] = vec4(0.0);
    layer[k] = vec4(0.0);
    overrides[k] = vec4(0.0);
  }
  uint hits[PK_MAX_VOLUMES_AT_A_POINT];
  uint hit_count = 0u;
  for (uint i = 0u; i < count && hit_count < uint(PK_MAX_VOLUMES_AT_A_POINT); ++i) {
    uint v = pk_probe_volume_list[first + i];
    vec3 u = vec3(dot(pk_probe_volumes[v].world_to_unit[0].xyz, p) + pk_probe_volumes[v].world_to_unit[0].w,
                  dot(pk_probe_volumes[v].world_to_unit[1].xyz, p) + pk_probe_volumes[v].world_to_unit[1].w,
                  dot(pk_probe_volumes[v].world_to_unit[2].xyz, p) + pk_probe_volumes[v].world_to_unit[2].w);
    if (all(lessThan(abs(u), vec3(1.0)))) hits[hit_count++] = v;
  }
  float transmit = 1.0;
  float layer_sum = 0.0;
  int priority = 0;
  for (uint i = 0u; i <= hit_count; ++i) {
    // A layer ends at a change of priority and after the last volume.
    bool last = i == hit_count;
    uint v = last ? 0u : hits[i];
    if (i > 0u && (last || pk_probe_volumes[v].info.x != priority)) {
      if (layer_sum > 0.0) {
        float cover = min(1.0, layer_sum);
        float scale = transmit * cover / layer_sum;
        for (int k = 0; k < 7; ++k) acc[k] += scale * layer[k];
        transmit *= 1.0 - cover;
      }
      for (int k = 0; k < 7; ++k) layer[k] = vec4(0.0);
      layer_sum = 0.0;
    }
    if (last) break;
    priority = pk_probe_volumes[v].info.x;
    float fade;
    vec4 sh[7];
    float w = pk_sample_probe_volume(v, p, fade, sh);
    if ((pk_probe_volumes[v].info.z & 1) != 0 && fade > 0.0) {
      for (int k = 0; k < 7; ++k) overrides[k] += fade * pk_probe_volumes[v].override_sh[k];
    }
    if (w > 0.0) {
      for (int k = 0; k < 7; ++k) layer[k] += w * sh[k];
      layer_sum += w;
    }
  }
  for (int k = 0; k < 7; ++k) result[k] = acc[k] + transmit * probe_atlas.global_sh[k] + overrides[k];
  result[6].w = 0.0;
}
