// Data URIs: a buffer or image embedded in the glTF is bounded by ImportOptions'
// max_data_uri_bytes before it is decoded, and a large one is decoded once, by the importer,
// with a few copies at most (tinygltf's own decoding held about eight bytes for each byte of
// the file).
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "gltf_test_builder.h"
#include "image_test_util.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/testing/shared_data.h"

namespace probekit::scene {
namespace {

using testing::GltfBuilder;
using testing::Json;
using testing::unit_triangle;

// A triangle whose buffer is padded to `bytes`, embedded as a data URI.
GltfBuilder padded_triangle(std::size_t bytes) {
  GltfBuilder b;
  b.add_node({{"mesh", b.add_triangles(unit_triangle())}});
  b.bin.resize(bytes, 7);
  return b;
}

TEST(GltfDataUri, BuffersOverTheLimitAreRefusedBeforeDecoding) {
  ImportOptions options;
  options.max_data_uri_bytes = 4096;
  EXPECT_TRUE(testing::import_bytes(padded_triangle(4096).gltf(), options).ok());
  auto r = testing::import_bytes(padded_triangle(4097).gltf(), options, no_resource_reader(), "big.gltf");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().file, "big.gltf");
  EXPECT_EQ(r.error().element, "buffers[0]");
  EXPECT_EQ(r.error().kind, ErrorKind::limit);
  EXPECT_NE(r.error().message.find("byteLength 4097 is over the limit of 4096 bytes for a data URI"), std::string::npos)
      << r.error().to_string();
}

TEST(GltfDataUri, ImagesOverTheLimitAreRefusedBeforeDecoding) {
  GltfBuilder b;
  b.add_node({{"mesh", b.add_triangles(unit_triangle())}});
  const std::vector<std::uint8_t> png = testing::encode_png_rgba(64, 64, std::vector<std::uint8_t>(64 * 64 * 4, 9));
  b.json["images"] = Json::array({{{"uri", "data:image/png;base64," + testing::base64(png)}}});
  b.json["textures"] = Json::array({{{"source", 0}}});
  b.json["materials"] = Json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  ImportOptions options;
  options.max_data_uri_bytes = png.size() - 1;
  auto r = testing::import_bytes(b.gltf(), options);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().element, "images[0].uri");
  EXPECT_EQ(r.error().kind, ErrorKind::limit);
  options.max_data_uri_bytes = png.size();
  EXPECT_TRUE(testing::import_bytes(b.gltf(), options).ok());
}

// Embedded buffers are decoded by the importer and served to tinygltf like files: the data and
// the placement of every byte are as before, in a .gltf and in a .glb.
TEST(GltfDataUri, EmbeddedBuffersReadAsBefore) {
  GltfBuilder b;
  b.add_node({{"mesh", b.add_triangles({0, 0, 0, 2, 0, 0, 0, 3, 0}, {0, 1, 2})}});
  auto text = testing::import_bytes(b.gltf());
  ASSERT_TRUE(text.ok()) << text.error().to_string();
  auto glb = testing::import_bytes(b.glb(), {}, no_resource_reader(), "t.glb");
  ASSERT_TRUE(glb.ok()) << glb.error().to_string();
  ASSERT_EQ(text->meshes.size(), glb->meshes.size());
  EXPECT_EQ(text->meshes[0].positions, glb->meshes[0].positions);
  EXPECT_EQ(text->meshes[0].indices, glb->meshes[0].indices);

  // A GLB whose second buffer is a data URI: the JSON chunk is rewritten for tinygltf.
  GltfBuilder two = b;
  const std::vector<std::uint8_t> extra = {1, 2, 3, 4};
  two.json["buffers"] =
      Json::array({{{"byteLength", two.bin.size()}},
                   {{"byteLength", 4}, {"uri", "data:application/octet-stream;base64," + testing::base64(extra)}}});
  auto mixed = testing::import_bytes(two.glb(), {}, no_resource_reader(), "two.glb");
  ASSERT_TRUE(mixed.ok()) << mixed.error().to_string();
  EXPECT_EQ(mixed->meshes[0].positions, glb->meshes[0].positions);
}

