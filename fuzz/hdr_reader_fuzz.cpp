// libFuzzer target for the Radiance .hdr reader (probekit/io/hdr.h) and the environment reader
// on Radiance files (environment_io.h).
//
// The whole input is the file. Whatever the bytes, no reader may crash or read out of bounds.
// The reader decodes the pixels itself, promising stb_image's stbi_loadf values: when it
// accepts a file, stb_image must accept it too and give the same floats, bit for bit (stb_image
// may accept more: it reads a truncated file's missing pixels as zeros, which the reader
// refuses). The environment reader keeps a Radiance image's pixels as they are.
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <stb_image.h>
#include <stb_image_write.h>

#include "fuzz_util.h"
#include "image_fuzz_util.h"
#include "probekit/io/environment_io.h"
#include "probekit/io/hdr.h"

namespace {

// stb_image_write's encoder: flat rows below 8 texels, run-length rows (with runs where values
// repeat) from 8 on.
std::vector<std::uint8_t> encode_hdr(int w, int h) {
  std::vector<float> pixels(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = i % 7 < 4 ? 0.5f : static_cast<float>(i) * 0.01f;
  std::vector<std::uint8_t> out;
  PROBEKIT_FUZZ_CHECK(stbi_write_hdr_to_func(probekit::fuzz::append_bytes, &out, w, h, 3, pixels.data()) != 0);
  return out;
}

}  // namespace

void probekit::fuzz::write_seeds(SeedWriter& seeds) {
  seeds.write("flat_3x2.hdr", encode_hdr(3, 2));
  seeds.write("rle_16x3.hdr", encode_hdr(16, 3));
  seeds.write("strip_8x48.hdr", encode_hdr(8, 48));  // N x 6N: read as a cube strip
  // Hand-made: the short signature, a flat file with a zero exponent, and an old-style run
  // (1,1,1 repeating the previous pixel), which the decoder walks but nothing above writes.
  std::string flat = "#?RGBE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 2\n";
  for (const unsigned char c : {128, 64, 32, 129, 1, 1, 1, 0, 200, 100, 50, 130, 9, 9, 9, 0})
    flat += static_cast<char>(c);
  seeds.write("flat_rgbe_2x2.hdr", flat);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace probekit::io;
  const std::span<const std::uint8_t> file(data, size);
  const ImageLimits limits = probekit::fuzz::small_image_limits();
  const auto image = read_hdr_from_memory(file, "fuzz.hdr", limits);
  const auto environment = read_environment_from_memory(file, "fuzz.hdr", limits);
  if (!image.ok()) {
    PROBEKIT_FUZZ_CHECK(!image.error().message.empty());
    PROBEKIT_FUZZ_CHECK(!environment.ok() || environment->format != ImageFileFormat::radiance_hdr);
    return 0;
  }
  PROBEKIT_FUZZ_CHECK(is_radiance_hdr(file));
  PROBEKIT_FUZZ_CHECK(image->pixels.size() ==
                      static_cast<std::size_t>(image->width) * static_cast<std::size_t>(image->height) * 3);
  PROBEKIT_FUZZ_CHECK(environment.ok() && environment->format == ImageFileFormat::radiance_hdr);
  const ImageRgb& kept = environment->environment.image;
  PROBEKIT_FUZZ_CHECK(kept.width == image->width && kept.height == image->height);
  PROBEKIT_FUZZ_CHECK(kept.pixels.size() == image->pixels.size());
  PROBEKIT_FUZZ_CHECK(std::memcmp(kept.pixels.data(), image->pixels.data(), image->pixels.size() * sizeof(float)) == 0);

  int w = 0, h = 0, n = 0;
  const std::unique_ptr<float, void (*)(void*)> reference(
      stbi_loadf_from_memory(data, static_cast<int>(size), &w, &h, &n, 3), stbi_image_free);
  PROBEKIT_FUZZ_CHECK(reference != nullptr);
  PROBEKIT_FUZZ_CHECK(w == image->width && h == image->height);
  PROBEKIT_FUZZ_CHECK(std::memcmp(reference.get(), image->pixels.data(), image->pixels.size() * sizeof(float)) == 0);
  return 0;
}
