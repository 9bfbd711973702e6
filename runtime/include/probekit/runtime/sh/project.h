// Projection of environment images (cube maps and lat-long maps) to L2 radiance SH.
//
// c_i = sum over texels of L(texel) * Y_i(d_texel) * solid_angle(texel): the basis at the
// texel centre, weighted by the texel's exact solid angle (sh/cubemap.h, sh/latlong.h), the
// definition of docs/spherical-harmonics.md.
// - Non-finite channel values (NaN, +-Inf) are skipped: that channel of that texel adds nothing,
//   the other channels of the texel still count, and the solid angles are not renormalised.
// - Negative values are kept.
// - Precision: products are summed in float lanes along at most 256 texels of a row and the
//   partial sums folded into double, so the accuracy does not depend on the image size
//   (measured errors, and how they compare with peers that sum in float:
//   docs/spherical-harmonics.md).
// - Speed: AVX2/FMA (F16C for half input) when kernel_features() allows; a portable path (double
//   sums) otherwise. Both agree to float rounding. Figures: docs/benchmarks.md.
// - The per-face-size weight tables (3 floats per texel of half a face, e.g. 98 KiB for 128^2)
//   are built on first use and cached (the last 4 sizes); the cache is thread-safe, and
//   projection is safe to call from several threads at once.
//
// Images are described by views: plain pointers and strides, no ownership, nothing copied.
// Preconditions (asserted, a caller's mistake): non-null pixels, width and height >= 1,
// pixel_stride >= 3, row_stride >= width * pixel_stride, cube faces square and of one size.
// Pixel values may be anything (untrusted data is fine); reads stay inside the described rows.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/sh/cubemap.h"
#include "probekit/runtime/sh/types.h"

namespace probekit {

enum class PixelFormat : unsigned char {
  rgb_f32 = 0,  // float R, G, B (then pixel_stride - 3 ignored elements, e.g. alpha)
  rgb_f16 = 1,  // IEEE binary16 R, G, B as std::uint16_t (probe captures are 16F)
};

// One image plane: row j, pixel i, channel c is element j * row_stride + i * pixel_stride + c
// of the array at pixels (float or uint16_t per format). Strides count elements, not bytes.
struct EnvImageView {
  const void* pixels = nullptr;
  PixelFormat format = PixelFormat::rgb_f32;
  int width = 0;
  int height = 0;
  std::size_t pixel_stride = 3;  // 3 for RGB, 4 for RGBA
  std::size_t row_stride = 0;    // 0 means width * pixel_stride (tightly packed rows)

  // Packed RGB float / half images.
  static EnvImageView rgb_f32(const float* p, int w, int h) { return {p, PixelFormat::rgb_f32, w, h, 3, 0}; }
  static EnvImageView rgb_f16(const std::uint16_t* p, int w, int h) { return {p, PixelFormat::rgb_f16, w, h, 3, 0}; }
};

// Six faces in the order +X, -X, +Y, -Y, +Z, -Z of the layout (sh/cubemap.h).
struct CubeMapView {
  std::array<EnvImageView, 6> faces{};
  CubeLayout layout = CubeLayout::gl;
};

// A cube stored as one image of N x 6N with the faces stacked top to bottom (as OpenEXR envmap
// cubes are).
// The strip's height must be 6 times its width (asserted).
CubeMapView cube_from_vertical_strip(const EnvImageView& strip, CubeLayout layout);

// Radiance SH of a cube map.
RadianceSh project_cubemap(const CubeMapView& cube, KernelChoice kernels = KernelChoice::automatic);

// Radiance SH of a lat-long map (any width and height, 2:1 is usual).
RadianceSh project_latlong(const EnvImageView& image, KernelChoice kernels = KernelChoice::automatic);

// The same sums in double precision (27 values, channel-major like RadianceSh), for callers
// that keep projecting and adding (and for the tests).
std::array<double, 27> project_cubemap_double(const CubeMapView& cube, KernelChoice kernels = KernelChoice::automatic);
std::array<double, 27> project_latlong_double(const EnvImageView& image,
                                              KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