// Peak memory of an import in a child process (fork, so the test's own allocations do not
// count), in bytes above the process's size when it forked.
long import_peak_in_child(const std::filesystem::path& path) {
  const pid_t pid = fork();
  if (pid == 0) {
    auto r = import_gltf(path);
    _exit(r.ok() ? 0 : 1);
  }
  int status = 0;
  struct rusage usage {};
  wait4(pid, &status, 0, &usage);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  return usage.ru_maxrss * 1024L;
}

long resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}

// A 64 MiB buffer as a data URI (an 85 MiB file) imports with a peak of about three times
// the file (file, parsed text, decoded bytes, the model's copy), not eight.
TEST(GltfDataUri, LargeEmbeddedBuffersCostAFewCopies) {
  constexpr std::size_t kBytes = std::size_t{64} << 20;
  probekit::testing::ScratchDir dir("probekit-gltf-data-uri");
  std::uintmax_t file_size = 0;
  {
    const auto text = padded_triangle(kBytes).gltf();
    std::ofstream(dir / "big.gltf", std::ios::binary)
        .write(reinterpret_cast<const char*>(text.data()), static_cast<std::streamsize>(text.size()));
    file_size = text.size();
  }
  const long before = resident_bytes();
  const long peak = import_peak_in_child(dir / "big.gltf");
  const double ratio = static_cast<double>(peak - before) / static_cast<double>(file_size);
  RecordProperty("peak_over_file_size", std::to_string(ratio));
  std::printf("import of a %.0f MiB file: peak %.0f MiB above the forked process (%.2f x the file)\n",
              static_cast<double>(file_size) / (1 << 20), static_cast<double>(peak - before) / (1 << 20), ratio);
  EXPECT_LT(ratio, 4.0);
}

// The same for an image: a 24 MiB PNG of noise (it does not compress) as a data URI, decoded
// once by the scene build; tinygltf decoded it and it was copied again on the way.
TEST(GltfDataUri, LargeEmbeddedImagesCostAFewCopies) {
  constexpr int kSide = 2048;
  std::vector<std::uint8_t> noise(std::size_t{kSide} * kSide * 4);
  std::uint32_t state = 12345;
  for (std::uint8_t& v : noise) {
    state = state * 1664525u + 1013904223u;
    v = static_cast<std::uint8_t>(state >> 24);
  }
  probekit::testing::ScratchDir dir("probekit-gltf-data-uri");
  std::uintmax_t file_size = 0;
  {
    GltfBuilder b;
    b.json["images"] = Json::array(
        {{{"uri", "data:image/png;base64," + testing::base64(testing::encode_png_rgba(kSide, kSide, noise))}}});
    b.json["textures"] = Json::array({{{"source", 0}}});
    b.json["materials"] = Json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    const int uvs = b.add_floats({0.25f, 0.25f, 0.75f, 0.25f, 0.25f, 0.75f}, 2);
    b.add_mesh(
        {{"attributes", {{"POSITION", b.add_floats(unit_triangle(), 3)}, {"TEXCOORD_0", uvs}}}, {"material", 0}});
    b.add_node({{"mesh", 0}});
    const auto text = b.gltf();
    std::ofstream(dir / "image.gltf", std::ios::binary)
        .write(reinterpret_cast<const char*>(text.data()), static_cast<std::streamsize>(text.size()));
    file_size = text.size();
  }
  noise = {};
  const long before = resident_bytes();
  const long peak = import_peak_in_child(dir / "image.gltf");
  const double ratio = static_cast<double>(peak - before) / static_cast<double>(file_size);
  std::printf("import of a %.0f MiB file with one image: peak %.0f MiB above the forked process (%.2f x the file)\n",
              static_cast<double>(file_size) / (1 << 20), static_cast<double>(peak - before) / (1 << 20), ratio);
  EXPECT_LT(ratio, 4.0);
}

}  // namespace
}  // namespace probekit::scene
