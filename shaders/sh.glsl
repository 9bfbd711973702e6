// GLSL twin of runtime/include/probekit/runtime/sh/basis.h and eval.h: the order-3 real SH
// basis (Condon-Shortley phase, index l(l+1)+m, the frame's z is the basis z) and irradiance
// evaluation from coefficients packed coefficient-major, 4 to a vec4 (world/gpu_pack.h).

// Y_0 .. Y_8 at unit direction d (docs/conventions.md).
void pk_sh_basis(vec3 d, out float y[9]) {
  y[0] = 0.282095;
  y[1] = -0.488603 * d.y;
  y[2] = 0.488603 * d.z;
  y[3] = -0.488603 * d.x;
  y[4] = 1.092548 * d.x * d.y;
  y[5] = -1.092548 * d.y * d.z;
  y[6] = 0.315392 * (3.0 * d.z * d.z - 1.0);
  y[7] = -1.092548 * d.x * d.z;
  y[8] = 0.546274 * (d.x * d.x - d.y * d.y);
}

// Coefficient i (RGB) of 27 floats packed f[3 i + c] into 7 vec4s.
vec3 pk_sh_coefficient(vec4 coeffs[7], int i) {
  vec3 rgb;
  for (int c = 0; c < 3; ++c) {
    int k = 3 * i + c;
    rgb[c] = coeffs[k / 4][k % 4];
  }
  return rgb;
}

// E(n) = sum_i c_i Y_i(n) for irradiance SH (convolve_cosine already applied).
vec3 pk_sh_irradiance(vec4 coeffs[7], vec3 n) {
  float y[9];
  pk_sh_basis(n, y);
  vec3 e = vec3(0.0);
  for (int i = 0; i < 9; ++i) e += pk_sh_coefficient(coeffs, i) * y[i];
  return e;
}
