// PNG and JPEG decoding to 8-bit RGBA with stb_image (its implementation lives in
// io/src/stb_image_impl.cpp; this file only calls it). See image_decode.h.
#include "probekit/scene/image_decode.h"

#include <climits>
#include <cstring>
#include <memory>

#include <stb_image.h>

namespace probekit::scene {

EncodedImageFormat detect_image_format(std::span<const std::uint8_t> bytes) {
  static constexpr std::uint8_t kPng[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (bytes.size() >= sizeof(kPng) && std::memcmp(bytes.data(), kPng, sizeof(kPng)) == 0) {
    return EncodedImageFormat::png;
  }
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) return EncodedImageFormat::jpeg;
  return EncodedImageFormat::unknown;
}

Result<ImageRgba8> decode_image_rgba8(std::span<const std::uint8_t> bytes, const std::string& name,
                                      const io::ImageLimits& limits) {
  const EncodedImageFormat format = detect_image_format(bytes);
  if (format == EncodedImageFormat::unknown) {
    return Error{name,
                 {},
                 "unsupported: image is neither PNG nor JPEG (the only formats glTF 2.0 core allows)",
                 ErrorKind::unsupported};
  }
  if (bytes.size() > static_cast<std::size_t>(INT_MAX)) {
    return Error{
        name, {}, "image of " + std::to_string(bytes.size()) + " bytes is too large to decode", ErrorKind::limit};
  }
  const int size = static_cast<int>(bytes.size());
  int width = 0;
  int height = 0;
  int channels = 0;
  if (stbi_info_from_memory(bytes.data(), size, &width, &height, &channels) == 0) {
    return Error{name, {}, std::string("cannot read the image header: ") + stbi_failure_reason()};
  }
  if (width <= 0 || height <= 0) {
    return Error{name, {}, "image has an empty size " + std::to_string(width) + " x " + std::to_string(height)};
  }
  const std::uint64_t pixels = static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
  if (width > limits.max_dimension || height > limits.max_dimension || pixels > limits.max_pixels) {
    return Error{name,
                 {},
                 "image of " + std::to_string(width) + " x " + std::to_string(height) +
                     " pixels exceeds the size limit (" + std::to_string(limits.max_dimension) + " per side, " +
                     std::to_string(limits.max_pixels) + " pixels)",
                 ErrorKind::limit};
  }
  int decoded_width = 0;
  int decoded_height = 0;
  // Owned at once, so that a failed allocation below cannot leak stb's buffer.
  std::unique_ptr<stbi_uc, void (*)(void*)> data(
      stbi_load_from_memory(bytes.data(), size, &decoded_width, &decoded_height, &channels, 4), &stbi_image_free);
  if (data == nullptr) {
    return Error{
        name,
        {},
        std::string(format == EncodedImageFormat::png ? "PNG" : "JPEG") + " decoding failed: " + stbi_failure_reason()};
  }
  if (decoded_width != width || decoded_height != height) {
    return Error{name, {}, "image size changed between header and decoding (corrupt file)"};
  }
  ImageRgba8 image;
  image.width = width;
  image.height = height;
  const std::size_t byte_count = static_cast<std::size_t>(pixels) * 4;
  image.pixels.assign(data.get(), data.get() + byte_count);
  return image;
}

}  // namespace probekit::scene
