// Radiance RGBE (.hdr, .pic) images: the header read by stb_image 2.27 (Debian libstb-dev),
// the pixels decoded here exactly as stb_image's stbi_loadf would, straight into the image.
//
// Decoding: a pixel (m_r, m_g, m_b, e) becomes m * 2^(e - 136), and 0
// when e = 0 (so three.js's RGBELoader gives exactly 256/255 of these values, and Radiance's
// own (m + 0.5) * 2^(e - 136) differs by half a mantissa step). Both the flat and the
// run-length-encoded scanline forms are read; the orientation must be "-Y H +X W" (the usual
// one), rows come out top to bottom.
//
// Safe on untrusted data: the header's size is checked against ImageLimits and against the least
// pixel data that could hold it (4 bytes a texel flat; 4 bytes a row plus a 2-byte run per 127
// texels and component run-length encoded) before the pixel data is walked; the walk finds
// any truncation or bad run before the image is allocated; any failure is an Error naming the
// file. Peak memory is the file plus one float image (12 bytes a texel).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "probekit/io/image.h"
#include "probekit/runtime/core/error.h"

namespace probekit::io {

// True when bytes start with a Radiance signature ("#?RADIANCE" or "#?RGBE").
bool is_radiance_hdr(std::span<const std::uint8_t> bytes);

// Decodes a Radiance image held in memory. name is used in error messages only.
Result<ImageRgb> read_hdr_from_memory(std::span<const std::uint8_t> bytes, const std::string& name,
                                      const ImageLimits& limits = {});

// Reads a whole file and decodes it with read_hdr_from_memory.
Result<ImageRgb> read_hdr(const std::filesystem::path& path, const ImageLimits& limits = {});

}  // namespace probekit::io
