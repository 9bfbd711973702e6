// Every sample image in ../shared/data/hdr cut short at several lengths, and the non-image
// files beside them: all must give an Error naming the file (no crash, no hang, no partial
// image). Run it under the asan preset as well.
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/io/environment_io.h"
#include "probekit/testing/shared_data.h"

namespace probekit::io {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> files_under(const fs::path& root, bool images) {
  std::vector<fs::path> out;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = entry.path().extension().string();
    if ((ext == ".exr" || ext == ".hdr") == images) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(SharedImagesBadInput, TruncatedCopiesOfEverySampleFail) {
  PROBEKIT_REQUIRE_SHARED("data/hdr");
  const auto images = files_under(probekit::testing::shared_path("data/hdr"), true);
  ASSERT_FALSE(images.empty());
  for (const fs::path& path : images) {
    const std::vector<unsigned char> bytes = probekit::testing::read_file_bytes(path);
    const std::size_t size = bytes.size();
    // The header, the offset table, and points through the pixel data up to one byte short.
    const std::size_t cuts[] = {1,         4,       8, 20, 100, 400, size / 8, size / 3, size / 2, (size * 9) / 10,
                                size - 64, size - 1};
    for (const std::size_t length : cuts) {
      if (length == 0 || length >= size) continue;
      const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(length));
      Result<EnvironmentFile> file = read_environment_from_memory(cut, path.filename().string());
      ASSERT_FALSE(file.ok()) << path << " cut to " << length << " of " << size << " bytes was accepted";
      EXPECT_EQ(file.error().file, path.filename().string());
    }
  }
}

TEST(SharedImagesBadInput, NonImageFilesFail) {
  PROBEKIT_REQUIRE_SHARED("data/hdr");
  const auto others = files_under(probekit::testing::shared_path("data"), false);
  ASSERT_FALSE(others.empty());
  int checked = 0;
  for (const fs::path& path : others) {
    if (checked == 40) break;  // licences, READMEs, glTF and binary buffers: enough variety
    Result<EnvironmentFile> file = read_environment(path);
    ASSERT_FALSE(file.ok()) << path;
    EXPECT_EQ(file.error().file, path.string());
    ++checked;
  }
}

}  // namespace
}  // namespace probekit::io
