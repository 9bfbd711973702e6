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
#include "image_test_util.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/testing/shared_data.h"

namespace probekit::scene {
namespace {

using testing::GltfBuilder;
using testing::Json;
using testing::unit_triangle;

void write_bytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// Creates a symbolic link, or says why not (some file systems and Windows without privileges
// have none); the tests that need one skip then.
bool make_symlink(const std::filesystem::path& target, const std::filesystem::path& link) {
  std::error_code ec;
  std::filesystem::create_symlink(target, link, ec);
  return !ec;
}

// A scene folder `scene/` holding scene.gltf, whose buffer is `tri.bin` and whose one textured
// material reads `tex.png`; `outside/` beside it holds the real files when links lead out.
struct LinkedScene {
  probekit::testing::ScratchDir dir{"probekit-gltf-links"};
  std::filesystem::path scene = dir / "scene";
  std::filesystem::path outside = dir / "outside";
  GltfBuilder builder;

  LinkedScene() {
    std::filesystem::create_directories(scene);
    std::filesystem::create_directories(outside);
    builder.json["images"] = Json::array({{{"uri", "tex.png"}}});
    builder.json["textures"] = Json::array({{{"source", 0}}});
    builder.json["materials"] = Json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    const int uvs = builder.add_floats({0.25f, 0.25f, 0.75f, 0.25f, 0.25f, 0.75f}, 2);
    builder.add_mesh(
        {{"attributes", {{"POSITION", builder.add_floats(unit_triangle(), 3)}, {"TEXCOORD_0", uvs}}}, {"material", 0}});
    builder.add_node({{"mesh", 0}});
    write_bytes(scene / "scene.gltf", builder.gltf_external("tri.bin"));
  }
  std::vector<std::uint8_t> png() const { return testing::encode_png_rgba(1, 1, {10, 20, 30, 255}); }
};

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

// A buffer or an image URI that is a link inside the scene's folder to a file outside it is
// refused, naming the element and where the link leads; every textual escape already was.
TEST(GltfSpecialFiles, LinksOutOfTheSceneFolderAreRefused) {
  for (const std::string linked : {"tri.bin", "tex.png"}) {
    LinkedScene s;
    write_bytes(s.outside / "tri.bin", s.builder.bin);
    write_bytes(s.outside / "tex.png", s.png());
    for (const std::string name : {"tri.bin", "tex.png"}) {
      if (name == linked) {
        if (!make_symlink(s.outside / name, s.scene / name)) GTEST_SKIP() << "no symbolic links here";
      } else {
        std::filesystem::copy_file(s.outside / name, s.scene / name);
      }
    }
    auto r = import_gltf(s.scene / "scene.gltf");
    ASSERT_FALSE(r.ok()) << linked << " through a link out of the folder was read";
    EXPECT_EQ(r.error().element, linked == "tri.bin" ? "buffers[0].uri" : "images[0].uri") << r.error().to_string();
    EXPECT_NE(r.error().message.find("outside the glTF file's folder"), std::string::npos) << r.error().to_string();
    EXPECT_EQ(r.error().kind, ErrorKind::malformed);

    // Allowed explicitly, the same link is followed.
    ImportOptions allow;
    allow.allow_paths_outside_folder = true;
    EXPECT_TRUE(import_gltf(s.scene / "scene.gltf", allow).ok()) << linked;
  }
}

// A link within the folder (also through a linked subfolder) reads as usual, and so does a scene
// whose folder is itself reached through links: the file's place is compared with the
// folder's, both resolved.
TEST(GltfSpecialFiles, LinksInsideTheSceneFolderAndLinkedSceneFoldersRead) {
  LinkedScene s;
  std::filesystem::create_directories(s.scene / "data");
  write_bytes(s.scene / "data" / "real.bin", s.builder.bin);
  write_bytes(s.scene / "real.png", s.png());
  if (!make_symlink("data/real.bin", s.scene / "tri.bin") || !make_symlink("real.png", s.scene / "tex.png")) {
    GTEST_SKIP() << "no symbolic links here";
  }
  auto direct = import_gltf(s.scene / "scene.gltf");
  ASSERT_TRUE(direct.ok()) << direct.error().to_string();
  EXPECT_EQ(direct->textures.size(), 1u);

  ASSERT_TRUE(make_symlink(s.scene, s.dir / "linked-scene"));
  auto linked = import_gltf(s.dir / "linked-scene" / "scene.gltf");
  EXPECT_TRUE(linked.ok()) << linked.error().to_string();
  // The folder given relative to the working directory, through the link.
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(s.dir.path());
  auto relative = import_gltf(std::filesystem::path("linked-scene") / "scene.gltf");
  std::filesystem::current_path(cwd);
  EXPECT_TRUE(relative.ok()) << relative.error().to_string();
}

}  // namespace
}  // namespace probekit::scene
