// Publishing under injected faults (publish.h): a rename, a sync or a link that fails at any
// step of commit() leaves the outputs exactly as they were; a writer that fails at any step of
// staging leaves them as they were too. The faults come from this test program's own rename,
// link and fsync, which stand in for the C library's (the shipped code is not changed for it):
// std::filesystem and the file layer call them through the dynamic linker, which finds the
// program's definitions first. Also: OutputLock keeps a second writer out.
#include "probekit/bake/publish.h"

#include <dlfcn.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/testing/shared_data.h"

namespace {

// Each countdown fails the call that finds it at 0 (then goes negative and fails no more);
// -1: no fault. The counters count every call.
std::atomic<int> g_rename_countdown{-1};
std::atomic<int> g_fsync_countdown{-1};
std::atomic<bool> g_fail_links{false};
std::atomic<int> g_renames{0};
std::atomic<int> g_fsyncs{0};

template <class F>
F real(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

}  // namespace

extern "C" int rename(const char* from, const char* to) {
  static const auto next = real<int (*)(const char*, const char*)>("rename");
  g_renames.fetch_add(1);
  if (g_rename_countdown.fetch_sub(1) == 0) {
    errno = EIO;
    return -1;
  }
  return next(from, to);
}

extern "C" int link(const char* from, const char* to) {
  static const auto next = real<int (*)(const char*, const char*)>("link");
  if (g_fail_links.load()) {
    errno = EPERM;
    return -1;
  }
  return next(from, to);
}

extern "C" int fsync(int fd) {
  static const auto next = real<int (*)(int)>("fsync");
  g_fsyncs.fetch_add(1);
  if (g_fsync_countdown.fetch_sub(1) == 0) {
    errno = EIO;
    return -1;
  }
  return next(fd);
}

namespace probekit::bake {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) { return ::probekit::testing::read_file_text(p); }

// Every file of the folder (hidden ones too) and its bytes.
std::map<std::string, std::string> contents(const fs::path& folder) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(folder)) out[e.path().filename().string()] = slurp(e.path());
  return out;
}

// A bake's set: two maps (the second new), the world and its log.
const std::map<std::string, std::string> kOld = {
    {"w.env0.exr", "old map 0"}, {"w.probes", "old world"}, {"w.bake.json", "old log"}};
const std::map<std::string, std::string> kNew = {
    {"w.env0.exr", "new map 0"}, {"w.env1.exr", "new map 1"}, {"w.probes", "new world"}, {"w.bake.json", "new log"}};

void write_old_set(const fs::path& dir) {
  for (const auto& [name, text] : kOld) ASSERT_TRUE(write_file_atomic(dir / name, text).ok());
}

// Stages the new set in bake order, the writer failing at write `fail_at` (-1: none).
Status stage_new_set(Publication& p, const fs::path& dir, int fail_at = -1) {
  int n = 0;
  for (const char* name : {"w.env0.exr", "w.env1.exr", "w.probes", "w.bake.json"}) {
    const std::string text = kNew.at(name);
    Status s = p.stage(dir / name, [&](const fs::path& staged) -> Status {
      if (n++ == fail_at) return Error{staged.string(), "", "write failed: No space left on device", ErrorKind::io};
      return write_file_atomic(staged, text);
    });
    if (!s.ok()) return s;
  }
  return Ok{};
}

// Counts the renames and syncs of a commit that succeeds.
std::pair<int, int> calls_of_a_commit() {
  ::probekit::testing::ScratchDir dir("probekit-publish-faults");
  write_old_set(dir.path());
  Publication p("w");
  EXPECT_TRUE(stage_new_set(p, dir.path()).ok());
  g_renames = 0;
  g_fsyncs = 0;
  EXPECT_TRUE(p.commit().ok());
  EXPECT_EQ(contents(dir.path()), kNew);
  return {g_renames.load(), g_fsyncs.load()};
}

