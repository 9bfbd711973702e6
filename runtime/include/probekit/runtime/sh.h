// probekit runtime, area sh: order-3 (L2) spherical harmonics, the representation every probe
// stores and samples, and the environment-map geometry they are projected from.
//
// Including this header is enough to use the area; it includes every sh header and core.h.
//
// What is here, in reading order
//   sh/types.h     Sh9 (one channel, 9 floats), RadianceSh and IrradianceSh (RGB, 108 bytes
//                  each, channel-major): two types so radiance and irradiance cannot be mixed up.
//   sh/basis.h     the 9 basis functions Y_i(d), float and double, scalar and batched.
//   sh/eval.h      radiance in a direction, convolve_cosine (radiance -> irradiance SH),
//                  irradiance at a normal; scalar (constexpr), batched and SoA.
//   sh/lights.h    directional, spherical (cap), ambient and hemisphere lights as SH.
//   sh/rotate.h    rotation by a 3x3 matrix, direct or prepared once (ShRotation).
//   sh/window.h    Hann and Lanczos windows, exact irradiance extrema, deringing.
//   sh/cubemap.h   cube-map faces, texel directions, exact texel solid angles.
//   sh/latlong.h   the latitude-longitude mapping and its pixel solid angles.
//   sh/project.h   projection of cube and lat-long images (float or half RGB) to RadianceSh.
//   sh/storage.h   probe encodings with fixed byte layouts: float32 (108 B), half (54 B),
//                  compact32 (32 B), as the .probes file and GPU uploads store them.
//
// Main entry points
//   eval_radiance(sh, d), eval_irradiance(irradiance_sh, n)   one colour (Vec3, x = R).
//   convolve_cosine(radiance)            IrradianceSh, so E(n) is one dot product per channel.
//   eval_irradiance_batch(), eval_irradiance_batch_soa()   many normals at once.
//   sh_directional_light(d, E), sh_ambient_light(L), ...   analytic lights.
//   rotate_sh(sh, R), ShRotation::from_matrix(R).apply()   f'(d) = f(R^T d).
//   dering_sh(sh)                         E(n) >= 0 for every normal, per channel with c0 >= 0.
//   project_cubemap(CubeMapView), project_latlong(EnvImageView)   image -> RadianceSh.
//   encode_sh / decode_sh (and the *_array forms)   RadianceSh <-> stored bytes.
//
// Who allocates
//   Nothing the caller sees. Images are read through views (EnvImageView, CubeMapView: a
//   pointer and strides, nothing copied or owned); batched results go into the caller's spans
//   or arrays; the storage encoders write into the caller's buffers. The only memory the area
//   keeps is projection's weight tables, owned by the library: built on first use for an image
//   size and cached (the 4 most recent cube-face sizes and the 4 most recent lat-long widths).
//
// Untrusted data and caller contracts
//   - Safe on any values: pixel values given to projection (NaN and +-Inf channels are
//     skipped, negative values kept; reads stay inside the rows the view describes); bytes
//     given to decode_sh, which is total (float32 bytes may decode to NaN or Inf: check
//     sh_all_finite() on probes from untrusted files); sh_encoding_from_code for any code;
//     directions of any length in cube_direction_to_texel and latlong_uv.
//   - Caller contracts (asserted): batch output spans at least as long as the input; SoA
//     strides; storage buffers of at least sh_encoded_size(e) bytes; image views with non-null
//     pixels, width and height >= 1, pixel_stride >= 3, row_stride 0 or >= width * pixel_stride,
//     cube faces square and of one size; texel indices inside the face.
//   - Not asserted, but required for a meaningful result: unit directions and normals for the
//     basis and evaluation (the polynomials are the basis only on the sphere), an orthogonal R
//     for rotation.
//
// Thread safety
//   Every function is pure except projection's table cache, which is guarded by a mutex:
//   any function here may be called from any number of threads at once. Sh9, RadianceSh,
//   IrradianceSh and ShRotation are plain values.
//
// SIMD dispatch (core.h says how kernels are chosen)
//   Kernels for sh_basis_batch_soa, the eval batches (AoS and SoA) and projection (F16C for
//   half images). They equal the scalar functions or the portable projection to float rounding
//   (the kernels use FMA; the portable projection sums in double). sh_basis_batch, the scalar
//   functions, rotation, windows and the storage encodings are the same code on every machine.
//
// Units and conventions (docs/conventions.md; the reasoning in docs/spherical-harmonics.md)
//   Real orthonormal basis with the Condon-Shortley phase, index i = l(l+1)+m, on glTF-frame
//   directions as they are: the basis z is the frame's z (+Y is not made the pole). The basis
//   of DirectXMath SHMath and google/spherical-harmonics, so their results compare directly.
//   RadianceSh holds c_i = integral L(w) Y_i(w) dw, in the radiance unit of the scene.
//   Irradiance E(n) = sum_l A_l sum_m c_lm Y_lm(n), A = (pi, 2pi/3, pi/4). A directional
//   light of irradiance E from d has the coefficients E Y_i(d); directions point from the
//   probe towards the light. Cube faces are +X, -X, +Y, -Y, +Z, -Z in the OpenGL/Direct3D
//   layout (CubeLayout::gl), or OpenEXR's envmap cube (CubeLayout::openexr). Texel weights are
//   exact solid angles. Measured precision and costs: docs/spherical-harmonics.md and
//   docs/benchmarks.md.
#pragma once

#include "probekit/runtime/core.h"
#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/cubemap.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/latlong.h"
#include "probekit/runtime/sh/lights.h"
#include "probekit/runtime/sh/project.h"
#include "probekit/runtime/sh/rotate.h"
#include "probekit/runtime/sh/storage.h"
#include "probekit/runtime/sh/types.h"
#include "probekit/runtime/sh/window.h"
