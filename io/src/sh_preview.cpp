// Irradiance preview of L2 SH: lat-long map of normals and a lit sphere (sh_preview.h).
#include "probekit/io/sh_preview.h"

#include <cmath>
#include <vector>

#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/latlong.h"

namespace probekit::io {

ImageRgb render_sh_preview(const RadianceSh& sh, int panel_size) {
  PROBEKIT_ASSERT(panel_size >= 8 && panel_size <= 4096, "panel_size must be in [8, 4096]");
  const int n = panel_size;
  ImageRgb out(3 * n, n);
  // E(n) / pi for a white Lambertian surface: fold 1/pi into the irradiance SH once.
  const IrradianceSh irradiance = convolve_cosine(sh) * (1.0f / kPi);

  // Left panel: one normal per pixel, batched.
  std::vector<Vec3> normals(static_cast<std::size_t>(2 * n));
  std::vector<Vec3> colours(normals.size());
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < 2 * n; ++i) normals[static_cast<std::size_t>(i)] = latlong_pixel_direction(i, j, 2 * n, n);
    eval_irradiance_batch(irradiance, normals, colours);
    for (int i = 0; i < 2 * n; ++i) out.set(i, j, colours[static_cast<std::size_t>(i)]);
  }

  // Right panel: 2 x 2 samples per pixel on the unit disc; misses count as background (0), so
  // the silhouette is anti-aliased.
  constexpr int kSub = 2;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      Vec3 sum{};
      for (int sy = 0; sy < kSub; ++sy) {
        for (int sx = 0; sx < kSub; ++sx) {
          const float px =
              2.0f * (static_cast<float>(x) + (static_cast<float>(sx) + 0.5f) / kSub) / static_cast<float>(n) - 1.0f;
          const float py =
              1.0f - 2.0f * (static_cast<float>(y) + (static_cast<float>(sy) + 0.5f) / kSub) / static_cast<float>(n);
          const float r2 = px * px + py * py;
          if (r2 > 1.0f) continue;
          sum += eval_irradiance(irradiance, Vec3{px, py, std::sqrt(1.0f - r2)});
        }
      }
      out.set(2 * n + x, y, sum * (1.0f / (kSub * kSub)));
    }
  }
  return out;
}

float sh_preview_mean_luminance(const RadianceSh& sh) {
  // The mean of E / pi over the sphere is the band-0 term: A_0 c0 Y00 / pi = c0 Y00.
  const float y00 = static_cast<float>(kShY00);
  return (0.2126f * sh.r()[0] + 0.7152f * sh.g()[0] + 0.0722f * sh.b()[0]) * y00;
}

}  // namespace probekit::io
