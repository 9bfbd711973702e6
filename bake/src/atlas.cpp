// Cubemap atlases of a volume's probes as EXR images (atlas.h).
#include "probekit/bake/atlas.h"

#include <string>

#include "probekit/io/exr.h"
#include "probekit/runtime/core/half.h"

namespace probekit::bake {

Result<io::ImageRgb> cubemap_atlas_image(const VolumeCubemaps& c) {
  const int n = c.face_size;
  const std::uint64_t probes = c.density.count();
  if (n < 1 || probes == 0 || c.values.size() != probes * cubemap_value_count(n)) {
    return Error{"", "atlas", "the cubemaps do not match their face size and density"};
  }
  const auto edge = static_cast<std::uint64_t>(n);
  const std::uint64_t width = edge * 6 * c.density.x;
  const std::uint64_t height = edge * c.density.y * c.density.z;
  if (width > kMaxAtlasDimension || height > kMaxAtlasDimension) {
    return Error{"", "atlas",
                 "the atlas would be " + std::to_string(width) + " x " + std::to_string(height) +
                     " pixels, more than " + std::to_string(kMaxAtlasDimension) + " on an edge: lower the face size"};
  }
  io::ImageRgb image(static_cast<int>(width), static_cast<int>(height));
  const std::size_t face_values = static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * 3;
  std::size_t probe = 0;
  for (std::uint32_t k = 0; k < c.density.z; ++k) {
    for (std::uint32_t j = 0; j < c.density.y; ++j) {
      for (std::uint32_t i = 0; i < c.density.x; ++i, ++probe) {
        const std::uint16_t* cube = c.values.data() + probe * 6 * face_values;
        const int x0 = 6 * n * static_cast<int>(i);
        const int y0 = n * static_cast<int>(j + c.density.y * k);
        for (int f = 0; f < 6; ++f) {
          const std::uint16_t* face = cube + static_cast<std::size_t>(f) * face_values;
          for (int y = 0; y < n; ++y) {
            for (int x = 0; x < n; ++x) {
              const std::uint16_t* t =
                  face + (static_cast<std::size_t>(y) * static_cast<std::size_t>(n) + static_cast<std::size_t>(x)) * 3;
              image.set(x0 + f * n + x, y0 + y, {half_to_float(t[0]), half_to_float(t[1]), half_to_float(t[2])});
            }
          }
        }
      }
    }
  }
  return image;
}

Status write_cubemap_atlas(const std::filesystem::path& path, const VolumeCubemaps& cubemaps) {
  auto image = cubemap_atlas_image(cubemaps);
  if (!image.ok()) {
    Error e = image.error();
    e.file = path.string();
    return e;
  }
  io::ExrWriteOptions options;
  options.pixel_type = io::ExrPixelType::half;
  options.compression = io::ExrCompression::zip;
  options.comments = "probekit probe cubemap atlas: per probe a strip +X -X +Y -Y +Z -Z of " +
                     std::to_string(cubemaps.face_size) + "^2 faces; probe (i, j, k) at column i, row j + ny k";
  return io::write_exr(path, *image, options);
}

}  // namespace probekit::bake
