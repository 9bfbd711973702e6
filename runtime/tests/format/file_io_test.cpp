// read_file and write_file_atomic (format/file_io.h): whole files read once, and only regular
// files: a FIFO, a folder or a device is refused without blocking and without being replaced.
#include "probekit/runtime/format/file_io.h"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "probekit/testing/dead_pid.h"
#include "probekit/testing/shared_data.h"

namespace probekit {
namespace {

namespace fs = std::filesystem;

// read_file's error on another thread, with a time limit: a read that blocks fails the test
// instead of hanging it (the blocked thread is then left behind, detached). nullopt when the
// read succeeded.
std::optional<Error> read_error_within(const std::string& path, std::chrono::seconds limit) {
  struct Outcome {
    std::atomic<bool> done{false};
    std::optional<Error> error;
  };
  auto outcome = std::make_shared<Outcome>();
  std::thread([outcome, path] {
    auto r = read_file(path);
    if (!r.ok()) outcome->error = r.error();
    outcome->done.store(true, std::memory_order_release);
  }).detach();
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!outcome->done.load(std::memory_order_acquire)) {
    if (std::chrono::steady_clock::now() > deadline) {
      ADD_FAILURE() << "read_file(" << path << ") blocked";
      return Error{path, "", "blocked", ErrorKind::internal};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return outcome->error;
}

TEST(ReadFile, ReadsARegularFileWhole) {
  probekit::testing::ScratchDir dir("probekit-file-io");
  std::ofstream(dir / "a.bin", std::ios::binary) << "hello";
  auto bytes = read_file((dir / "a.bin").string());
  ASSERT_TRUE(bytes.ok()) << bytes.error().to_string();
  EXPECT_EQ(std::string(bytes->begin(), bytes->end()), "hello");
  auto capped = read_file((dir / "a.bin").string(), 4);
  ASSERT_FALSE(capped.ok());
  EXPECT_EQ(capped.error().kind, ErrorKind::limit);
}

TEST(ReadFile, RefusesAFifoWithoutBlocking) {
  probekit::testing::ScratchDir dir("probekit-file-io");
  const std::string fifo = (dir / "pipe.bin").string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const auto error = read_error_within(fifo, std::chrono::seconds(10));
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->kind, ErrorKind::io);
  EXPECT_EQ(error->file, fifo);
  EXPECT_NE(error->message.find("FIFO"), std::string::npos) << error->to_string();
}

TEST(ReadFile, RefusesFoldersAndDevices) {
  probekit::testing::ScratchDir dir("probekit-file-io");
  auto folder = read_file(dir.path().string());
  ASSERT_FALSE(folder.ok());
  EXPECT_EQ(folder.error().kind, ErrorKind::io);
  // /dev/zero never ends: a reader that trusted it would read until it ran out of memory.
  if (fs::exists("/dev/zero")) {
    const auto device = read_error_within("/dev/zero", std::chrono::seconds(10));
    ASSERT_TRUE(device.has_value());
    EXPECT_EQ(device->kind, ErrorKind::io);
    EXPECT_NE(device->message.find("device"), std::string::npos) << device->to_string();
  }
  auto missing = read_file((dir / "none").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().kind, ErrorKind::io);
}

// A temporary that a killed writer of this machine left beside its target (named after its
// process) is removed by the next write of that target; one of a live process, of another
// machine or of another target is not.
TEST(WriteFileAtomic, RemovesTheTemporariesOfDeadWriters) {
  ::probekit::testing::ScratchDir dir("probekit-file-io");
  const std::string dead = "w.probes.tmp-" + process_mark(::probekit::testing::dead_pid()) + "-1-0";
  const std::string live = "w.probes.tmp-" + process_mark() + "-1-0";
  const std::string other = "x.probes.tmp-" + process_mark(::probekit::testing::dead_pid()) + "-1-0";
  const std::string elsewhere = "w.probes.tmp-another_host-" + std::to_string(::probekit::testing::dead_pid()) + "-1-0";
  for (const std::string& name : {dead, live, other, elsewhere}) std::ofstream(dir / name) << "half";
  ASSERT_TRUE(write_file_atomic((dir / "w.probes").string(), std::string_view("world")).ok());
  EXPECT_FALSE(fs::exists(dir / dead));
  EXPECT_TRUE(fs::exists(dir / live));
  EXPECT_TRUE(fs::exists(dir / other));
  EXPECT_TRUE(fs::exists(dir / elsewhere));  // another machine's, in a shared folder
  EXPECT_EQ(::probekit::testing::read_file_text(dir / "w.probes"), "world");
}

TEST(WriteFileAtomic, ReplacesOnlyRegularFiles) {
  probekit::testing::ScratchDir dir("probekit-file-io");
  const std::string file = (dir / "out.bin").string();
  ASSERT_TRUE(write_file_atomic(file, std::string_view("one")).ok());
  ASSERT_TRUE(write_file_atomic(file, std::string_view("two")).ok());
  auto back = read_file(file);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(std::string(back->begin(), back->end()), "two");

  const std::string fifo = (dir / "pipe.bin").string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const Status s = write_file_atomic(fifo, std::string_view("data"));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().kind, ErrorKind::io);
  EXPECT_EQ(s.error().file, fifo);
  EXPECT_TRUE(fs::is_fifo(fifo));  // still the FIFO, not a regular file in its place

  fs::create_directories(dir / "folder.bin");
  EXPECT_FALSE(write_file_atomic((dir / "folder.bin").string(), std::string_view("data")).ok());
  EXPECT_TRUE(fs::is_directory(dir / "folder.bin"));
  // A link to a FIFO is followed: refused too.
  fs::create_symlink(fifo, dir / "link.bin");
  EXPECT_FALSE(write_file_atomic((dir / "link.bin").string(), std::string_view("data")).ok());
  EXPECT_TRUE(fs::is_symlink(dir / "link.bin"));
  // Nothing else was left in the folder (no temporaries).
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 4u);  // out.bin, pipe.bin, folder.bin, link.bin
}

}  // namespace
}  // namespace probekit
