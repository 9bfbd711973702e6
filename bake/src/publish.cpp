// Publishing a bake's outputs together (publish.h): staging folders, the ordered commit and its
// undo.
#include "probekit/bake/publish.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <random>
#include <set>
#include <system_error>
#include <utility>
#include <vector>

#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"

namespace probekit::bake {

namespace fs = std::filesystem;

namespace {

// The folder a target goes to ("." for a bare file name), in one spelling for comparisons.
fs::path folder_of(const fs::path& target) {
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  return folder.lexically_normal();
}

Error io_error(const fs::path& file, std::string message) {
  return Error{file.string(), "", std::move(message), ErrorKind::io};
}

std::string random_suffix(std::random_device& random) {
  char text[16];
  const auto end = std::to_chars(text, text + sizeof text, random(), 16).ptr;
  return std::string(text, end);
}

// Removes the staging folders of `stem` in `folder` that a process of this machine killed
// outright (SIGKILL, a crash) left, as it cannot remove its own; those of live processes and of
// other machines (shards writing their maps into a shared folder) are left alone.
void remove_dead_staging(const fs::path& folder, const std::string& stem) {
  const std::string prefix = "." + stem + ".staging-";
  std::error_code ec;
  std::vector<fs::path> dead;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && marked_by_dead_local_process(name.substr(prefix.size()))) {
      dead.push_back(e.path());
    }
  }
  for (const fs::path& d : dead) fs::remove_all(d, ec);
}

// A new folder ".<stem>.staging-<mark>-<random>" (process_mark) in `folder`: created
// exclusively, so two bakes into one folder never share one.
Result<fs::path> make_staging_root(const fs::path& folder, const std::string& stem) {
  remove_dead_staging(folder, stem);
  std::random_device random;
  std::error_code ec;
  for (int attempt = 0; attempt < 64; ++attempt) {
    const fs::path root =
        folder / ("." + stem + ".staging-" + process_mark() + "-" + random_suffix(random));
    if (fs::create_directory(root, ec)) {
      fs::create_directory(root / "new", ec);
      if (!ec) fs::create_directory(root / "old", ec);
      if (ec) {
        fs::remove_all(root, ec);
        break;
      }
      return root;
    }
    if (ec) break;
  }
  return io_error(folder, "cannot create a staging folder for the bake's outputs: " +
                              (ec ? ec.message() : std::string("no free name")));
}

// The lock file of a target: .<name>.lock beside it (a folder target: beside the folder).
fs::path lock_file_of(const fs::path& target) {
  fs::path normal = fs::absolute(target).lexically_normal();
  if (!normal.has_filename()) normal = normal.parent_path();
  return normal.parent_path() / ("." + normal.filename().string() + ".lock");
}

std::string lock_holder(int fd) {
  char text[32] = {};
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  const std::string pid = n > 0 ? std::string(text, static_cast<std::size_t>(n)) : std::string();
  return pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos ? "another process"
                                                                                 : "process " + pid;
}

}  // namespace

Result<OutputLock> OutputLock::acquire(const fs::path& target) { return lock(target, lock_file_of(target)); }

Result<OutputLock> OutputLock::acquire_folder(const fs::path& folder) {
  std::error_code ec;
  const bool existed = fs::exists(folder, ec);
  fs::create_directories(folder, ec);
  if (!fs::is_directory(folder, ec)) return io_error(folder, "cannot create the output folder");
  auto claim = lock(folder, folder / ".probekit.lock");
  if (claim.ok() && !existed) claim->created_folder_ = folder;
  if (!claim.ok() && !existed) fs::remove(folder, ec);
  return claim;
}

