#version 450 core
// Scene meshes. Static meshes are in world space already (the scene module flattens the glTF
// node hierarchy) and drawn with the identity; dynamic objects (cars) carry their placement.
#include "blocks.h"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv0;
layout(location = 3) in vec2 in_uv1;
layout(location = 4) in vec4 in_color;
layout(location = PK_ATTRIBUTE_VERTEX_LIGHT) in vec3 in_vertex_light;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv0;
out vec2 v_uv1;
out vec4 v_color;
out vec3 v_vertex_light;

void main() {
  vec4 world = object.world_from_object * vec4(in_position, 1.0);
  v_world = world.xyz;
  v_normal = mat3(object.world_from_object) * in_normal;
  v_uv0 = in_uv0;
  v_uv1 = in_uv1;
  v_color = in_color;
  v_vertex_light = in_vertex_light;
  gl_Position = frame.clip_from_world * world;
}
