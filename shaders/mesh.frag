#version 450 core
// Scene meshes into the HDR target: glTF base colour (factor, vertex colour, sRGB texture),
// alpha mask and blend, double-sided, emission, metallic-roughness (the glossy reflection of the
// probes' L2 light, sh.glsl's pk_sh_glossy); diffuse light from the draw's lighting mode
// (the environment SH, the object's SH, a per-vertex stream or the probe atlas per pixel) plus
// the realtime directional lights. Output is scene-referred linear colour times the view's
// pre-exposure, encoded for the target (PK_TARGET_FORMAT, hdr_target.glsl); alpha is 1 for
// opaque and masked surfaces (the tests use it as coverage) where the encoding leaves it free.
#include "blocks.h"
#include "sh.glsl"
// The program's variant (mesh_options.glsl, MeshVariant in scene_pass.h): PK_MESH_LIGHTING, the
// lighting mode; PK_MESH_ALPHA_MASK, whether it draws alpha-masked materials; PK_MESH_BASE_TEXTURE
// and PK_MESH_EMISSIVE_TEXTURE, whether the material has those textures. ScenePass builds each
// variant it needs, so that no fragment pays for the code of another: llvmpipe runs both sides
// of a branch under a mask, texture fetches included, and a shader that may discard loses the
// early depth test.
#include "mesh_options.glsl"
#include "hdr_target.h"
#include "target_options.glsl"
#include "hdr_target.glsl"
#if PK_MESH_LIGHTING == PK_LIGHTING_PIXEL
#include "probe_lookup.glsl"
#endif

layout(binding = PK_UNIT_BASE_COLOR) uniform sampler2D base_color_texture;
layout(binding = PK_UNIT_EMISSIVE) uniform sampler2D emissive_texture;

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv0;
in vec2 v_uv1;
in vec4 v_color;
in vec3 v_vertex_light;
layout(location = 0) out vec4 out_color;

const float kPi = 3.14159265358979;

vec2 uv_set(uint set) { return set == 1u ? v_uv1 : v_uv0; }

vec3 shading_normal() {
  // Meshes without normals have zero vertex normals: shade them flat with the geometric normal
  // from screen derivatives, which faces the camera on both sides.
  if (dot(v_normal, v_normal) < 1e-12) return normalize(cross(dFdx(v_world), dFdy(v_world)));
  vec3 n = normalize(v_normal);
  return gl_FrontFacing ? n : -n;  // back faces are drawn only for double-sided materials
}

// The SH this draw is lit by (irradiance, the atlas's packing), where it has one: per pixel the
// atlas, per object and per vertex the object's own (a vertex-lit static draw has none: zeros).
void light_sh(out vec4 sh[7]) {
#if PK_MESH_LIGHTING == PK_LIGHTING_PIXEL
  pk_probe_world_sh(v_world, object.mode.y, object.mode.z, sh);
#elif PK_MESH_LIGHTING == PK_LIGHTING_ENVIRONMENT
  sh = frame.environment_sh;
#else
  sh = object.sh;
#endif
}

vec3 diffuse_irradiance(vec3 n, vec4 sh[7]) {
#if PK_MESH_LIGHTING == PK_LIGHTING_VERTEX
  return max(v_vertex_light, vec3(0.0));
#else
  return max(pk_sh_irradiance(sh, n), vec3(0.0));
#endif
}

// Karis's analytic fit of the split-sum environment BRDF ("Physically Based Shading on Mobile",
// 2014): the scale and bias of F0 for a roughness and n . v.
vec2 env_brdf(float roughness, float n_dot_v) {
  const vec4 c0 = vec4(-1.0, -0.0275, -0.572, 0.022);
  const vec4 c1 = vec4(1.0, 0.0425, 1.04, -0.04);
  vec4 r = roughness * c0 + c1;
  float a004 = min(r.x * r.x, exp2(-9.28 * n_dot_v)) * r.x + r.y;
  return vec2(-1.04, 1.04) * a004 + r.zw;
}

void main() {
  vec4 base = material.base_color_factor * v_color;
#if PK_MESH_BASE_TEXTURE
  base *= texture(base_color_texture, uv_set(material.flags.z));
#endif
#if PK_MESH_ALPHA_MASK
  // Only the masked materials' program may discard: a shader that can discard turns off the
  // early depth test for every draw it is used for.
  if (base.a < material.alpha.x) discard;
#endif

  vec3 n = shading_normal();
  vec4 sh[7];
  light_sh(sh);
  vec3 irradiance = diffuse_irradiance(n, sh);
  for (uint i = 0u; i < frame.counts.x; ++i) {
    irradiance += frame.light_illuminance[i].rgb * max(dot(n, frame.light_direction[i].xyz), 0.0);
  }
  vec3 emission = material.emission.rgb;
#if PK_MESH_EMISSIVE_TEXTURE
  emission *= texture(emissive_texture, uv_set(material.flags.w)).rgb;
#endif
  // Metallic-roughness: dielectrics reflect 4% at normal incidence, metals their base colour and
  // diffuse nothing. The glossy reflection of the probes' light, scaled by the environment BRDF.
  float metallic = material.alpha.y, roughness = material.alpha.z;
  vec3 v = normalize(frame.camera_position.xyz - v_world);
  float n_dot_v = clamp(dot(n, v), 1e-4, 1.0);
  vec3 f0 = mix(vec3(0.04), base.rgb, metallic);
  vec2 ab = env_brdf(roughness, n_dot_v);
  vec3 specular = pk_sh_glossy(sh, reflect(-v, n), roughness) * (f0 * ab.x + ab.y);
  vec3 color = base.rgb * (1.0 - metallic) / kPi * irradiance + specular + emission;
  vec4 stored = pk_encode_target(color * frame.exposure.x, PK_TARGET_FORMAT);
#if PK_TARGET_FORMAT == PK_TARGET_RGBA16F || PK_TARGET_FORMAT == PK_TARGET_R11G11B10F || PK_TARGET_FORMAT == PK_TARGET_SRGB8
  stored.a = material.flags.y == uint(PK_ALPHA_BLEND) ? base.a : 1.0;  // coverage
#endif
  out_color = stored;
}
