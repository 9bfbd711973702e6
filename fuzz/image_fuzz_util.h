// What the image readers' fuzz targets share (apart from fuzz_util.h, which the .probes target
// uses with the runtime alone): the small image limits they read under (the size checks are
// what is under test, and large images only slow a run) and the byte sink stb_image_write's
// callbacks write their seeds into.
#pragma once

#include <cstdint>
#include <vector>

#include "probekit/io/image.h"

namespace probekit::fuzz {

inline io::ImageLimits small_image_limits(int max_dimension = 4096) {
  io::ImageLimits limits;
  limits.max_dimension = max_dimension;
  limits.max_pixels = std::uint64_t{1} << 18;
  return limits;
}

// stbi_write_func: appends to the std::vector<std::uint8_t> given as context.
inline void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

}  // namespace probekit::fuzz