Result<OutputLock> OutputLock::lock(const fs::path& target, const fs::path& file) {
  // A holder removes the file before it lets go, so a lock taken on a file that is no longer at
  // the path (removed or made anew between the open and the flock) is no claim: try again.
  for (int attempt = 0; attempt < 64; ++attempt) {
    const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOCTTY, 0644);
    if (fd < 0) {
      return io_error(target, "cannot create the lock file " + file.string() + ": " + std::strerror(errno));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int failure = errno;
      const std::string holder = lock_holder(fd);
      ::close(fd);
      if (failure == EWOULDBLOCK) {
        return io_error(target, "is being written by " + holder + " (lock " + file.string() +
                                    "); wait for it to finish or write elsewhere");
      }
      return io_error(target, "cannot lock " + file.string() + ": " + std::strerror(failure));
    }
    struct stat locked {}, at_path {};
    if (::fstat(fd, &locked) == 0 && ::stat(file.c_str(), &at_path) == 0 && locked.st_ino == at_path.st_ino &&
        locked.st_dev == at_path.st_dev) {
      // The pid is only for a later command's message: the lock is held whether or not it is noted.
      const std::string pid = std::to_string(::getpid());
      const bool noted =
          ::ftruncate(fd, 0) == 0 && ::pwrite(fd, pid.data(), pid.size(), 0) == static_cast<ssize_t>(pid.size());
      static_cast<void>(noted);
      return OutputLock(fd, file);
    }
    ::close(fd);
  }
  return io_error(target, "cannot lock " + file.string() + ": it keeps being removed");
}

OutputLock::OutputLock(OutputLock&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      file_(std::move(other.file_)),
      created_folder_(std::exchange(other.created_folder_, {})) {}

OutputLock& OutputLock::operator=(OutputLock&& other) noexcept {
  if (this != &other) {
    release();
    fd_ = std::exchange(other.fd_, -1);
    file_ = std::move(other.file_);
    created_folder_ = std::exchange(other.created_folder_, {});
  }
  return *this;
}

OutputLock::~OutputLock() { release(); }

void OutputLock::release() {
  if (fd_ < 0) return;
  std::error_code ec;
  fs::remove(file_, ec);  // while still held: see acquire()
  ::close(fd_);           // closing the last descriptor releases the flock
  fd_ = -1;
  if (!created_folder_.empty()) fs::remove(created_folder_, ec);  // only when nothing was put there
}

void remove_unreferenced_maps(const fs::path& world_file, const ProbeWorld& world) {
  const fs::path folder = folder_of(world_file);
  const std::string stem = world_file.stem().string();
  std::set<std::string> named;
  for (const EnvironmentMap& map : world.environment_maps) named.insert(fs::path(map.path).filename().string());
  std::error_code ec;
  std::vector<fs::path> stale;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file(ec) && is_environment_map_file_name(name, stem) && named.count(name) == 0) {
      stale.push_back(e.path());
    }
  }
  for (const fs::path& file : stale) fs::remove(file, ec);
}

// A target put in place by commit(), and where its previous file is kept until the commit ends.
struct Publication::Placed {
  fs::path target;
  fs::path previous;  // empty: the target did not exist
};

Publication::Publication(std::string stem) : stem_(std::move(stem)) {}

Publication::~Publication() { remove_staging(); }

void Publication::remove_staging() {
  std::error_code ec;
  for (const Folder& f : folders_) fs::remove_all(f.staging, ec);
  folders_.clear();
  maps_.clear();
  files_.clear();
}

const Publication::Folder* Publication::find_folder(const fs::path& folder) const {
  const fs::path normal = (folder.empty() ? fs::path(".") : folder).lexically_normal();
  for (const Folder& f : folders_) {
    if (f.target == normal) return &f;
  }
  return nullptr;
}

Result<fs::path> Publication::staging_folder(const fs::path& folder) {
  if (const Folder* f = find_folder(folder)) return f->staging / "new";
  const fs::path normal = (folder.empty() ? fs::path(".") : folder).lexically_normal();
  auto root = make_staging_root(normal, stem_);
  if (!root.ok()) return root.error();
  folders_.push_back(Folder{normal, *root});
  return *root / "new";
}

Status Publication::stage(const fs::path& target, const std::function<Status(const fs::path&)>& write) {
  auto folder = staging_folder(folder_of(target));
  if (!folder.ok()) return folder.error();
  const fs::path staged = *folder / target.filename();
  if (Status s = write(staged); !s.ok()) {
    Error e = s.error();
    if (e.file.empty() || e.file.rfind(folder->string(), 0) == 0) e.file = target.string();
    return e;
  }
  // Staged again (the same target written twice): the later bytes replaced the earlier ones.
  std::erase_if(files_, [&](const Staged& f) { return f.target == target; });
  files_.push_back(Staged{staged, target});
  return Ok{};
}

Status Publication::stage_text(const fs::path& target, std::string_view text) {
  return stage(target, [text](const fs::path& staged) { return write_file_atomic(staged, text); });
}

