// A hidden staging folder inside an output folder, so that the files of one run of a command
// (probekit demo, probekit hdr report) appear in the output folder together or not at all.
//
// How: create(out) makes out when it is missing and then out/.partial-<host>-<pid>
// (process_mark, file_io.h), after removing the staging folders that earlier runs of this machine
// left when they were killed (those whose process is gone; a folder of a run still going, or of
// another machine, is left alone). The command writes every output into path().
// publish() renames each entry of the staging folder into out (a folder replaces the folder of
// that name) and removes the staging folder: the renames stay inside one file system, so the
// window in which out holds files of two runs is these few renames, not the whole run.
// A StagingFolder destroyed before publish() (a failed or cancelled run) removes the staging
// folder with whatever was written into it, and out as well when create() made it (and nothing
// else was put there meanwhile): out is then as it was before the run.
//
// What it does not promise: a crash or a failing rename in the middle of publish() can leave
// some files new and some old; a run killed outright (SIGKILL) leaves its staging folder until
// the next run in the same output folder. POSIX only (a process is looked up with kill(pid, 0)).
#pragma once

#include <filesystem>

#include "probekit/runtime/core/error.h"

namespace probekit::io {

class StagingFolder {
 public:
  // Errors: io, naming out when it cannot be created or is not a folder, or the staging folder.
  static Result<StagingFolder> create(const std::filesystem::path& out);

  StagingFolder(StagingFolder&& other) noexcept;
  StagingFolder& operator=(StagingFolder&&) = delete;
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;
  ~StagingFolder();  // unless published: removes the staging folder (and out when create() made it)

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& output() const { return out_; }

  // Moves everything staged into the output folder. Errors: io, naming the target that could
  // not be replaced. Either way the staging folder is gone afterwards.
  Status publish();

 private:
  StagingFolder(std::filesystem::path out, std::filesystem::path path, bool created_out);
  void discard() noexcept;

  std::filesystem::path out_;
  std::filesystem::path path_;  // empty once published, discarded or moved from
  bool created_out_ = false;
};

// The name prefix of staging folders (".partial-"), for tests and tools that look for leftovers.
inline constexpr const char* kStagingFolderPrefix = ".partial-";

}  // namespace probekit::io
