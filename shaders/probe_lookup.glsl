// GLSL twin of gpu_reference_sample (runtime world/gpu_pack.h), which is itself the CPU lookup
// (world/lookup.h) as a texture unit computes it: the probe world's SH at a world point, from
// the 3D atlas of every volume's probes. Needs blocks.h included first.
//
// Per volume: the box test, the smoothstep fade on each axis, trilinear filtering of the seven
// premultiplied texels (the filter's alpha is the validity V of the eight probes, dividing by it
// renormalises over the valid ones), the validity fade. Over the volumes in draw order: layers of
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
  vec3 coord = (pk_probe_volumes[v].atlas_origin.xyz + g) * probe_atlas.inv_size.xyz;
  for (int k = 0; k < 7; ++k) {
    sh[k] = textureLod(pk_probe_atlas_texture, coord + vec3(0.0, 0.0, float(k) * probe_atlas.inv_size.w), 0.0);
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