TEST(PublishFaults, ARenameFailingAtAnyStepLeavesTheOldSet) {
  const int renames = calls_of_a_commit().first;
  ASSERT_GE(renames, 4);  // one a target at least
  for (const bool links_fail : {false, true}) {  // the previous files kept by link, or by copy
    for (int k = 0; k < renames; ++k) {
      ::probekit::testing::ScratchDir dir("probekit-publish-faults");
      write_old_set(dir.path());
      Publication p("w");
      ASSERT_TRUE(stage_new_set(p, dir.path()).ok());
      g_fail_links = links_fail;
      g_rename_countdown = k;
      const Status s = p.commit();
      g_rename_countdown = -1;
      g_fail_links = false;
      ASSERT_FALSE(s.ok()) << "rename " << k;
      EXPECT_EQ(s.error().kind, ErrorKind::io);
      EXPECT_EQ(contents(dir.path()), kOld) << "rename " << k << (links_fail ? ", links failing" : "");
    }
  }
}

TEST(PublishFaults, ASyncFailingAtAnyStepLeavesTheOldSet) {
  const int syncs = calls_of_a_commit().second;
  ASSERT_GE(syncs, 5);  // the four staged files and the folder
  for (int k = 0; k < syncs; ++k) {
    ::probekit::testing::ScratchDir dir("probekit-publish-faults");
    write_old_set(dir.path());
    Publication p("w");
    ASSERT_TRUE(stage_new_set(p, dir.path()).ok());
    g_fsync_countdown = k;
    const Status s = p.commit();
    g_fsync_countdown = -1;
    ASSERT_FALSE(s.ok()) << "fsync " << k;
    EXPECT_NE(s.error().message.find("sync"), std::string::npos) << s.error().message;
    EXPECT_EQ(contents(dir.path()), kOld) << "fsync " << k;
  }
}

TEST(PublishFaults, AWriteFailingAtAnyStepOfStagingLeavesTheOldSet) {
  for (int k = 0; k < 4; ++k) {
    ::probekit::testing::ScratchDir dir("probekit-publish-faults");
    write_old_set(dir.path());
    {
      Publication p("w");
      const Status s = stage_new_set(p, dir.path(), k);
      ASSERT_FALSE(s.ok());
      EXPECT_EQ(s.error().kind, ErrorKind::io);
    }  // the bake gives up: the publication is dropped uncommitted
    EXPECT_EQ(contents(dir.path()), kOld) << "write " << k;
  }
}

TEST(PublishFaults, ASecondWriterOfOneOutputIsKeptOutUntilTheFirstEnds) {
  ::probekit::testing::ScratchDir dir("probekit-publish-faults");
  const fs::path world = dir / "w.probes";
  {
    auto first = OutputLock::acquire(world);
    ASSERT_TRUE(first.ok()) << first.error().to_string();
    // flock is held by an open file description, so a second open in this process is refused
    // as another process's would be.
    auto second = OutputLock::acquire(world);
    ASSERT_FALSE(second.ok());
    EXPECT_EQ(second.error().kind, ErrorKind::io);
    EXPECT_EQ(second.error().file, world.string());
    EXPECT_NE(second.error().message.find("is being written by process " + std::to_string(getpid())),
              std::string::npos)
        << second.error().message;
    EXPECT_TRUE(OutputLock::acquire(dir / "other.probes").ok());  // another output is free
    const OutputLock moved = std::move(*first);                    // the claim moves with it
    EXPECT_FALSE(OutputLock::acquire(world).ok());
  }
  {
    auto again = OutputLock::acquire(world);  // released with the last holder
    ASSERT_TRUE(again.ok());
    EXPECT_TRUE(fs::exists(dir / ".w.probes.lock"));
  }
  EXPECT_FALSE(fs::exists(dir / ".w.probes.lock"));  // and its file removed
  // A lock file left by a killed command does not stand in the way.
  std::ofstream(dir / ".w.probes.lock") << "4000000";
  EXPECT_TRUE(OutputLock::acquire(world).ok());
}

}  // namespace
}  // namespace probekit::bake
