// The staging folder of a command's outputs (staging_folder.h).
#include "probekit/io/staging_folder.h"

#include <cstring>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "probekit/runtime/format/file_io.h"

namespace probekit::io {
namespace {

namespace fs = std::filesystem;

// The entries of a folder, listed without exceptions (ec says why the list is incomplete).
std::vector<fs::path> entries_of(const fs::path& dir, std::error_code& ec) {
  std::vector<fs::path> entries;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) entries.push_back(it->path());
  return entries;
}

void remove_stale_staging(const fs::path& out) {
  std::error_code ec;
  for (const fs::path& entry : entries_of(out, ec)) {
    const std::string name = entry.filename().string();
    if (name.rfind(kStagingFolderPrefix, 0) == 0 &&
        marked_by_dead_local_process(std::string_view(name).substr(std::strlen(kStagingFolderPrefix)))) {
      fs::remove_all(entry, ec);
    }
  }
}

}  // namespace

Result<StagingFolder> StagingFolder::create(const fs::path& out) {
  std::error_code ec;
  const bool existed = fs::exists(out, ec);
  fs::create_directories(out, ec);
  if (!fs::is_directory(out)) {
    return Error{out.string(), "", "cannot create the output folder" + (ec ? ": " + ec.message() : std::string()),
                 ErrorKind::io};
  }
  remove_stale_staging(out);
  fs::path staging = out / (kStagingFolderPrefix + process_mark());
  fs::remove_all(staging, ec);  // this process's own, from an earlier call
  if (!fs::create_directory(staging, ec) || ec) {
    Error error{staging.string(), "", "cannot create the staging folder: " + ec.message(), ErrorKind::io};
    if (!existed) fs::remove(out, ec);
    return error;
  }
  return StagingFolder(out, std::move(staging), !existed);
}

StagingFolder::StagingFolder(fs::path out, fs::path path, bool created_out)
    : out_(std::move(out)), path_(std::move(path)), created_out_(created_out) {}

StagingFolder::StagingFolder(StagingFolder&& other) noexcept
    : out_(std::move(other.out_)), path_(std::exchange(other.path_, {})), created_out_(other.created_out_) {}

StagingFolder::~StagingFolder() { discard(); }

void StagingFolder::discard() noexcept {
  if (path_.empty()) return;
  std::error_code ec;
  fs::remove_all(path_, ec);
  path_.clear();
  if (created_out_) fs::remove(out_, ec);  // fails, leaving it, when something else is in it
}

Status StagingFolder::publish() {
  std::error_code ec;
  const std::vector<fs::path> entries = entries_of(path_, ec);
  if (ec) {
    Error error{path_.string(), "", "cannot list the staging folder: " + ec.message(), ErrorKind::io};
    discard();
    return error;
  }
  for (const fs::path& entry : entries) {
    const fs::path target = out_ / entry.filename();
    if (fs::is_directory(entry, ec)) fs::remove_all(target, ec);
    fs::rename(entry, target, ec);
    if (ec) {
      discard();
      return Error{target.string(), "", "cannot move the output into place: " + ec.message(), ErrorKind::io};
    }
  }
  created_out_ = false;  // out holds the outputs now
  discard();
  return Ok{};
}

}  // namespace probekit::io
