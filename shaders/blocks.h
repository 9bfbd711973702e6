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
#else
#define PK_BLOCK_BEGIN(name, binding_index) layout(std140, binding = binding_index) uniform name {
#define PK_BLOCK_END(instance) } instance;
#endif

// Uniform buffer binding points.
#define PK_BINDING_FRAME 0
#define PK_BINDING_MATERIAL 1
#define PK_BINDING_TONEMAP 2

// Texture units.
#define PK_UNIT_BASE_COLOR 0
#define PK_UNIT_EMISSIVE 1
#define PK_UNIT_SOURCE 2

// Most realtime directional lights drawn per pixel.
#define PK_MAX_DIRECTIONAL_LIGHTS 4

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
PK_BLOCK_END(frame)

// Per draw: the glTF material of the mesh.
PK_BLOCK_BEGIN(MaterialConstants, PK_BINDING_MATERIAL)
  vec4 base_color_factor;      //   0: linear RGBA
  vec4 emission;               //  16: rgb = emissive factor * strength, w = 0
  uvec4 flags;                 //  32: x = PK_MATERIAL_* bits, y = PK_ALPHA_*, z = base colour UV set, w = emissive UV set
  vec4 alpha;                  //  48: x = alpha cutoff
PK_BLOCK_END(material)

// The tone-mapping pass: the operators of hdr/tonemap.h.
PK_BLOCK_BEGIN(TonemapConstants, PK_BINDING_TONEMAP)
  vec4 exposure;               //   0: x = exposure (multiplies the source), y = reinhard-white's white point
  ivec4 tone_operator;         //  16: x = probekit::ToneOperator value
  vec4 hable_abcd;             //  32: Hable's A, B, C, D
  vec4 hable_efw;              //  48: Hable's E, F, W; w = 0
PK_BLOCK_END(tonemap)

#ifdef __cplusplus
static_assert(sizeof(vec4) == 16 && sizeof(ivec4) == 16 && sizeof(uvec4) == 16 && sizeof(mat4) == 64);
static_assert(sizeof(FrameConstants) == 336);
static_assert(offsetof(FrameConstants, camera_position) == 64 && offsetof(FrameConstants, environment_sh) == 80 &&
              offsetof(FrameConstants, light_direction) == 192 && offsetof(FrameConstants, light_illuminance) == 256 &&
              offsetof(FrameConstants, counts) == 320);
static_assert(sizeof(MaterialConstants) == 64);
static_assert(offsetof(MaterialConstants, emission) == 16 && offsetof(MaterialConstants, flags) == 32 &&
              offsetof(MaterialConstants, alpha) == 48);
static_assert(sizeof(TonemapConstants) == 64);
static_assert(offsetof(TonemapConstants, tone_operator) == 16 && offsetof(TonemapConstants, hable_abcd) == 32 &&
              offsetof(TonemapConstants, hable_efw) == 48);
}  // namespace probekit::render::gpu
#undef PK_BLOCK_BEGIN
#undef PK_BLOCK_END
#endif
