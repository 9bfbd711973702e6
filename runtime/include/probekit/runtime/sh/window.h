// Ringing control for L2 SH: windowing, and deringing that guarantees non-negative irradiance.
//
// Windowing multiplies band l by a weight w_l (w_0 = 1), trading sharpness for less ringing
// (Sloan, "Stupid Spherical Harmonics (SH) Tricks", GDC 2008):
//   Hann:    w_l = (1 + cos(pi l / width)) / 2     for l < width, else 0
//   Lanczos: w_l = sinc(pi l / width) = sin(x)/x   for l < width, else 0
// width is the window width in bands; larger is gentler. With width = 3 (one past L2):
// Hann (1, 0.75, 0.25), Lanczos (1, 0.827, 0.414). A window alone does not guarantee
// anything: a bright enough small light still rings below zero.
//
// Deringing (dering_sh) guarantees E(n) >= 0 for every unit normal n, per channel, whenever the
// channel's c0 >= 0 (true for any non-negative environment). It keeps the smallest amount of
// change: per channel, bands 1 and 2 are scaled by the largest t in [0, 1] for which
// min_n E(n) >= margin * E_avg, with E_avg = pi c0 Y00 the mean irradiance. With t = 1 (no
// ringing) the SH is returned unchanged. The minimum is computed exactly (see
// sh_irradiance_extrema): E(n) - E_avg is a linear plus a traceless quadratic form of n, so its
// minimum on the sphere is a trust-region problem, solved with a 3x3 eigendecomposition and the
// secular equation, and evaluated through its Lagrangian dual, which is a lower bound whatever
// the rounding: the guarantee does not rest on sampling directions.
// A bake-time operation (cost: docs/benchmarks.md; contrast lost: docs/spherical-harmonics.md).
//
// Pure functions, no allocation, safe for any finite input.
#pragma once

#include <array>

#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/types.h"

namespace probekit {

// Band weights w_0, w_1, w_2.
using ShWindow = std::array<float, 3>;

ShWindow sh_window_hann(float width = 3.0f);
ShWindow sh_window_lanczos(float width = 3.0f);

// Band l of every channel multiplied by w[l].
Sh9 apply_window(const Sh9& sh, const ShWindow& w);
RadianceSh apply_window(const RadianceSh& sh, const ShWindow& w);

// Per-channel extremes of the L2 irradiance E(n) = sum A_l c_lm Y_lm(n) over unit normals n.
struct ShIrradianceExtrema {
  Vec3 min;        // per channel (x = R): a lower bound equal to the minimum to ~1e-6 relative
  Vec3 max;        // per channel: an upper bound equal to the maximum likewise
  Vec3 argmin[3];  // a unit normal where channel c reaches min (up to the same tolerance)
  Vec3 argmax[3];
};
ShIrradianceExtrema sh_irradiance_extrema(const RadianceSh& sh);

// The deringed SH (see above). margin (>= 0, default 1e-4) keeps the minimum slightly above 0
// so that float evaluation never dips below it. scale, if not null, receives the per-channel t.
RadianceSh dering_sh(const RadianceSh& sh, float margin = 1e-4f, Vec3* scale = nullptr);

}  // namespace probekit
