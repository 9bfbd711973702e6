// Texture lookup: sRGB decoding (IEC 61966-2-1), glTF wrap modes, nearest and bilinear
// filtering in linear light. See texture.h for the conventions.
#include "probekit/scene/texture.h"

#include <array>
#include <cmath>

#include "probekit/runtime/core/assert.h"

namespace probekit::scene {
namespace {

std::array<float, 256> make_srgb_table() {
  std::array<float, 256> table{};
  for (std::size_t i = 0; i < table.size(); ++i) {
    table[i] = srgb_to_linear(static_cast<float>(i) / 255.0f);
  }
  table[255] = 1.0f;  // exact white, whatever pow's rounding at 1.0
  return table;
}

// Maps an integer texel coordinate (any value, possibly negative) into [0, size).
int wrap_index(long long i, int size, WrapMode mode) {
  const long long n = size;
  switch (mode) {
    case WrapMode::clamp_to_edge: return static_cast<int>(i < 0 ? 0 : (i >= n ? n - 1 : i));
    case WrapMode::mirrored_repeat: {
      // Period 2n: 0..n-1 forwards, then n-1..0 backwards.
      long long m = i % (2 * n);
      if (m < 0) m += 2 * n;
      return static_cast<int>(m < n ? m : 2 * n - 1 - m);
    }
    case WrapMode::repeat:
    default: {
      long long m = i % n;
      if (m < 0) m += n;
      return static_cast<int>(m);
    }
  }
}

// The continuous texel coordinate u * size, with the period reduced first for repeat modes so
// that large UVs (a tiled floor with u = 1e6) keep their fractional precision in float.
double texel_coordinate(float t, int size, WrapMode mode) {
  double x = static_cast<double>(t);
  if (mode == WrapMode::repeat) {
    x -= std::floor(x);
  } else if (mode == WrapMode::mirrored_repeat) {
    x -= 2.0 * std::floor(x * 0.5);
  }
  return x * static_cast<double>(size);
}

Rgba lerp(const Rgba& a, const Rgba& b, float t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t, a.a + (b.a - a.a) * t};
}

}  // namespace

float srgb_to_linear(float encoded) {
  if (encoded <= 0.04045f) return encoded / 12.92f;
  return std::pow((encoded + 0.055f) / 1.055f, 2.4f);
}

float linear_to_srgb(float linear) {
  if (linear <= 0.0031308f) return linear * 12.92f;
  return 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

float srgb8_to_linear(std::uint8_t value) {
  static const std::array<float, 256> kTable = make_srgb_table();
  return kTable[value];
}

Rgba texel(const TextureImage& texture, int x, int y) {
  const ImageRgba8& image = texture.image;
  PROBEKIT_ASSERT(x >= 0 && x < image.width && y >= 0 && y < image.height, "texel outside the image");
  const std::size_t i =
      (static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) + static_cast<std::size_t>(x)) * 4;
  const std::uint8_t* p = image.pixels.data() + i;
  // Division rather than a multiply by 1/255, so that 255 gives exactly 1.
  auto unorm = [](std::uint8_t v) { return static_cast<float>(v) / 255.0f; };
  if (texture.encoding == ColorEncoding::srgb) {
    return {srgb8_to_linear(p[0]), srgb8_to_linear(p[1]), srgb8_to_linear(p[2]), unorm(p[3])};
  }
  return {unorm(p[0]), unorm(p[1]), unorm(p[2]), unorm(p[3])};
}

Rgba sample(const TextureImage& texture, const TextureSampler& sampler, Uv uv) {
  const int width = texture.image.width;
  const int height = texture.image.height;
  if (width <= 0 || height <= 0 ||
      texture.image.pixels.size() < static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4) {
    return Rgba{};
  }
  if (!std::isfinite(uv.u) || !std::isfinite(uv.v)) return texel(texture, 0, 0);
  const double x = texel_coordinate(uv.u, width, sampler.wrap_s);
  const double y = texel_coordinate(uv.v, height, sampler.wrap_t);

  if (sampler.filter == TextureFilter::nearest) {
    const auto ix = static_cast<long long>(std::floor(x));
    const auto iy = static_cast<long long>(std::floor(y));
    return texel(texture, wrap_index(ix, width, sampler.wrap_s), wrap_index(iy, height, sampler.wrap_t));
  }
  // Bilinear between the four texel centres around (x, y).
  const double fx = x - 0.5;
  const double fy = y - 0.5;
  const double x0 = std::floor(fx);
  const double y0 = std::floor(fy);
  const auto tx = static_cast<float>(fx - x0);
  const auto ty = static_cast<float>(fy - y0);
  const auto ix = static_cast<long long>(x0);
  const auto iy = static_cast<long long>(y0);
  const int xa = wrap_index(ix, width, sampler.wrap_s);
  const int xb = wrap_index(ix + 1, width, sampler.wrap_s);
  const int ya = wrap_index(iy, height, sampler.wrap_t);
  const int yb = wrap_index(iy + 1, height, sampler.wrap_t);
  const Rgba top = lerp(texel(texture, xa, ya), texel(texture, xb, ya), tx);
  const Rgba bottom = lerp(texel(texture, xa, yb), texel(texture, xb, yb), tx);
  return lerp(top, bottom, ty);
}

}  // namespace probekit::scene
