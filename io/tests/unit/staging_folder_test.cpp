// StagingFolder: outputs appear in the output folder together on publish() and not at all
// otherwise; staging folders of dead runs are removed by the next run, those of live runs kept.
#include "probekit/io/staging_folder.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "probekit/runtime/format/file_io.h"
#include "probekit/testing/dead_pid.h"
#include "probekit/testing/shared_data.h"

namespace probekit::io {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string read_text(const fs::path& path) { return probekit::testing::read_file_text(path); }

int entry_count(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(StagingFolder, PublishMovesEverythingIntoPlace) {
  probekit::testing::ScratchDir dir("probekit-staging");
  const fs::path out = dir / "out";
  fs::create_directories(out / "sub");
  write_text(out / "a.txt", "old a");
  write_text(out / "sub" / "old.txt", "old");
  write_text(out / "kept.txt", "not an output of this run");
  auto staging = StagingFolder::create(out);
  ASSERT_TRUE(staging.ok()) << staging.error().to_string();
  EXPECT_EQ(staging->path().parent_path(), out);
  EXPECT_EQ(staging->path().filename().string().rfind(kStagingFolderPrefix, 0), 0u);
  write_text(staging->path() / "a.txt", "new a");
  write_text(staging->path() / "b.txt", "new b");
  fs::create_directories(staging->path() / "sub");
  write_text(staging->path() / "sub" / "new.txt", "new");
  EXPECT_EQ(read_text(out / "a.txt"), "old a") << "nothing moves before publish()";
  ASSERT_TRUE(staging->publish().ok());
  EXPECT_EQ(read_text(out / "a.txt"), "new a");
  EXPECT_EQ(read_text(out / "b.txt"), "new b");
  EXPECT_EQ(read_text(out / "sub" / "new.txt"), "new");
  EXPECT_FALSE(fs::exists(out / "sub" / "old.txt")) << "a staged folder replaces the folder of its name";
  EXPECT_EQ(read_text(out / "kept.txt"), "not an output of this run");
  EXPECT_EQ(entry_count(out), 4);  // a.txt, b.txt, sub, kept.txt: no staging folder left
}

TEST(StagingFolder, AnUnpublishedFolderLeavesTheOutputFolderAsItWas) {
  probekit::testing::ScratchDir dir("probekit-staging");
  const fs::path fresh = dir / "fresh" / "out";
  {
    auto staging = StagingFolder::create(fresh);
    ASSERT_TRUE(staging.ok());
    write_text(staging->path() / "index.html", "half a report");
  }
  EXPECT_FALSE(fs::exists(fresh)) << "the output folder it created is removed again";
  const fs::path earlier = dir / "earlier";
  fs::create_directories(earlier);
  write_text(earlier / "index.html", "the last complete report");
  {
    auto staging = StagingFolder::create(earlier);
    ASSERT_TRUE(staging.ok());
    write_text(staging->path() / "index.html", "half a report");
  }
  EXPECT_EQ(read_text(earlier / "index.html"), "the last complete report");
  EXPECT_EQ(entry_count(earlier), 1);
}

TEST(StagingFolder, StagingFoldersOfDeadRunsAreRemovedAndLiveOnesKept) {
  probekit::testing::ScratchDir dir("probekit-staging");
  const fs::path out = dir / "out";
  const fs::path dead = out / (kStagingFolderPrefix + process_mark(probekit::testing::dead_pid()));
  const fs::path live = out / (kStagingFolderPrefix + process_mark(getppid()));
  const fs::path elsewhere = out / (std::string(kStagingFolderPrefix) + "another_host-" +
                                    std::to_string(probekit::testing::dead_pid()));
  fs::create_directories(dead);
  fs::create_directories(live);
  fs::create_directories(elsewhere);
  write_text(dead / "index.html", "left by a killed run");
  auto staging = StagingFolder::create(out);
  ASSERT_TRUE(staging.ok());
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live)) << "another run may still be writing it";
  EXPECT_TRUE(fs::exists(elsewhere)) << "a run on another machine sharing the folder is not ours to judge";
}

TEST(StagingFolder, AnOutputPathThatIsAFileIsAnIoError) {
  probekit::testing::ScratchDir dir("probekit-staging");
  write_text(dir / "taken", "a file");
  auto staging = StagingFolder::create(dir / "taken");
  ASSERT_FALSE(staging.ok());
  EXPECT_EQ(staging.error().kind, ErrorKind::io);
  EXPECT_EQ(staging.error().file, (dir / "taken").string());
  EXPECT_EQ(read_text(dir / "taken"), "a file");
}

}  // namespace
}  // namespace probekit::io
