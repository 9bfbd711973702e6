// Tone mapping operators (scene-referred linear colour -> display-referred [0, 1]), their
// inverses, and the display pipeline exposure -> tone map -> 8-bit sRGB.
//
// Operators (x is one channel after exposure; all but Hill's fit work per channel, as games
// apply them):
//   clamp          min(x, 1): no tone mapping, for comparison
//   reinhard       x / (1 + x)                                   (inverse y / (1 - y))
//   reinhard_white x (1 + x / w^2) / (1 + x): reaches 1 at x = w (Reinhard et al. 2002, eq. 4)
//   hable          Hable's Uncharted 2 filmic curve, f(x) / f(W) with
//                  f(x) = (x (A x + C B) + D E) / (x (A x + B) + D F) - E / F and his constants
//                  A 0.15, B 0.50, C 0.10, D 0.20, E 0.02, F 0.30, W 11.2. His shader also
//                  multiplied the input by an exposure bias of 2: pass it in the exposure.
//   aces_narkowicz Krzysztof Narkowicz's ACES fit x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)
//                  (his post notes the curve expects the input pre-scaled by 0.6: exposure)
//   aces_hill      Stephen Hill's ACES fit (BakingLab ACES.hlsl): sRGB -> RRT_SAT input
//                  matrix, the rational fit (v (v + 0.0245786) - 0.000090537) /
//                  (v (0.983729 v + 0.4329510) + 0.238081), then the ODT_SAT -> sRGB output
//                  matrix. Not per channel: the matrices mix channels (desaturating highlights).
// Every operator's output is clamped to [0, 1]; negative and NaN inputs count as 0.
// Inverses map a display value back to the scene value that produces it (y in [0, 1); for
// curves that reach 1, y = 1 maps to their white point or the largest finite input).
// Inverses are exact to float rounding where the forward output was not clamped.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"

namespace probekit {

enum class ToneOperator : int { clamp, reinhard, reinhard_white, hable, aces_narkowicz, aces_hill };
inline constexpr int kToneOperatorCount = 6;
// "clamp", "reinhard", "reinhard-white", "hable", "aces-narkowicz", "aces-hill", and back
// (nullopt for any other text).
std::string_view to_string(ToneOperator op);
std::optional<ToneOperator> tone_operator_from_string(std::string_view name);

struct HableParams {
  float a = 0.15f, b = 0.50f, c = 0.10f, d = 0.20f, e = 0.02f, f = 0.30f;
  float white = 11.2f;
};

struct TonemapSettings {
  ToneOperator op = ToneOperator::aces_hill;
  float white = 4.0f;  // reinhard_white's white point (scene value that maps to 1), > 0
  HableParams hable;
};

float reinhard(float x);
float reinhard_inverse(float y);
float reinhard_white(float x, float white);
float reinhard_white_inverse(float y, float white);
float hable(float x, const HableParams& p = {});
float hable_inverse(float y, const HableParams& p = {});
float aces_narkowicz(float x);
float aces_narkowicz_inverse(float y);
Vec3 aces_hill(const Vec3& rgb);
Vec3 aces_hill_inverse(const Vec3& display);

// The operator of settings on one pixel (already exposed) and its inverse.
Vec3 tonemap(const Vec3& rgb, const TonemapSettings& settings);
Vec3 tonemap_inverse(const Vec3& display, const TonemapSettings& settings);

// The display pipeline: rgb * exposure, tone map, 8-bit sRGB (hdr/srgb.h: R in bits 0-7,
// alpha 255). NaN channels count as 0.
std::uint32_t tonemap_to_srgb8(const Vec3& rgb, float exposure, const TonemapSettings& settings);
// Batched: rgb.size() == 3 * out.size() (asserted); equals the scalar function pixel for pixel.
void tonemap_to_srgb8(std::span<const float> rgb, float exposure, const TonemapSettings& settings,
                      std::span<std::uint32_t> out, KernelChoice kernels = KernelChoice::automatic);

}  // namespace probekit
