// Data URIs: a buffer or image embedded in the glTF is bounded by ImportOptions'
// max_data_uri_bytes before it is decoded, and a large one is decoded once, by the importer,
// with a few copies at most (tinygltf's own decoding held about eight bytes for each byte of
// the file).
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "gltf_test_builder.h"
#include "image_test_util.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/testing/sanitizers.h"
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

// A line of /proc/self/status ("VmRSS", "VmHWM") in bytes.
long status_bytes(const std::string& key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::stol(line.substr(key.size() + 1)) * 1024L;
  }
  return -1;
}

// The import a memory test measures, run alone in a fresh process of this program (started by
// import_peak_in_fresh_process; skipped in an ordinary run). It writes how far its resident
// memory rose above what it held before the import to the file the parent named.
TEST(GltfDataUriChild, Import) {
  const char* path = std::getenv("PROBEKIT_TEST_IMPORT");
  const char* report = std::getenv("PROBEKIT_TEST_PEAK_FILE");
  if (path == nullptr || report == nullptr) GTEST_SKIP() << "run by the memory tests of GltfDataUri";
  std::ofstream("/proc/self/clear_refs") << "5";  // resets VmHWM to the present size
  const long before = status_bytes("VmRSS");
  auto r = import_gltf(path);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  std::ofstream(report) << status_bytes("VmHWM") - before;
}

// How much memory importing `path` takes in a fresh process of this test program: the
// process's own peak over its size before the import. Fresh, because a fork would carry this
// process's heap, whose state (glibc raises its mmap threshold after large blocks are freed)
// changes the peak.
long import_peak_in_fresh_process(const std::filesystem::path& path) {
  const std::filesystem::path report = path.string() + ".peak";
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);  // its own test report is not this one's
    setenv("PROBEKIT_TEST_IMPORT", path.c_str(), 1);
    setenv("PROBEKIT_TEST_PEAK_FILE", report.c_str(), 1);
    char filter[] = "--gtest_filter=GltfDataUriChild.Import";
    char self[] = "/proc/self/exe";
    char* argv[] = {self, filter, nullptr};
    execv(self, argv);
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  long peak = -1;
  std::ifstream(report) >> peak;
  EXPECT_GT(peak, 0);
  return peak;
}

// A 64 MiB buffer as a data URI (an 85 MiB file) imports with a peak of about four times the
// file (the file, the parsed text, the decoded bytes and the model's copy): 342 MiB, where
// tinygltf's decoding took 548 MiB (6.4 times).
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
  const long peak = import_peak_in_fresh_process(dir / "big.gltf");
  const double ratio = static_cast<double>(peak) / static_cast<double>(file_size);
  std::printf("import of a %.0f MiB file: peak %.0f MiB above the process before it (%.2f x the file)\n",
              static_cast<double>(file_size) / (1 << 20), static_cast<double>(peak) / (1 << 20), ratio);
  if (probekit::testing::kAddressSanitizer) GTEST_SKIP() << probekit::testing::kPeakMemoryUnderAsan;
  EXPECT_LT(ratio, 5.0);
}

// The same for an image: a 16 MiB PNG of noise (it does not compress) as a data URI, decoded
// once by the scene build: 92 MiB for the 21 MiB file, where tinygltf's decoding and the copy
// of its result took 154 MiB (7.2 times).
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
  const long peak = import_peak_in_fresh_process(dir / "image.gltf");
  const double ratio = static_cast<double>(peak) / static_cast<double>(file_size);
  std::printf("import of a %.0f MiB file with one image: peak %.0f MiB above the process before it (%.2f x the file)\n",
              static_cast<double>(file_size) / (1 << 20), static_cast<double>(peak) / (1 << 20), ratio);
  if (probekit::testing::kAddressSanitizer) GTEST_SKIP() << probekit::testing::kPeakMemoryUnderAsan;
  EXPECT_LT(ratio, 5.0);
}

}  // namespace
}  // namespace probekit::scene
