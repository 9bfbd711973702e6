#version 450 core
// One triangle that covers the viewport (vertex ids 0, 1, 2; no vertex buffer), for passes
// that process every pixel of a target. uv is (0, 0) at the bottom-left pixel corner.
out vec2 v_uv;
void main() {
  vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  v_uv = corner;
  gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
