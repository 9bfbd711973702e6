// Rotation of L2 SH by a 3x3 rotation matrix.
//
// Meaning: rotating by R turns the function f into f'(d) = f(R^T d): whatever arrived from
// direction d now arrives from R d (a light at d moves to R d). So rotating a probe captured in
// an object's local frame by the object's rotation gives it in world space, and
// rotate_sh(sh_directional_light(d, E), R) == sh_directional_light(R d, E).
//
// Method: band 0 is invariant. Band 1 is a linear form g.d (g = Y1 (-c3, -c1, c2)), which
// rotates as g' = R g. Band 2 is a quadratic form d^T Q d with Q symmetric and traceless,
// which rotates as Q' = R Q R^T; only five entries of Q' are needed, since the trace stays 0.
// About 35 multiply-adds per channel, no trigonometry, no per-call tables: no Ivanic/Ruedenberg
// recurrence or Wigner angles are needed at L2.
//
// R must be orthogonal (a rotation, or a reflection: then f'(d) = f(R^T d) still holds); for
// other matrices the result is not a rotation of f. Pure functions, no allocation.
#pragma once

#include <array>

#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/types.h"

namespace probekit {

// One channel.
Sh9 rotate_sh(const Sh9& sh, const Mat3& r);

// All three channels (radiance or irradiance SH; rotation commutes with the cosine convolution).
RadianceSh rotate_sh(const RadianceSh& sh, const Mat3& r);
IrradianceSh rotate_sh(const IrradianceSh& sh, const Mat3& r);

// A rotation prepared once for many SH (e.g. every probe of a rotated volume): the band-1 3x3
// and band-2 5x5 matrices acting on coefficients 1..3 and 4..8. apply() then costs 34
// multiply-adds per channel. Both forms give the same result to float rounding.
struct ShRotation {
  std::array<std::array<float, 3>, 3> band1{};  // c'[1 + r] = sum_k band1[r][k] c[1 + k]
  std::array<std::array<float, 5>, 5> band2{};  // c'[4 + r] = sum_k band2[r][k] c[4 + k]

  static ShRotation from_matrix(const Mat3& r);
  Sh9 apply(const Sh9& sh) const;
  RadianceSh apply(const RadianceSh& sh) const;
  IrradianceSh apply(const IrradianceSh& sh) const;
};

}  // namespace probekit
