#version 450 core
// The tone-mapping pass: source colour * exposure, tone mapped (tonemap.glsl). Written to an
// sRGB8 target, the hardware applies the sRGB transfer (GL_FRAMEBUFFER_SRGB); written to a float
// target, the display-referred values are kept as they are (the GL tests read them back).
#include "blocks.h"
#include "tonemap.glsl"
#include "hdr_target.h"
#include "target_options.glsl"
#include "hdr_target.glsl"

layout(binding = PK_UNIT_SOURCE) uniform sampler2D source;
layout(location = 0) out vec4 out_color;

void main() {
  // texelFetch: one source texel per target pixel (the targets have the same size).
  // The source is decoded from its encoding (PK_TARGET_FORMAT) first.
  vec3 rgb = pk_decode_target(texelFetch(source, ivec2(gl_FragCoord.xy), 0), PK_TARGET_FORMAT) * tonemap.exposure.x;
  out_color = vec4(pk_tonemap(rgb, tonemap.tone_operator.x, tonemap.exposure.y, tonemap.hable_abcd, tonemap.hable_efw),
                   1.0);
}
