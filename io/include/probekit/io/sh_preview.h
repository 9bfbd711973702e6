// A picture of what an L2 SH probe lights: the irradiance it gives as a lat-long map of
// normals, and a white diffuse sphere lit by it, side by side. What `probekit sh render`
// writes, and what a person looks at to judge a probe (sky up, ground down, sun where it
// should be, ringing as dark or coloured blotches).
//
// Both panels show E(n) / pi: the radiance leaving a white Lambertian surface with normal n
// (so a uniform environment of radiance 1 shows as 1.0 everywhere). Layout of the result, a
// linear float image of 3N x N for a given N:
//   left, 2N x N: the lat-long map of normals (docs/conventions.md mapping: the top row is +Y,
//                 the centre +X, u = 1/4 is -Z), each pixel E(n(pixel)) / pi;
//   right, N x N: the unit sphere seen from +Z looking along -Z with +Y up (the default glTF
//                 camera), orthographic, normal n = (x, y, sqrt(1 - x^2 - y^2)); 4 samples
//                 per pixel, background 0.
// Pure computation, no I/O; tone mapping for a display image is the caller's (hdr/tonemap.h).
#pragma once

#include "probekit/io/image.h"
#include "probekit/runtime/sh/types.h"

namespace probekit::io {

// Renders the two panels. panel_size N must be in [8, 4096] (asserted).
ImageRgb render_sh_preview(const RadianceSh& sh, int panel_size);

// The mean of E(n) / pi over all normals, as luminance: the level an automatic exposure aims
// at. Equals c0 * Y00 per channel (the environment's mean radiance), weighted by the Rec.709
// luminance factors; can be zero or negative for unusual SH.
float sh_preview_mean_luminance(const RadianceSh& sh);

}  // namespace probekit::io
