// libFuzzer target for the PNG and JPEG decoding of glTF textures (probekit/scene/image_decode.h)
// and the import path that uses it (gltf_import.h).
//
// The whole input is the image file. Whatever the bytes, decoding must not crash or read out
// of bounds. When decode_image_rgba8 accepts an image, its pixels must be stb_image's 4-channel
// decoding, bit for bit. The same bytes are then imported as the base-colour texture of a
// one-triangle GLB (the image in the BIN chunk): a strict import succeeds exactly when the image
// decodes, and then holds the same pixels; a lenient import always succeeds and keeps the
// texture only when it decodes.
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <stb_image.h>
#include <stb_image_write.h>

#include "fuzz_util.h"
#include "glb_builder.h"
#include "image_fuzz_util.h"
#include "probekit/io/png.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/scene/image_decode.h"

namespace {

using probekit::scene::ImageRgba8;

std::vector<std::uint8_t> pattern(int w, int h, int components) {
  std::vector<std::uint8_t> p(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * components);
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<std::uint8_t>(i * 37 + i / 5);
  return p;
}

bool same_texture(const ImageRgba8& a, const ImageRgba8& b) {
  return a.width == b.width && a.height == b.height && a.pixels == b.pixels;
}

}  // namespace

void probekit::fuzz::write_seeds(SeedWriter& seeds) {
  // PNGs of every stb_image_write channel count (grey, grey+alpha, RGB, RGBA), io's own PNG
  // writer, and baseline JPEGs (colour and grey).
  for (const int components : {1, 2, 3, 4}) {
    std::vector<std::uint8_t> out;
    const auto pixels = pattern(5, 3, components);
    PROBEKIT_FUZZ_CHECK(stbi_write_png_to_func(probekit::fuzz::append_bytes, &out, 5, 3, components, pixels.data(), 0) != 0);
    seeds.write("stb_" + std::to_string(components) + "ch.png", out);
  }
  probekit::io::ImageRgb8 rgb(4, 4);
  rgb.pixels = pattern(4, 4, 3);
  const auto png = probekit::io::encode_png(rgb);
  PROBEKIT_FUZZ_CHECK(png.ok());
  seeds.write("io_rgb.png", *png);
  for (const int components : {1, 3}) {
    std::vector<std::uint8_t> out;
    const auto pixels = pattern(16, 9, components);
    PROBEKIT_FUZZ_CHECK(stbi_write_jpg_to_func(probekit::fuzz::append_bytes, &out, 16, 9, components, pixels.data(), 80) != 0);
    seeds.write("stb_" + std::to_string(components) + "ch.jpg", out);
  }
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace probekit::scene;
  const std::span<const std::uint8_t> file(data, size);
  const probekit::io::ImageLimits limits = probekit::fuzz::small_image_limits(2048);
  const auto decoded = decode_image_rgba8(file, "fuzz.png", limits);
  const EncodedImageFormat format = detect_image_format(file);
  if (decoded.ok()) {
    PROBEKIT_FUZZ_CHECK(format != EncodedImageFormat::unknown);
    PROBEKIT_FUZZ_CHECK(decoded->pixels.size() ==
                        static_cast<std::size_t>(decoded->width) * static_cast<std::size_t>(decoded->height) * 4);
    int w = 0, h = 0, n = 0;
    const std::unique_ptr<stbi_uc, void (*)(void*)> reference(
        stbi_load_from_memory(data, static_cast<int>(size), &w, &h, &n, 4), stbi_image_free);
    PROBEKIT_FUZZ_CHECK(reference != nullptr && w == decoded->width && h == decoded->height);
    PROBEKIT_FUZZ_CHECK(std::memcmp(reference.get(), decoded->pixels.data(), decoded->pixels.size()) == 0);
  } else {
    PROBEKIT_FUZZ_CHECK(!decoded.error().message.empty());
    // A file that is neither PNG nor JPEG is unsupported; of the two formats only a PNG with an
    // empty IDAT chunk before its data is (valid, but not decodable by stb_image).
    const bool unsupported = decoded.error().kind == probekit::ErrorKind::unsupported;
    if (format == EncodedImageFormat::unknown) PROBEKIT_FUZZ_CHECK(unsupported);
    if (unsupported && format != EncodedImageFormat::unknown) {
      PROBEKIT_FUZZ_CHECK(format == EncodedImageFormat::png &&
                          decoded.error().message.find("empty IDAT") != std::string::npos);
    }
  }

  if (size == 0) return 0;  // a glTF bufferView cannot be empty
  const auto glb =
      probekit::fuzz::textured_triangle_glb(file, format == EncodedImageFormat::jpeg ? "image/jpeg" : "image/png");
  ImportOptions options;
  options.texture_limits = limits;
  const auto strict = import_gltf_from_memory(glb, "fuzz.glb", no_resource_reader(), options);
  PROBEKIT_FUZZ_CHECK(strict.ok() == decoded.ok());
  if (strict.ok()) {
    PROBEKIT_FUZZ_CHECK(strict->textures.size() == 1 && same_texture(strict->textures[0].image, *decoded));
  }
  options.strict = false;
  const auto lenient = import_gltf_from_memory(glb, "fuzz.glb", no_resource_reader(), options);
  PROBEKIT_FUZZ_CHECK(lenient.ok());
  PROBEKIT_FUZZ_CHECK(lenient->triangle_count() == 1);
  if (decoded.ok()) {
    PROBEKIT_FUZZ_CHECK(lenient->textures.size() == 1 && same_texture(lenient->textures[0].image, *decoded));
  } else {
    PROBEKIT_FUZZ_CHECK(lenient->textures.empty() ||
                        (lenient->textures.size() == 1 && lenient->textures[0].image.pixels.empty()));
  }
  return 0;
}
