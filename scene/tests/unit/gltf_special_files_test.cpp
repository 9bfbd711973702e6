// glTF files and their resources that are not ordinary files: a FIFO named as a buffer is
// refused at once (it used to block the import), and a file that is neither JSON nor a binary
// glTF is refused from its first bytes.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "gltf_test_builder.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/testing/shared_data.h"

namespace probekit::scene {
namespace {

using testing::GltfBuilder;
using testing::unit_triangle;

// import_gltf's error on another thread, with a time limit, so that an import that blocks fails
// the test instead of hanging it; nullopt when the import succeeded.
std::optional<Error> import_error_within(const std::filesystem::path& path, std::chrono::seconds limit) {
  struct Outcome {
    std::atomic<bool> done{false};
    std::optional<Error> error;
  };
  auto outcome = std::make_shared<Outcome>();
  std::thread([outcome, path] {
    auto r = import_gltf(path);
    if (!r.ok()) outcome->error = r.error();
    outcome->done.store(true, std::memory_order_release);
  }).detach();
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!outcome->done.load(std::memory_order_acquire)) {
    if (std::chrono::steady_clock::now() > deadline) {
      ADD_FAILURE() << "import_gltf(" << path << ") blocked";
      return Error{path.string(), "", "blocked", ErrorKind::internal};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return outcome->error;
}

TEST(GltfSpecialFiles, AFifoAsAnExternalBufferIsRefusedAtOnce) {
  probekit::testing::ScratchDir dir("probekit-gltf-special");
  GltfBuilder b;
  b.add_node({{"mesh", b.add_triangles(unit_triangle())}});
  ASSERT_EQ(mkfifo((dir / "tri.bin").c_str(), 0600), 0);
  const auto text = b.gltf_external("tri.bin");
  std::ofstream(dir / "scene.gltf", std::ios::binary)
      .write(reinterpret_cast<const char*>(text.data()), static_cast<std::streamsize>(text.size()));
  const auto error = import_error_within(dir / "scene.gltf", std::chrono::seconds(20));
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->kind, ErrorKind::io) << error->to_string();
}

TEST(GltfSpecialFiles, AFileThatIsNeitherJsonNorBinaryGltfIsRefusedByItsFirstBytes) {
  probekit::testing::ScratchDir dir("probekit-gltf-special");
  std::ofstream(dir / "image.gltf", std::ios::binary) << "\x89PNG\r\n\x1a\n not a scene";
  auto r = import_gltf(dir / "image.gltf");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().kind, ErrorKind::malformed);
  EXPECT_EQ(r.error().file, (dir / "image.gltf").string());
  // JSON after a byte-order mark and white space still reads.
  GltfBuilder b;
  b.add_node({{"name", "empty"}});
  const auto json = b.gltf();
  std::ofstream out(dir / "bom.gltf", std::ios::binary);
  out << "\xEF\xBB\xBF \n";
  out.write(reinterpret_cast<const char*>(json.data()), static_cast<std::streamsize>(json.size()));
  out.close();
  auto bom = import_gltf(dir / "bom.gltf");
  EXPECT_TRUE(bom.ok()) << bom.error().to_string();
}

}  // namespace
}  // namespace probekit::scene
