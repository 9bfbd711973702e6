// The L2 real spherical-harmonics basis: the 9 functions evaluated at a direction.
//
// Convention (docs/conventions.md): real orthonormal basis with the Condon-Shortley phase, index
// i = l(l+1)+m, evaluated on glTF-frame directions (x, y, z) as they are; the basis z is the
// frame's z (the +Y up axis is NOT made the pole). The same basis as DirectXMath SHMath
// (XMSHEvalDirection) and google/spherical-harmonics, so their results compare without
// conversion:
//
//   i  function                      i  function
//   0  0.28209479  (= 1/(2 sqrt pi)) 5  -1.09254843 y z
//   1  -0.48860251 y                 6   0.31539157 (3 z^2 - 1)
//   2   0.48860251 z                 7  -1.09254843 x z
//   3  -0.48860251 x                 8   0.54627422 (x^2 - y^2)
//   4   1.09254843 x y
//
// Directions must be unit length: the polynomials above are the basis only on the sphere (for a
// non-unit d the result is that of the polynomial, not of d/|d|). Nothing here allocates; every
// function is safe for any finite input and propagates NaN/Inf arithmetically.
#pragma once

#include <array>
#include <cstddef>
#include <span>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/types.h"

namespace probekit {

// The basis constants in double (exact to the last digit); the float versions round them.
inline constexpr double kShY00 = 0.28209479177387814;  // 1 / (2 sqrt(pi))
inline constexpr double kShY1 = 0.48860251190291992;   // sqrt(3 / (4 pi))
inline constexpr double kShY2a = 1.0925484305920792;   // sqrt(15 / (4 pi))  (m = -2, -1, 1)
inline constexpr double kShY20 = 0.31539156525252005;  // sqrt(5 / (16 pi))  (m = 0)
inline constexpr double kShY22 = 0.54627421529603959;  // sqrt(15 / (16 pi)) (m = 2)

// Y_i(d) for i = 0..8, float.
constexpr Sh9 sh_basis(const Vec3& d) {
  constexpr float c0 = static_cast<float>(kShY00);
  constexpr float c1 = static_cast<float>(kShY1);
  constexpr float c2a = static_cast<float>(kShY2a);
  constexpr float c20 = static_cast<float>(kShY20);
  constexpr float c22 = static_cast<float>(kShY22);
  Sh9 y;
  y[0] = c0;
  y[1] = -c1 * d.y;
  y[2] = c1 * d.z;
  y[3] = -c1 * d.x;
  y[4] = c2a * d.x * d.y;
  y[5] = -c2a * d.y * d.z;
  y[6] = c20 * (3.0f * d.z * d.z - 1.0f);
  y[7] = -c2a * d.x * d.z;
  y[8] = c22 * (d.x * d.x - d.y * d.y);
  return y;
}

// Y_i(x, y, z) in double, for references and accumulation code that needs the precision.
constexpr std::array<double, kShCoeffCount> sh_basis_double(double x, double y, double z) {
  return {kShY00,
          -kShY1 * y,
          kShY1 * z,
          -kShY1 * x,
          kShY2a * x * y,
          -kShY2a * y * z,
          kShY20 * (3.0 * z * z - 1.0),
          -kShY2a * x * z,
          kShY22 * (x * x - y * y)};
}

// Batched basis evaluation: out[k] = sh_basis(dirs[k]) for every k (bit-identical to the
// scalar function). out.size() must be at least dirs.size() (asserted).
void sh_basis_batch(std::span<const Vec3> dirs, std::span<Sh9> out);

// Batched, structure-of-arrays form, for callers that keep directions and results in planes:
// reads x[k], y[k], z[k] for k < count and writes coefficient i of direction k to
// out[i * out_stride + k]. out must hold 9 * out_stride floats, out_stride >= count (asserted).
// Uses AVX2 when kernel_features(kernels) allows; equal to sh_basis() to float rounding (FMA).
void sh_basis_batch_soa(const float* x, const float* y, const float* z, std::size_t count, float* out,
                        std::size_t out_stride, KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
