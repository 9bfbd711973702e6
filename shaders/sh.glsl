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

// Glossy reflection from irradiance SH: the radiance SH (irradiance over the cosine lobe's band
// factors A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4) convolved with a reflection lobe of the given
// GGX roughness, evaluated along the reflected direction r. The lobe is a Phong lobe of
// exponent s = 2 / alpha^2 - 2 (alpha = roughness^2), at least 1 (a GGX lobe of roughness 1 is
// still about as directional as the cosine lobe, not uniform), with band factors
// exp(-l^2 / (2 s)): an L2 world holds only the low frequencies, so this is the blurred sky and
// ground of a rough or satin surface; a mirror needs the environment maps.
vec3 pk_sh_glossy(vec4 coeffs[7], vec3 r, float roughness) {
  float alpha = max(roughness * roughness, 1e-3);
  float s = max(2.0 / (alpha * alpha) - 2.0, 1.0);
  float band[3] = float[3](1.0 / 3.14159265, exp(-0.5 / s) * 3.0 / (2.0 * 3.14159265), exp(-2.0 / s) * 4.0 / 3.14159265);
  float y[9];
  pk_sh_basis(r, y);
  vec3 e = vec3(0.0);
  for (int i = 0; i < 9; ++i) {
    int l = i == 0 ? 0 : (i < 4 ? 1 : 2);
    e += pk_sh_coefficient(coeffs, i) * (y[i] * band[l]);
  }
  return max(e, vec3(0.0));
}
