// libFuzzer target for the OpenEXR readers (probekit/io/exr.h, exr_mip.h, environment_io.h).
//
// The whole input is the file. Whatever the bytes, no reader may crash, read out of bounds or
// throw. Two paths read level 0 of the same file: read_exr_from_memory and
// read_exr_mip_levels_from_memory. The mip reader decodes every level, so it may refuse a file
// whose later levels are damaged, but when it accepts, its level 0 and header info must be the
// reader's, bit for bit. An accepted image must also survive an exact float32 write/read round
// trip, and the environment reader must accept an OpenEXR file only if the image reader does.
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "fuzz_util.h"
#include "image_fuzz_util.h"
#include "probekit/io/environment_io.h"
#include "probekit/io/exr.h"
#include "probekit/io/exr_mip.h"

namespace {

using probekit::io::ImageRgb;

bool same_bits(const ImageRgb& a, const ImageRgb& b) {
  return a.width == b.width && a.height == b.height && a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)) == 0;
}

bool same_info(const probekit::io::ExrInfo& a, const probekit::io::ExrInfo& b) {
  return a.width == b.width && a.height == b.height && a.tiled == b.tiled && a.level_count == b.level_count &&
         a.envmap == b.envmap && a.pixel_type == b.pixel_type && a.channels == b.channels &&
         a.has_alpha == b.has_alpha && a.comments == b.comments;
}

ImageRgb gradient(int w, int h) {
  ImageRgb image(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      image.set(x, y, {0.25f * static_cast<float>(x), 0.5f + static_cast<float>(y), x == y ? 1e4f : -0.125f});
    }
  }
  return image;
}

}  // namespace

void probekit::fuzz::write_seeds(SeedWriter& seeds) {
  using namespace probekit::io;
  struct Case {
    const char* name;
    int w, h;
    ExrWriteOptions options;
  };
  const Case cases[] = {
      {"half_zip.exr", 5, 3, {ExrPixelType::half, ExrCompression::zip, ExrEnvmap::none, ""}},
      {"float_none.exr", 3, 2, {ExrPixelType::float32, ExrCompression::none, ExrEnvmap::none, ""}},
      {"half_piz.exr", 8, 4, {ExrPixelType::half, ExrCompression::piz, ExrEnvmap::latlong, "fuzz seed"}},
      {"cube_float_zip.exr", 2, 12, {ExrPixelType::float32, ExrCompression::zip, ExrEnvmap::cube, ""}},
  };
  for (const Case& c : cases) {
    const auto bytes = encode_exr(gradient(c.w, c.h), c.options);
    PROBEKIT_FUZZ_CHECK(bytes.ok());
    seeds.write(c.name, *bytes);
  }
  std::vector<ImageRgb> levels;
  for (int level = 0; level < exr_mip_level_count(8, 4); ++level) {
    const ExrLevelSize size = exr_mip_level_size(8, 4, level);
    levels.push_back(gradient(size.width, size.height));
  }
  const auto mip = encode_exr_mipmapped(levels, {ExrPixelType::half, ExrCompression::zip, ExrEnvmap::none, ""});
  PROBEKIT_FUZZ_CHECK(mip.ok());
  seeds.write("mip_half_zip.exr", *mip);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace probekit::io;
  const std::span<const std::uint8_t> file(data, size);
  const ImageLimits limits = probekit::fuzz::small_image_limits();
  const auto image = read_exr_from_memory(file, "fuzz.exr", limits);
  const auto chain = read_exr_mip_levels_from_memory(file, "fuzz.exr", limits);
  const auto environment = read_environment_from_memory(file, "fuzz.exr", limits);
  if (!image.ok()) {
    PROBEKIT_FUZZ_CHECK(!image.error().message.empty());  // every failure says why
    PROBEKIT_FUZZ_CHECK(!chain.ok());                     // the mip reader checks at least as much
    PROBEKIT_FUZZ_CHECK(!environment.ok() || environment->format != ImageFileFormat::openexr);
    return 0;
  }
  PROBEKIT_FUZZ_CHECK(is_exr(file));
  PROBEKIT_FUZZ_CHECK(image->image.width == image->info.width && image->image.height == image->info.height);
  PROBEKIT_FUZZ_CHECK(image->image.pixels.size() ==
                      static_cast<std::size_t>(image->info.width) * static_cast<std::size_t>(image->info.height) * 3);
  if (chain.ok()) {
    PROBEKIT_FUZZ_CHECK(!chain->levels.empty());
    PROBEKIT_FUZZ_CHECK(same_bits(chain->levels[0], image->image));
    PROBEKIT_FUZZ_CHECK(same_info(chain->info, image->info));
  }
  // float32 without compression keeps every bit (NaN payloads included).
  const auto bytes = encode_exr(image->image, {ExrPixelType::float32, ExrCompression::none, ExrEnvmap::none, ""});
  PROBEKIT_FUZZ_CHECK(bytes.ok());
  const auto again = read_exr_from_memory(*bytes, "rewritten.exr", limits);
  PROBEKIT_FUZZ_CHECK(again.ok());
  PROBEKIT_FUZZ_CHECK(same_bits(again->image, image->image));
  return 0;
}
