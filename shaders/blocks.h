// The uniform blocks the renderer's C++ fills and its GLSL reads, declared once for both.
//
// This file is valid C++20 and GLSL 4.50. In C++ (render/src) it declares plain structs in
// probekit::render::gpu whose layout is std140 by construction: every member is a vec4, ivec4,
// uvec4 or mat4 (or an array of them), so nothing needs padding, and the static_asserts at the
// end pin every size and offset; the GL tests also compare them with the offsets the driver
// reports for the linked programs. In GLSL each block becomes
// `layout(std140, binding = B) uniform Name { ... } instance;`.
// Rule for new members: only the four types above; no vec3 (std140 pads it to 16 bytes in a way
// a C++ struct does not), no scalars (put them in the components of a vec4).
#ifdef __cplusplus
#pragma once
#include <cstddef>
#include <cstdint>

namespace probekit::render::gpu {
struct vec4 { float x, y, z, w; };
struct ivec4 { std::int32_t x, y, z, w; };
struct uvec4 { std::uint32_t x, y, z, w; };
struct mat4 { vec4 columns[4]; };  // column-major, as GLSL
#define PK_BLOCK_BEGIN(name, binding_index) struct name {
#define PK_BLOCK_END(instance) };
#define PK_STRUCT_BEGIN(name) struct name {
#define PK_STRUCT_END };
#else
#define PK_BLOCK_BEGIN(name, binding_index) layout(std140, binding = binding_index) uniform name {
#define PK_BLOCK_END(instance) } instance;
#define PK_STRUCT_BEGIN(name) struct name {
#define PK_STRUCT_END };
#endif

// Uniform buffer binding points.
#define PK_BINDING_FRAME 0
#define PK_BINDING_MATERIAL 1
#define PK_BINDING_TONEMAP 2
#define PK_BINDING_PROBE_ATLAS 3
#define PK_BINDING_OBJECT 4

// Shader storage buffer binding points (a namespace of their own).
#define PK_STORAGE_PROBE_VOLUMES 0
#define PK_STORAGE_EXPOSURE 1
#define PK_STORAGE_VOLUME_LIST 2

// Texture units.
#define PK_UNIT_BASE_COLOR 0
#define PK_UNIT_EMISSIVE 1
#define PK_UNIT_SOURCE 2
#define PK_UNIT_PROBE_ATLAS 3
#define PK_UNIT_PROBE_VISIBILITY 4

// Most realtime directional lights drawn per pixel.
#define PK_MAX_DIRECTIONAL_LIGHTS 4

// Vertex attribute locations of the scene meshes (gpu_scene.h).
#define PK_ATTRIBUTE_VERTEX_LIGHT 5

// ObjectConstants.mode.x: where a draw's diffuse light comes from.
#define PK_LIGHTING_ENVIRONMENT 0  // the frame's environment SH (no probe world)
#define PK_LIGHTING_OBJECT 1       // the object's own SH (the CPU lookup at its centre)
#define PK_LIGHTING_VERTEX 2       // irradiance per vertex (the CPU lookup per vertex, a vertex stream)
#define PK_LIGHTING_PIXEL 3        // the probe atlas per pixel (probe_lookup.glsl)

// Most viewports (players) of one frame.
#define PK_MAX_VIEWS 4

// MaterialConstants.flags.x bits.
#define PK_MATERIAL_BASE_TEXTURE 1
#define PK_MATERIAL_EMISSIVE_TEXTURE 2
#define PK_MATERIAL_DOUBLE_SIDED 4
// MaterialConstants.flags.y: the glTF alpha mode.
#define PK_ALPHA_OPAQUE 0
#define PK_ALPHA_MASK 1
#define PK_ALPHA_BLEND 2

// Per frame and camera.
PK_BLOCK_BEGIN(FrameConstants, PK_BINDING_FRAME)
  mat4 clip_from_world;        //   0
  vec4 camera_position;        //  64: xyz world position, w = 0
  // Irradiance SH of the light around the scene (the global probe until the probe atlas is
  // sampled per pixel): 27 floats coefficient-major, f[3 i + c], 4 to a vec4 (the packing of
  // world/gpu_pack.h's texels), E(n) = sum_i f[3 i + c] Y_i(n).
  vec4 environment_sh[7];      //  80
  vec4 light_direction[PK_MAX_DIRECTIONAL_LIGHTS];   // 192: xyz unit, towards the light; w = 0
  vec4 light_illuminance[PK_MAX_DIRECTIONAL_LIGHTS]; // 256: rgb illuminance (lux), w = 0
  uvec4 counts;                // 320: x = directional lights in use
  vec4 exposure;               // 336: x = pre-exposure, multiplies the colour written to the target
PK_BLOCK_END(frame)

// Per draw: where the object is and how it is lit. Rigid objects only: normals are transformed
// by the matrix's upper 3x3, which must be a rotation (static meshes have the identity).
PK_BLOCK_BEGIN(ObjectConstants, PK_BINDING_OBJECT)
  mat4 world_from_object;      //   0
  vec4 sh[7];                  //  64: PK_LIGHTING_OBJECT: irradiance SH, packed like the atlas texels
  uvec4 mode;                  // 176: x = PK_LIGHTING_*, y = first entry of its volume list, z = entries
PK_BLOCK_END(object)

// Per draw: the glTF material of the mesh.
PK_BLOCK_BEGIN(MaterialConstants, PK_BINDING_MATERIAL)
  vec4 base_color_factor;      //   0: linear RGBA
  vec4 emission;               //  16: rgb = emissive factor * strength, w = 0
  uvec4 flags;                 //  32: x = PK_MATERIAL_* bits, y = PK_ALPHA_*, z = base colour UV set, w = emissive UV set
  vec4 alpha;                  //  48: x = alpha cutoff, y = metallic, z = roughness (factors)
PK_BLOCK_END(material)

// The tone-mapping pass: the operators of hdr/tonemap.h.
PK_BLOCK_BEGIN(TonemapConstants, PK_BINDING_TONEMAP)
  vec4 exposure;               //   0: x = exposure (multiplies the source), y = reinhard-white's white point
  ivec4 tone_operator;         //  16: x = probekit::ToneOperator value
  vec4 hable_abcd;             //  32: Hable's A, B, C, D
  vec4 hable_efw;              //  48: Hable's E, F, W; w = 0
PK_BLOCK_END(tonemap)

// The probe world on the GPU (runtime world/gpu_pack.h; docs/probe-world.md, "GPU layout"):
// the atlas-wide constants and one element per volume, laid out byte for byte as
// GpuAtlasConstants and GpuVolumeConstants (render/src/probe_lighting.cpp asserts it). The
// volumes are uploaded in the atlas's draw order (priority descending), so a shader walks them
// from 0 to count - 1. Each draw walks only the volumes its bounds touch: a list of volume
// indices (ascending, so in draw order) in the PK_STORAGE_VOLUME_LIST storage buffer.
PK_BLOCK_BEGIN(ProbeAtlasConstants, PK_BINDING_PROBE_ATLAS)
  vec4 inv_size;               //   0: xyz = 1 / texture size (W, H, 7D), w = slab step in texture z
  vec4 params;                 //  16: x = 1 / validity_fade
  uvec4 counts;                //  32: x = volumes, y = slab depth D, z = content (0 irradiance, 1 radiance)
  vec4 global_sh[7];           //  48: the global probe, packed like the texels
PK_BLOCK_END(probe_atlas)

PK_STRUCT_BEGIN(ProbeVolume)   // std430 array element of the storage buffer, 256 bytes
  vec4 world_to_unit[3];       //   0: rows of the world-to-unit matrix; inside when every |u| < 1
  vec4 fade_scale;             //  48: xyz = half extent / fade distance
  vec4 grid_scale;             //  64: xyz = (n - 1) / 2
  vec4 atlas_origin;           //  80: xyz = texel coordinate of probe (0,0,0)'s centre
  ivec4 info;                  //  96: x = priority, y = environment map, z = flags (1: override, 2: visibility)
  vec4 override_sh[7];         // 112: the constant overrides as SH, packed like the texels
  vec4 cell;                   // 224: xyz = probe spacing (0 on an axis of one slice), w = cell diagonal D
  vec4 slice;                  // 240: xyz = half extent on an axis of one slice (else 0), w = 1 / (band D)
PK_STRUCT_END

#ifdef __cplusplus
static_assert(sizeof(vec4) == 16 && sizeof(ivec4) == 16 && sizeof(uvec4) == 16 && sizeof(mat4) == 64);
static_assert(sizeof(FrameConstants) == 352 && offsetof(FrameConstants, exposure) == 336);
static_assert(sizeof(ObjectConstants) == 192 && offsetof(ObjectConstants, sh) == 64 &&
              offsetof(ObjectConstants, mode) == 176);
static_assert(offsetof(FrameConstants, camera_position) == 64 && offsetof(FrameConstants, environment_sh) == 80 &&
              offsetof(FrameConstants, light_direction) == 192 && offsetof(FrameConstants, light_illuminance) == 256 &&
              offsetof(FrameConstants, counts) == 320);
static_assert(sizeof(MaterialConstants) == 64);
static_assert(offsetof(MaterialConstants, emission) == 16 && offsetof(MaterialConstants, flags) == 32 &&
              offsetof(MaterialConstants, alpha) == 48);
static_assert(sizeof(TonemapConstants) == 64);
static_assert(sizeof(ProbeAtlasConstants) == 160 && offsetof(ProbeAtlasConstants, counts) == 32 &&
              offsetof(ProbeAtlasConstants, global_sh) == 48);
static_assert(sizeof(ProbeVolume) == 256 && offsetof(ProbeVolume, info) == 96 &&
              offsetof(ProbeVolume, override_sh) == 112);
static_assert(offsetof(TonemapConstants, tone_operator) == 16 && offsetof(TonemapConstants, hable_abcd) == 32 &&
              offsetof(TonemapConstants, hable_efw) == 48);
}  // namespace probekit::render::gpu
#undef PK_BLOCK_BEGIN
#undef PK_BLOCK_END
#undef PK_STRUCT_BEGIN
#undef PK_STRUCT_END
#endif
