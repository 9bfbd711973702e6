#version 450 core
// Scene meshes: positions are already in world space (the scene module flattens the glTF node
// hierarchy), so one clip_from_world transform places them.
#include "blocks.h"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv0;
layout(location = 3) in vec2 in_uv1;
layout(location = 4) in vec4 in_color;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv0;
out vec2 v_uv1;
out vec4 v_color;

void main() {
  v_world = in_position;
  v_normal = in_normal;
  v_uv0 = in_uv0;
  v_uv1 = in_uv1;
  v_color = in_color;
  gl_Position = frame.clip_from_world * vec4(in_position, 1.0);
}
