// Publishing over a target that is not a regular file (publish.h): a FIFO or a device node where
// an output goes is refused, left as it is, and the outputs already put in place are undone.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "probekit/bake/publish.h"
#include "probekit/testing/shared_data.h"

namespace probekit::bake {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) { return ::probekit::testing::read_file_text(p); }

TEST(PublishSpecialTargets, AFifoTargetIsRefusedAndTheCommitUndone) {
  ::probekit::testing::ScratchDir dir("probekit-publish-special");
  std::ofstream(dir / "w.probes") << "old world";
  ASSERT_EQ(mkfifo((dir / "w.bake.json").c_str(), 0600), 0);
  Publication p("w");
  ASSERT_TRUE(p.stage_text(dir / "w.probes", "new world").ok());
  ASSERT_TRUE(p.stage_text(dir / "w.bake.json", "new log").ok());
  const Status s = p.commit();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().kind, ErrorKind::io);
  EXPECT_EQ(s.error().file, (dir / "w.bake.json").string());
  EXPECT_TRUE(fs::is_fifo(dir / "w.bake.json"));    // not replaced by a regular file
  EXPECT_EQ(slurp(dir / "w.probes"), "old world");  // the world put in place first was undone
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 2u);  // no staging folder left
}

}  // namespace
}  // namespace probekit::bake
