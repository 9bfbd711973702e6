// Binary glTF container parsing (glTF 2.0 section 4.4); see glb.h for the checks and why.
#include "glb.h"

#include <string>

#include "probekit/runtime/core/bytes.h"

namespace probekit::scene::detail {
namespace {

std::uint32_t read_u32_le(std::span<const std::uint8_t> bytes, std::size_t offset) {
  return load_le<std::uint32_t>(bytes.data() + offset);
}

std::string chunk_name(std::size_t index) { return "GLB chunk " + std::to_string(index); }

}  // namespace

bool is_glb(std::span<const std::uint8_t> bytes) { return bytes.size() >= 4 && read_u32_le(bytes, 0) == kGlbMagic; }

Result<GlbChunks> parse_glb(std::span<const std::uint8_t> bytes, const std::string& file) {
  constexpr std::size_t kHeaderSize = 12;
  constexpr std::size_t kChunkHeaderSize = 8;
  if (bytes.size() < kHeaderSize) {
    return Error{file, "GLB header",
                 "file is " + std::to_string(bytes.size()) + " bytes, shorter than the 12-byte GLB header"};
  }
  if (!is_glb(bytes)) return Error{file, "GLB header", "not a GLB file (magic is not \"glTF\")"};
  const std::uint32_t version = read_u32_le(bytes, 4);
  if (version != 2) {
    return Error{file, "GLB header",
                 "unsupported: GLB version " + std::to_string(version) + " (only version 2 is supported)",
                 ErrorKind::unsupported};
  }
  const std::uint32_t length = read_u32_le(bytes, 8);
  if (length < bytes.size()) {
    return Error{file, "GLB header",
                 "header says the file is " + std::to_string(length) + " bytes but it has " +
                     std::to_string(bytes.size()) + " (trailing data)"};
  }
  if (length > bytes.size()) {
    return Error{file, "GLB header",
                 "header says the file is " + std::to_string(length) + " bytes but only " +
                     std::to_string(bytes.size()) + " are present (truncated)"};
  }
  if (length % 4 != 0) {
    return Error{file, "GLB header", "total length " + std::to_string(length) + " is not a multiple of 4"};
  }

  GlbChunks out;
  std::size_t offset = kHeaderSize;
  std::size_t index = 0;
  while (offset < length) {
    if (!range_fits(offset, kChunkHeaderSize, length)) {
      return Error{file, chunk_name(index),
                   "chunk header at byte " + std::to_string(offset) + " is cut off by the end of the file"};
    }
    const std::uint32_t chunk_length = read_u32_le(bytes, offset);
    const std::uint32_t chunk_type = read_u32_le(bytes, offset + 4);
    const std::size_t data_offset = offset + kChunkHeaderSize;
    auto data = checked_subspan(bytes.first(length), data_offset, chunk_length);
    if (!data) {
      return Error{file, chunk_name(index),
                   "chunk of " + std::to_string(chunk_length) + " bytes at byte " + std::to_string(data_offset) +
                       " runs past the end of the file"};
    }
    if (chunk_length % 4 != 0) {
      return Error{
          file, chunk_name(index),
          "chunk length " + std::to_string(chunk_length) + " is not a multiple of 4 (chunks must be 4-byte aligned)"};
    }
    if (index == 0) {
      if (chunk_type != kGlbChunkJson) return Error{file, chunk_name(index), "the first chunk is not a JSON chunk"};
      if (chunk_length == 0) return Error{file, chunk_name(index), "the JSON chunk is empty"};
      out.json = *data;
    } else if (chunk_type == kGlbChunkJson) {
      return Error{file, chunk_name(index), "a second JSON chunk"};
    } else if (chunk_type == kGlbChunkBin) {
      if (index != 1) return Error{file, chunk_name(index), "the BIN chunk must directly follow the JSON chunk"};
      out.bin = *data;
      if (chunk_length < 4) out.tinygltf_layout = false;
    } else if (index == 1) {
      // An unknown chunk type is skipped (as the specification requires), but tinygltf would
      // take the second chunk for BIN and refuse it.
      out.tinygltf_layout = false;
    }
    offset = data_offset + chunk_length;
    ++index;
  }
  if (index == 0) return Error{file, "GLB header", "the file has no JSON chunk"};
  return out;
}

}  // namespace probekit::scene::detail