void Publication::stage_maps(EnvMapBakeReport& maps, const fs::path& folder) {
  for (EnvMapRecord& m : maps.maps) {
    const fs::path target = folder / m.reference;
    maps_.push_back(Staged{m.file, target});
    m.file = target;
  }
}

Result<EnvMapBakeReport> Publication::capture_environment_maps(const PathTracer& tracer,
                                                               std::span<const scene::VolumeDescription> volumes,
                                                               ProbeWorld& world, const fs::path& world_file,
                                                               const EnvMapBakeSettings& settings,
                                                               const std::atomic<bool>* cancel) {
  const fs::path folder = folder_of(world_file);
  auto staging = staging_folder(folder);
  if (!staging.ok()) return staging.error();
  auto maps =
      bake::capture_environment_maps(tracer, volumes, world, *staging / world_file.filename(), settings, cancel);
  if (!maps.ok()) {
    Error e = maps.error();
    if (e.file.rfind(staging->string(), 0) == 0) e.file = (folder / fs::path(e.file).filename()).string();
    if (e.file.empty()) e.file = world_file.string();
    return e;
  }
  stage_maps(*maps, world_file.has_parent_path() ? world_file.parent_path() : fs::path("."));
  return maps;
}

std::vector<fs::path> Publication::targets() const {
  std::vector<fs::path> out;
  for (const Staged& s : maps_) out.push_back(s.target);
  for (const Staged& s : files_) out.push_back(s.target);
  return out;
}

// After the renames: the target folders' entries on the disk (the renames themselves durable).
Status Publication::sync_target_folders(const std::vector<Staged>& order) const {
  std::set<fs::path> folders;
  for (const Staged& s : order) folders.insert(folder_of(s.target));
  for (const fs::path& folder : folders) {
    if (Status s = sync_to_disk(folder.string()); !s.ok()) return s;
  }
  return Ok{};
}

// Puts one staged file in place, keeping the target's previous file (the n-th of the commit) in
// the staging folder first. A hard link keeps it without a moment where the target is missing.
Status Publication::place(const Staged& s, std::size_t n, std::vector<Placed>& done) const {
  const Folder* folder = find_folder(folder_of(s.target));
  if (folder == nullptr) return Error{s.target.string(), "", "was not staged", ErrorKind::internal};
  Placed placed{s.target, {}};
  std::error_code ec;
  // Only a regular file (or a link to one) is replaced: a device node, a FIFO or a folder where
  // an output goes is refused, as write_file_atomic refuses it.
  const fs::file_status followed = fs::status(s.target, ec);
  if (fs::exists(followed) && !fs::is_regular_file(followed)) {
    return io_error(s.target, "exists and is not a regular file; it is not replaced");
  }
  const fs::file_status status = fs::symlink_status(s.target, ec);
  if (fs::exists(status) && !fs::is_directory(status)) {
    placed.previous = folder->staging / "old" / std::to_string(n);
    fs::create_hard_link(s.target, placed.previous, ec);
    if (ec) fs::copy_file(s.target, placed.previous, ec);
    if (ec) return io_error(s.target, "cannot keep the previous file while replacing it: " + ec.message());
  }
  fs::rename(s.file, s.target, ec);
  if (ec) return io_error(s.target, "cannot move the new file into place: " + ec.message());
  done.push_back(std::move(placed));
  return Ok{};
}

Status Publication::commit() {
  std::vector<Staged> order = maps_;
  order.insert(order.end(), files_.begin(), files_.end());
  std::vector<Placed> done;
  Status status = Ok{};
  for (std::size_t n = 0; n < order.size() && status.ok(); ++n) {
    Status synced = sync_to_disk(order[n].file.string());
    if (!synced.ok()) status = io_error(order[n].target, synced.error().message);
  }
  for (std::size_t n = 0; n < order.size() && status.ok(); ++n) status = place(order[n], n, done);
  if (status.ok()) status = sync_target_folders(order);
  if (!status.ok()) {
    // Undo in reverse order. Best effort: a rename back inside one folder fails only when the
    // file system itself does, and then there is nothing better to do.
    std::error_code ec;
    for (auto it = done.rbegin(); it != done.rend(); ++it) {
      if (it->previous.empty()) {
        fs::remove(it->target, ec);
      } else {
        fs::rename(it->previous, it->target, ec);
      }
    }
  }
  remove_staging();
  return status;
}

}  // namespace probekit::bake
