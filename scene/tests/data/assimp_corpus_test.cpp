// The bad-input corpus: every glTF file in Debian's assimp-testmodels package (many of them
// deliberately broken: wrong types, out-of-range indices, recursive nodes, missing buffers,
// infinite vertices, glTF 1.0; the Draco sample now imports). Each must import or fail with an Error that names the
// file and says what is wrong; none may crash (the asan preset runs this under ASan). For the
// files whose defect is known, the test also checks that the message is about that defect.
// Skips when the package is not installed.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/scene/gltf_import.h"

namespace probekit::scene {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = "/usr/share/assimp/models";

std::vector<fs::path> corpus_files(const fs::path& folder) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return out;
  for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const std::string ext = it->path().extension().string();
    if (it->is_regular_file() && (ext == ".gltf" || ext == ".glb")) out.push_back(it->path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string corpus_name(const fs::path& p) { return fs::relative(p, kCorpus).generic_string(); }

TEST(AssimpCorpus, EveryGltf2FileImportsOrFailsCleanly) {
  const auto files = corpus_files(kCorpus / "glTF2");
  if (files.empty())
    GTEST_SKIP() << "Debian package assimp-testmodels is not installed (" << kCorpus << "/glTF2 is missing)";
  // Files whose defect is known: a fragment the error (element: message) must contain.
  const std::map<std::string, std::string> known = {
      {"glTF2/IndexOutOfRange/IndexOutOfRange.gltf", "out of range"},
      {"glTF2/IndexOutOfRange/AllIndicesOutOfRange.gltf", "out of range"},
      {"glTF2/MissingBin/BoxTextured.gltf", "buffers[0].uri: cannot read"},
      {"glTF2/RecursiveNodes/RecursiveNodes.gltf", "cycle"},
      {"glTF2/wrongTypes/badArray.gltf", "meshes[0].primitives: expected an array"},
      {"glTF2/wrongTypes/badString.gltf", "scenes[0].name: expected a string"},
  };
  std::size_t imported = 0;
  std::size_t refused = 0;
  for (const fs::path& file : files) {
    for (const bool strict : {true, false}) {
      ImportOptions options;
      options.strict = strict;
      auto scene = import_gltf(file, options);
      if (scene.ok()) {
        auto valid = validate_scene(*scene);
        EXPECT_TRUE(valid.ok()) << file << ": " << valid.error().to_string();
        if (strict) ++imported;
        if (strict) {
          std::cout << "  ok       " << corpus_name(file) << ": " << scene->meshes.size() << " meshes, "
                    << scene->triangle_count() << " triangles, " << scene->report.warning_count() << " warnings\n";
        }
        continue;
      }
      const Error& e = scene.error();
      EXPECT_EQ(e.file, file.string());
      EXPECT_FALSE(e.message.empty()) << file;
      EXPECT_EQ(e.message.find('\n'), std::string::npos) << "one line per error: " << e.to_string();
      if (strict) {
        ++refused;
        std::cout << "  refused  " << corpus_name(file) << ": " << (e.element.empty() ? "" : e.element + ": ")
                  << e.message << "\n";
        if (auto it = known.find(corpus_name(file)); it != known.end()) {
          EXPECT_NE((e.element + ": " + e.message).find(it->second), std::string::npos) << e.to_string();
        }
      }
    }
  }
  for (const auto& [name, fragment] : known) {
    EXPECT_TRUE(std::any_of(files.begin(), files.end(), [&](const fs::path& f) { return corpus_name(f) == name; }))
        << name << " is missing from the corpus";
  }
  std::cout << "  " << files.size() << " files: " << imported << " imported, " << refused << " refused\n";
  EXPECT_GT(imported, 0u);
  EXPECT_GT(refused, 0u);
}

TEST(AssimpCorpus, GltfVersion1FilesAreRefusedAsUnsupported) {
  const auto files = corpus_files(kCorpus / "glTF");
  if (files.empty())
    GTEST_SKIP() << "Debian package assimp-testmodels is not installed (" << kCorpus << "/glTF is missing)";
  for (const fs::path& file : files) {
    auto scene = import_gltf(file);
    ASSERT_FALSE(scene.ok()) << file;
    EXPECT_EQ(scene.error().file, file.string());
    // glTF 1.0 files say "version": "1.0" or 1, or leave the asset out (then the message asks
    // whether this is a glTF 2.0 file).
    EXPECT_TRUE(is_unsupported(scene.error()) || scene.error().message.find("glTF 2.0") != std::string::npos)
        << scene.error().to_string();
  }
}

}  // namespace
}  // namespace probekit::scene
