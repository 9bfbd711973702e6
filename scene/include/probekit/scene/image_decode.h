// Decoding PNG, JPEG and WebP textures to 8-bit RGBA: PNG and JPEG through stb_image 2.27
// (Debian libstb-dev; the implementation is compiled once, in probekit::io), WebP through libwebp
// 1.2 (Debian libwebp-dev; WebPDecodeRGBA).
//
// glTF 2.0 core allows PNG and JPEG for images; EXT_texture_webp adds WebP (lossy or lossless,
// with or without alpha; animated files are refused as unsupported). The format is recognised
// from the first bytes (the PNG signature, the JPEG SOI marker, "RIFF" .... "WEBP"), never from a
// file name or a mimeType.
// Colour metadata is ignored as glTF requires (PNG gAMA/cHRM/sRGB/iCCP chunks, JPEG and WebP ICC
// profiles): the 8-bit values are returned as stored, and the caller decides how they are
// encoded (base colour and emissive are sRGB, everything else linear). Greyscale and palette
// images are expanded to RGBA, a missing alpha channel becomes 255, 16-bit PNGs are reduced to
// 8 bits (stb_image rounds value * 255 / 65535). Lossy WebP is converted from YUV with libwebp's
// default (fancy) upsampling, as libwebp-based tools do.
//
// Safe on untrusted data: the header's size is checked against io::ImageLimits before the pixel
// buffer is allocated (for WebP from WebPGetFeatures, which reads the VP8/VP8L/VP8X headers),
// JPEG Huffman tables that would overflow stb_image 2.27's tables (more
// than 256 codes) are refused before stb_image reads them, as are PNGs with an empty IDAT chunk
// before their image data (which stb_image 2.27 copies into a null buffer; unsupported), and
// every failure (unknown format, truncated or corrupt data) is an Error
// naming `name` and the decoder's reason. Errors for formats other than PNG, JPEG and WebP are of
// kind unsupported (and begin with "unsupported:"); images over the limits are of kind limit.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "probekit/io/image.h"
#include "probekit/runtime/core/error.h"

namespace probekit::scene {

// An 8-bit RGBA image, rows top to bottom, pixels left to right: width * height * 4 bytes.
struct ImageRgba8 {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;
};

enum class EncodedImageFormat { unknown, png, jpeg, webp };

// Recognises PNG, JPEG and WebP by their first bytes.
EncodedImageFormat detect_image_format(std::span<const std::uint8_t> bytes);

// The size a PNG, JPEG or WebP declares, from its header, after the checks above (format, the stb_image
// 2.27 pitfalls, io::ImageLimits): what decode_image_rgba8 would allocate, known before it does.
struct EncodedImageSize {
  int width = 0;
  int height = 0;
  std::uint64_t rgba8_bytes() const { return std::uint64_t(width) * std::uint64_t(height) * 4; }
};
Result<EncodedImageSize> read_image_size(std::span<const std::uint8_t> bytes, const std::string& name,
                                         const io::ImageLimits& limits = {});

// Decodes a PNG, JPEG or WebP held in memory. name is used in error messages only (as Error::file).
Result<ImageRgba8> decode_image_rgba8(std::span<const std::uint8_t> bytes, const std::string& name,
                                      const io::ImageLimits& limits = {});

}  // namespace probekit::scene
