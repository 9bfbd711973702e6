// A minimal binary glTF for the fuzz targets: one textured triangle whose base-colour image is
// the given bytes, stored in the BIN chunk (no base64 on the way), or a GLB around any JSON and
// BIN chunk.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

namespace probekit::fuzz {

inline void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

// The GLB container: header, JSON chunk (space padded), BIN chunk (zero padded) when not empty.
inline std::vector<std::uint8_t> glb(std::string json, std::span<const std::uint8_t> bin) {
  while (json.size() % 4 != 0) json += ' ';
  const std::size_t bin_padded = (bin.size() + 3) / 4 * 4;
  const std::size_t total = 12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin_padded);
  std::vector<std::uint8_t> out;
  out.reserve(total);
  put_u32(out, 0x46546C67u);  // "glTF"
  put_u32(out, 2);
  put_u32(out, static_cast<std::uint32_t>(total));
  put_u32(out, static_cast<std::uint32_t>(json.size()));
  put_u32(out, 0x4E4F534Au);  // "JSON"
  out.insert(out.end(), json.begin(), json.end());
  if (!bin.empty()) {
    put_u32(out, static_cast<std::uint32_t>(bin_padded));
    put_u32(out, 0x004E4942u);  // "BIN\0"
    out.insert(out.end(), bin.begin(), bin.end());
    out.resize(total, 0);
  }
  return out;
}

// One triangle with TEXCOORD_0 and a material whose base-colour texture is `image`.
inline std::vector<std::uint8_t> textured_triangle_glb(std::span<const std::uint8_t> image, const char* mime_type) {
  const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const float uvs[6] = {0, 0, 1, 0, 0, 1};
  std::vector<std::uint8_t> bin(sizeof positions + sizeof uvs);
  std::memcpy(bin.data(), positions, sizeof positions);
  std::memcpy(bin.data() + sizeof positions, uvs, sizeof uvs);
  bin.insert(bin.end(), image.begin(), image.end());
  const std::string json =
      std::string(R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)") +
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"material":0}]}],)" +
      R"("materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],)" +
      R"("textures":[{"source":0}],"images":[{"bufferView":2,"mimeType":")" + mime_type + R"("}],)" +
      R"("buffers":[{"byteLength":)" + std::to_string(bin.size()) + "}]," +
      R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":24},)" +
      R"({"buffer":0,"byteOffset":60,"byteLength":)" + std::to_string(image.size()) + "}]," +
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)" +
      R"({"bufferView":1,"componentType":5126,"count":3,"type":"VEC2"}]})";
  return glb(json, bin);
}

}  // namespace probekit::fuzz
