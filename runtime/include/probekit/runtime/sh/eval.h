// Evaluating L2 SH: radiance in a direction, irradiance at a normal, scalar and batched.
//
// Radiance:   L(d) = sum_i c_i Y_i(d)                      (RadianceSh, c_i = int L Y_i dw)
// Irradiance: E(n) = sum_l A_l sum_m c_lm Y_lm(n), A_0 = pi, A_1 = 2pi/3, A_2 = pi/4
//             (the L2 approximation of int L(w) max(0, n.w) dw; Ramamoorthi & Hanrahan 2001,
//              "An efficient representation for irradiance environment maps").
// convolve_cosine() folds the A_l into the coefficients once, giving an IrradianceSh whose
// evaluation is a plain dot product per channel (what a shader does per pixel).
//
// Colours are returned as Vec3 (x = R, y = G, z = B), in the units of the SH: radiance SH of
// W/(m^2 sr) give radiance in W/(m^2 sr) and irradiance in W/m^2 (any consistent unit works).
// Directions and normals must be unit length (see sh/basis.h). Nothing here allocates.
#pragma once

#include <array>
#include <cstddef>
#include <span>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/types.h"

namespace probekit {

// The cosine-lobe convolution factors per band.
inline constexpr double kShCosineLobeD[3] = {kPiD, 2.0 * kPiD / 3.0, kPiD / 4.0};
inline constexpr float kShCosineLobe[3] = {static_cast<float>(kShCosineLobeD[0]), static_cast<float>(kShCosineLobeD[1]),
                                           static_cast<float>(kShCosineLobeD[2])};

// The band l of coefficient index i (0 -> 0, 1..3 -> 1, 4..8 -> 2).
constexpr int sh_band(int i) { return i == 0 ? 0 : (i < 4 ? 1 : 2); }

// sum_i sh[i] Y_i(d): one channel evaluated in a direction.
constexpr float eval_sh(const Sh9& sh, const Vec3& d) { return dot(sh, sh_basis(d)); }

namespace detail {
// sum_i a[i] b[i] as a tree (depth 4 instead of a chain of 9 dependent adds, so the adds
// overlap): the same value to float rounding, in less time per call.
constexpr float dot9_tree(const Sh9& a, const Sh9& b) {
  return ((a[0] * b[0] + a[1] * b[1]) + (a[2] * b[2] + a[3] * b[3])) +
         ((a[4] * b[4] + a[5] * b[5]) + (a[6] * b[6] + a[7] * b[7])) + a[8] * b[8];
}
}  // namespace detail

// Radiance arriving from direction d (d points from the probe towards the light).
constexpr Vec3 eval_radiance(const RadianceSh& sh, const Vec3& d) {
  const Sh9 y = sh_basis(d);
  return {detail::dot9_tree(sh.ch[0], y), detail::dot9_tree(sh.ch[1], y), detail::dot9_tree(sh.ch[2], y)};
}

// Multiplies band l by A_l: the irradiance SH of a radiance SH.
constexpr IrradianceSh convolve_cosine(const RadianceSh& sh) {
  IrradianceSh out;
  for (std::size_t c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) out.ch[c][i] = sh.ch[c][i] * kShCosineLobe[sh_band(i)];
  }
  return out;
}

// Irradiance on a surface with unit normal n.
constexpr Vec3 eval_irradiance(const IrradianceSh& sh, const Vec3& n) {
  const Sh9 y = sh_basis(n);
  return {detail::dot9_tree(sh.ch[0], y), detail::dot9_tree(sh.ch[1], y), detail::dot9_tree(sh.ch[2], y)};
}
// Convenience: the same from radiance SH (convolves on every call; prefer convolve_cosine once).
constexpr Vec3 eval_irradiance(const RadianceSh& sh, const Vec3& n) { return eval_irradiance(convolve_cosine(sh), n); }

// Batched irradiance: out[k] = eval_irradiance(sh, normals[k]). out.size() >= normals.size()
// (asserted). AVX2+FMA path when kernel_features(kernels) allows (figures: docs/benchmarks.md);
// equal to the scalar function within float rounding.
void eval_irradiance_batch(const IrradianceSh& sh, std::span<const Vec3> normals, std::span<Vec3> out,
                           KernelChoice kernels = KernelChoice::automatic);

// Batched radiance: out[k] = eval_radiance(sh, dirs[k]). Same contract as above.
void eval_radiance_batch(const RadianceSh& sh, std::span<const Vec3> dirs, std::span<Vec3> out,
                         KernelChoice kernels = KernelChoice::automatic);

// Structure-of-arrays irradiance: normal k is (nx[k], ny[k], nz[k]); its colour goes to
// (r[k], g[k], b[k]). All seven arrays hold count floats. The fastest form.
void eval_irradiance_batch_soa(const IrradianceSh& sh, const float* nx, const float* ny, const float* nz,
                               std::size_t count, float* r, float* g, float* b,
                               KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
