// The binary glTF container (GLB, glTF 2.0 section 4.4): a 12-byte header, a JSON chunk, an
// optional BIN chunk, and chunks of unknown types that readers must skip.
//
// parse_glb checks the whole container before any byte of it is used: magic, version 2, the
// declared total length against the bytes present (shorter is truncation, longer is trailing
// garbage), every chunk header and chunk end inside the declared length, 4-byte alignment of
// every chunk, the JSON chunk first and non-empty, at most one BIN chunk and only in second
// place. tinygltf's own GLB checks let an 8-byte over-read through (the BIN chunk header is not
// counted against the length), which is why the importer never hands it an unchecked GLB.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "probekit/runtime/core/error.h"

namespace probekit::scene::detail {

inline constexpr std::uint32_t kGlbMagic = 0x46546C67u;      // "glTF"
inline constexpr std::uint32_t kGlbChunkJson = 0x4E4F534Au;  // "JSON"
inline constexpr std::uint32_t kGlbChunkBin = 0x004E4942u;   // "BIN\0"

struct GlbChunks {
  std::span<const std::uint8_t> json;
  std::optional<std::span<const std::uint8_t>> bin;  // absent when the file has no BIN chunk
  // True when the file is laid out exactly as tinygltf expects (JSON, then BIN of 4 bytes or
  // more, or JSON alone), so it can be given the original bytes without a rebuilt copy.
  bool tinygltf_layout = true;
};

// True when bytes start with the GLB magic "glTF".
bool is_glb(std::span<const std::uint8_t> bytes);

// Splits a GLB into its chunks. `file` goes into the Error; elements are "GLB header",
// "GLB chunk 1" and so on.
Result<GlbChunks> parse_glb(std::span<const std::uint8_t> bytes, const std::string& file);

}  // namespace probekit::scene::detail
