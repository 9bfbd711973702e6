// PNG and JPEG decoding to 8-bit RGBA with stb_image (its implementation lives in
// io/src/stb_image_impl.cpp; this file only calls it), and WebP (EXT_texture_webp) with libwebp
// 1.2 (Debian libwebp-dev). See image_decode.h.
#include "probekit/scene/image_decode.h"

#include <climits>
#include <cstring>
#include <memory>
#include <string>

#include <stb_image.h>
#include <webp/decode.h>

namespace probekit::scene {

namespace {

// stb_image 2.27 (Debian's libstb-dev) trusts the code counts of a JPEG Huffman table (a DHT
// segment): counts that sum past 256 make stbi__build_huffman and the loop that reads the
// symbols write past the table's 257- and 256-entry arrays, into the decoder's other tables and
// beyond its allocation (stb_image 2.28 refuses such tables). stbi_info already reads the
// tables before the frame header, so every DHT segment is checked here first, found as stb
// finds it: bytes between segments are skipped up to the next 0xFF, fill bytes are skipped, a
// table is read past its segment's end as stb reads it, and after a scan's header the
// entropy-coded data runs to the next marker that is neither a stuffed zero nor a restart.
// Returns the problem, or an empty string.
std::string check_jpeg_huffman_tables(std::span<const std::uint8_t> b) {
  const std::size_t n = b.size();
  const auto at = [&](std::size_t i) -> std::size_t { return i < n ? b[i] : 0; };  // stb reads 0 past the end
  std::size_t pos = 2;                                                             // after SOI
  while (pos < n) {
    if (b[pos] != 0xFF) {
      ++pos;
      continue;
    }
    while (pos < n && b[pos] == 0xFF) ++pos;
    if (pos >= n) break;
    const std::size_t marker = b[pos++];
    if (marker == 0xD9) break;                                                             // EOI
    if (marker == 0x00 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no length
    const std::size_t length = (at(pos) << 8) | at(pos + 1);
    if (marker == 0xC4) {
      std::size_t p = pos + 2;
      for (std::ptrdiff_t left = static_cast<std::ptrdiff_t>(length) - 2; left > 0;) {
        const std::size_t q = at(p);
        if ((q >> 4) > 1 || (q & 15) > 3) break;  // stb refuses the table before building it
        std::size_t codes = 0;
        for (std::size_t i = 1; i <= 16; ++i) codes += at(p + i);
        if (codes > 256) {
          return "JPEG Huffman table at byte " + std::to_string(p) + " declares " + std::to_string(codes) +
                 " codes (at most 256: corrupt file)";
        }
        p += 17 + codes;
        left -= static_cast<std::ptrdiff_t>(17 + codes);
      }
    }
    pos += length;
    if (marker == 0xDA) {
      while (pos + 1 < n && !(b[pos] == 0xFF && b[pos + 1] != 0x00 && (b[pos + 1] < 0xD0 || b[pos + 1] > 0xD7))) {
        ++pos;
      }
    }
  }
  return {};
}

// stb_image 2.27 copies a zero-length IDAT chunk that comes before any image data into its
// image-data buffer while that is still null (memcpy(NULL, p, 0): undefined behaviour, after
// which a compiler may drop its later "no IDAT" check). Encoders do not write such chunks, so
// such a file is refused as unsupported. The chunks are walked as stb_image walks them, by
// their lengths, up to IEND or the end of the bytes. Returns the problem, or an empty string.
std::string check_png_chunks(std::span<const std::uint8_t> b) {
  const auto be32 = [&](std::size_t i) {
    return (std::uint32_t{b[i]} << 24) | (std::uint32_t{b[i + 1]} << 16) | (std::uint32_t{b[i + 2]} << 8) | b[i + 3];
  };
  bool data_seen = false;
  for (std::size_t pos = 8; b.size() - pos >= 8;) {
    const std::uint32_t length = be32(pos);
    if (std::memcmp(&b[pos + 4], "IEND", 4) == 0) break;
    if (std::memcmp(&b[pos + 4], "IDAT", 4) == 0) {
      if (length == 0 && !data_seen) {
        return "unsupported: PNG with an empty IDAT chunk at byte " + std::to_string(pos) + " before its image data";
      }
      data_seen = data_seen || length > 0;
    }
    const std::uint64_t next = std::uint64_t{pos} + 12 + length;
    if (next > b.size()) break;
    pos = static_cast<std::size_t>(next);
  }
  return {};
}

// The size a WebP's headers declare, and why it cannot be decoded (an empty string when it can).
struct WebpHeader {
  int width = 0;
  int height = 0;
  std::string problem;
  ErrorKind kind = ErrorKind::malformed;
};

WebpHeader read_webp_header(std::span<const std::uint8_t> bytes) {
  WebpHeader out;
  WebPBitstreamFeatures features{};
  const VP8StatusCode status = WebPGetFeatures(bytes.data(), bytes.size(), &features);
  if (status != VP8_STATUS_OK) {
    out.problem = status == VP8_STATUS_NOT_ENOUGH_DATA ? "cannot read the WebP header: the file is truncated"
                                                       : "cannot read the WebP header (corrupt file, libwebp status " +
                                                             std::to_string(static_cast<int>(status)) + ")";
    return out;
  }
  if (features.has_animation != 0) {
    out.problem = "unsupported: animated WebP (a texture has one frame)";
    out.kind = ErrorKind::unsupported;
    return out;
  }
  out.width = features.width;
  out.height = features.height;
  return out;
}

Result<ImageRgba8> decode_webp(std::span<const std::uint8_t> bytes, const std::string& name,
                               const EncodedImageSize& header) {
  int width = 0;
  int height = 0;
  // Owned at once, so that a failed allocation below cannot leak libwebp's buffer.
  std::unique_ptr<std::uint8_t, void (*)(void*)> data(WebPDecodeRGBA(bytes.data(), bytes.size(), &width, &height),
                                                      &WebPFree);
  if (data == nullptr) return Error{name, {}, "WebP decoding failed (corrupt or truncated file)"};
  if (width != header.width || height != header.height) {
    return Error{name, {}, "image size changed between header and decoding (corrupt file)"};
  }
  ImageRgba8 image;
  image.width = width;
  image.height = height;
  image.pixels.assign(data.get(), data.get() + header.rgba8_bytes());
  return image;
}

}  // namespace

EncodedImageFormat detect_image_format(std::span<const std::uint8_t> bytes) {
  static constexpr std::uint8_t kPng[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (bytes.size() >= sizeof(kPng) && std::memcmp(bytes.data(), kPng, sizeof(kPng)) == 0) {
    return EncodedImageFormat::png;
  }
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) return EncodedImageFormat::jpeg;
  if (bytes.size() >= 12 && std::memcmp(bytes.data(), "RIFF", 4) == 0 &&
      std::memcmp(bytes.data() + 8, "WEBP", 4) == 0) {
    return EncodedImageFormat::webp;
  }
  return EncodedImageFormat::unknown;
}

Result<EncodedImageSize> read_image_size(std::span<const std::uint8_t> bytes, const std::string& name,
                                         const io::ImageLimits& limits) {
  const EncodedImageFormat format = detect_image_format(bytes);
  if (format == EncodedImageFormat::unknown) {
    return Error{name,
                 {},
                 "unsupported: image is neither PNG, JPEG nor WebP (glTF 2.0 core allows PNG and JPEG, "
                 "EXT_texture_webp adds WebP)",
                 ErrorKind::unsupported};
  }
  if (bytes.size() > static_cast<std::size_t>(INT_MAX)) {
    return Error{
        name, {}, "image of " + std::to_string(bytes.size()) + " bytes is too large to decode", ErrorKind::limit};
  }
  if (format == EncodedImageFormat::jpeg) {
    if (std::string problem = check_jpeg_huffman_tables(bytes); !problem.empty()) return Error{name, {}, problem};
  }
  if (format == EncodedImageFormat::png) {
    if (std::string problem = check_png_chunks(bytes); !problem.empty()) {
      return Error{name, {}, problem, ErrorKind::unsupported};
    }
  }
  int width = 0;
  int height = 0;
  int channels = 0;
  if (format == EncodedImageFormat::webp) {
    const WebpHeader webp = read_webp_header(bytes);
    if (!webp.problem.empty()) return Error{name, {}, webp.problem, webp.kind};
    width = webp.width;
    height = webp.height;
  } else if (stbi_info_from_memory(bytes.data(), static_cast<int>(bytes.size()), &width, &height, &channels) == 0) {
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
  return EncodedImageSize{width, height};
}

Result<ImageRgba8> decode_image_rgba8(std::span<const std::uint8_t> bytes, const std::string& name,
                                      const io::ImageLimits& limits) {
  const auto header = read_image_size(bytes, name, limits);
  if (!header) return header.error();
  const EncodedImageFormat format = detect_image_format(bytes);
  if (format == EncodedImageFormat::webp) return decode_webp(bytes, name, *header);
  const int size = static_cast<int>(bytes.size());
  const int width = header->width;
  const int height = header->height;
  int channels = 0;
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
  image.pixels.assign(data.get(), data.get() + header->rgba8_bytes());
  return image;
}

}  // namespace probekit::scene
