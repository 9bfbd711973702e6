// In-memory float images shared by the tools: environment maps, previews, report pictures, and
// the size limits every image reader applies before it allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "probekit/runtime/core/math.h"

namespace probekit::io {

// A linear float RGB image, rows top to bottom, pixels left to right, RGB interleaved.
// Values are kept exactly as decoded: negative and non-finite values are not touched (the SH
// projection decides what to do with them; see count_nonfinite below).
struct ImageRgb {
  int width = 0;
  int height = 0;
  std::vector<float> pixels;  // width * height * 3

  ImageRgb() = default;
  ImageRgb(int w, int h)
      : width(w), height(h), pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3, 0.0f) {}

  std::size_t index(int x, int y) const {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3;
  }
  Vec3 at(int x, int y) const {
    const std::size_t i = index(x, y);
    return {pixels[i], pixels[i + 1], pixels[i + 2]};
  }
  void set(int x, int y, const Vec3& c) {
    const std::size_t i = index(x, y);
    pixels[i] = c.x;
    pixels[i + 1] = c.y;
    pixels[i + 2] = c.z;
  }
  bool empty() const { return width <= 0 || height <= 0; }
};

// Sizes a reader accepts. Checked against the header before any pixel memory is allocated, so
// a forged or damaged header cannot make a reader ask for gigabytes. The defaults admit a
// 16384 x 8192 lat-long map (2^27 pixels, 1.5 GiB as float RGB) and nothing larger.
struct ImageLimits {
  int max_dimension = 1 << 16;                        // largest width or height, in pixels
  std::uint64_t max_pixels = std::uint64_t{1} << 27;  // largest width * height
};

// Value statistics of an image, per channel value (3 per pixel).
struct ImageValueStats {
  std::size_t nan_count = 0;       // channel values that are NaN
  std::size_t inf_count = 0;       // channel values that are +Inf or -Inf
  std::size_t negative_count = 0;  // finite channel values below zero (-0 is not counted)
  float max_finite = 0.0f;         // largest finite channel value (0 for an empty image)
};

// Counts NaN, Inf and negative channel values. Readers keep such values as they are; this is how
// a tool reports them (the SH projection skips non-finite channels, ../shared/oracles/README.md).
ImageValueStats image_value_stats(const ImageRgb& image);

// Number of NaN or Inf channel values (image_value_stats().nan_count + inf_count).
std::size_t count_nonfinite(const ImageRgb& image);

}  // namespace probekit::io
