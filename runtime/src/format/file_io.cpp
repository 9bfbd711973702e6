// Whole-file reads and temporary-file-plus-rename writes.
#include "probekit/runtime/format/file_io.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#if defined(_WIN32)
#include <io.h>
#include <process.h>
#else
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>
#endif

namespace probekit {
namespace {

// The header's path convention: UTF-8 on Windows (where a narrow path would be read in the ANSI
// code page), the bytes unchanged elsewhere.
std::filesystem::path to_path(std::string_view path) {
#if defined(_WIN32)
  return std::filesystem::path(std::u8string(path.begin(), path.end()));
#else
  return std::filesystem::path(path);
#endif
}

// What a path that is not a regular file is, for the message (a FIFO or a device would block or
// never end; a folder cannot be read as bytes).
std::string not_a_file(std::filesystem::file_type type) {
  switch (type) {
    case std::filesystem::file_type::directory: return "is a directory, not a file";
    case std::filesystem::file_type::fifo: return "is a FIFO (named pipe), not a regular file";
    case std::filesystem::file_type::character:
    case std::filesystem::file_type::block: return "is a device, not a regular file";
    case std::filesystem::file_type::socket: return "is a socket, not a regular file";
    default: return "is not a regular file";
  }
}

Error too_large(const std::string& name, std::size_t max_bytes) {
  return Error{name, "", "file is larger than the limit of " + std::to_string(max_bytes) + " bytes", ErrorKind::limit};
}

#if defined(_WIN32)

// An open regular file: its size, read front to back.
class InputFile {
 public:
  // Windows has no FIFOs or device files under ordinary paths that opening would block on; the
  // type is checked before opening.
  static Result<InputFile> open(const std::string& name, const std::filesystem::path& path) {
    std::error_code ec;
    const std::filesystem::file_status status = std::filesystem::status(path, ec);
    if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
      return Error{name, "", not_a_file(status.type()), ErrorKind::io};
    }
    InputFile f;
    f.in_.open(path, std::ios::binary);
    if (!f.in_) return Error{name, "", std::string("cannot open: ") + std::strerror(errno), ErrorKind::io};
    f.in_.seekg(0, std::ios::end);
    const std::streamoff size = f.in_.tellg();
    if (size < 0) return Error{name, "", "cannot determine the file size", ErrorKind::io};
    f.in_.seekg(0, std::ios::beg);
    f.size_ = static_cast<std::uint64_t>(size);
    return f;
  }
  std::uint64_t size() const { return size_; }
  Status read(const std::string& name, std::uint8_t* data, std::size_t n) {
    if (n > 0 && !in_.read(reinterpret_cast<char*>(data), static_cast<std::streamsize>(n))) {
      return Error{name, "", "read failed", ErrorKind::io};
    }
    return Ok{};
  }

 private:
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

#else

std::filesystem::file_type type_of(mode_t mode) {
  if (S_ISDIR(mode)) return std::filesystem::file_type::directory;
  if (S_ISFIFO(mode)) return std::filesystem::file_type::fifo;
  if (S_ISCHR(mode)) return std::filesystem::file_type::character;
  if (S_ISBLK(mode)) return std::filesystem::file_type::block;
  if (S_ISSOCK(mode)) return std::filesystem::file_type::socket;
  return std::filesystem::file_type::unknown;
}

Error os_error(const std::string& name, const char* what) {
  return Error{name, "", std::string(what) + ": " + std::strerror(errno), ErrorKind::io};
}

// An open regular file: its size, read front to back. Opened once, without blocking (opening a
// FIFO for reading waits for a writer), and checked to be a regular file by fstat on that
// descriptor before a byte is read, so the path cannot be swapped between the check and the
// read; the size comes from the same fstat.
class InputFile {
 public:
  static Result<InputFile> open(const std::string& name, const std::filesystem::path& path) {
    InputFile f;
    f.fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (f.fd_ < 0) return os_error(name, "cannot open");
    struct stat st {};
    if (::fstat(f.fd_, &st) != 0) return os_error(name, "cannot stat");
    if (!S_ISREG(st.st_mode)) return Error{name, "", not_a_file(type_of(st.st_mode)), ErrorKind::io};
    const int flags = ::fcntl(f.fd_, F_GETFL);
    if (flags < 0 || ::fcntl(f.fd_, F_SETFL, flags & ~O_NONBLOCK) != 0) return os_error(name, "cannot read");
    if (st.st_size < 0) return Error{name, "", "cannot determine the file size", ErrorKind::io};
    f.size_ = static_cast<std::uint64_t>(st.st_size);
    return f;
  }
  InputFile(InputFile&& other) noexcept : fd_(std::exchange(other.fd_, -1)), size_(other.size_) {}
  InputFile& operator=(InputFile&&) = delete;
  ~InputFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  std::uint64_t size() const { return size_; }
  Status read(const std::string& name, std::uint8_t* data, std::size_t n) {
    std::size_t done = 0;
    while (done < n) {
      const ssize_t got = ::read(fd_, data + done, n - done);
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) return os_error(name, "read failed");
      if (got == 0) return Error{name, "", "the file became shorter while it was read", ErrorKind::io};
      done += static_cast<std::size_t>(got);
    }
    return Ok{};
  }

 private:
  InputFile() = default;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

#endif

// The whole file, its size checked against the cap and its first bytes shown to `check` (when
// given) before the rest is allocated or read.
Result<std::vector<std::uint8_t>> read_whole(const std::string& name, const std::filesystem::path& path,
                                             std::size_t max_bytes, std::size_t head_bytes,
                                             const FileHeadCheck* check) {
  auto file = InputFile::open(name, path);
  if (!file.ok()) return file.error();
  const std::uint64_t size = file->size();
  if (size > max_bytes) return too_large(name, max_bytes);
  std::vector<std::uint8_t> bytes;
  if (check != nullptr) {
    bytes.resize(static_cast<std::size_t>(std::min<std::uint64_t>(size, head_bytes)));
    if (Status s = file->read(name, bytes.data(), bytes.size()); !s.ok()) return s.error();
    if (Status s = (*check)(bytes, size); !s.ok()) return s.error();
  }
  const std::size_t head = bytes.size();
  bytes.resize(static_cast<std::size_t>(size));
  if (Status s = file->read(name, bytes.data() + head, bytes.size() - head); !s.ok()) return s.error();
  return bytes;
}

// A temporary is "<target>.tmp-<mark>-<stamp>-<n>" (process_mark): a later write of the target
// can tell whether the process that made it is gone.
constexpr const char* kTempMarker = ".tmp-";

std::string host_name() {
#if defined(_WIN32)
  return "host";
#else
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "host";
  std::string host(name);
  std::replace(host.begin(), host.end(), '-', '_');
  return host;
#endif
}

// Removes the temporaries of `path` that a process of this machine killed outright (SIGKILL, a
// crash) left beside it.
void remove_dead_temporaries(const std::filesystem::path& path) {
  const std::string prefix = path.filename().string() + kTempMarker;
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  std::vector<std::filesystem::path> dead;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) == 0 && marked_by_dead_local_process(name.substr(prefix.size()))) {
      dead.push_back(e.path());
    }
  }
  for (const auto& d : dead) std::filesystem::remove(d, ec);
}

// Creates `temp` and writes bytes to it, synced to the disk before it is closed. Errors name
// `name` (the target).
Status write_durably(const std::string& name, const std::filesystem::path& temp, std::span<const std::uint8_t> bytes) {
#if defined(_WIN32)
  std::ofstream out(temp, std::ios::binary | std::ios::trunc);
  if (!out) {
    return Error{name, "", std::string("cannot create a temporary file beside it: ") + std::strerror(errno),
                 ErrorKind::io};
  }
  if (!bytes.empty()) out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  if (!out) return Error{name, "", "write failed (disk full?)", ErrorKind::io};
  return Ok{};
#else
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOCTTY, 0666);
  if (fd < 0) {
    return Error{name, "", std::string("cannot create a temporary file beside it: ") + std::strerror(errno),
                 ErrorKind::io};
  }
  std::size_t done = 0;
  int failure = 0;
  while (done < bytes.size() && failure == 0) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n == 0) {
      failure = EIO;  // no progress and no error: do not spin
    } else if (errno != EINTR) {
      failure = errno;
    }
  }
  if (failure == 0 && ::fsync(fd) != 0) failure = errno;
  if (::close(fd) != 0 && failure == 0) failure = errno;
  if (failure != 0) {
    return Error{name, "", std::string("write failed: ") + std::strerror(failure), ErrorKind::io};
  }
  return Ok{};
#endif
}

}  // namespace

std::string process_mark(long pid) {
#if defined(_WIN32)
  if (pid == 0) pid = static_cast<long>(_getpid());
#else
  if (pid == 0) pid = static_cast<long>(::getpid());
#endif
  static const std::string host = host_name();
  return host + "-" + std::to_string(pid);
}

bool marked_by_dead_local_process(std::string_view name) {
#if defined(_WIN32)
  static_cast<void>(name);
  return false;
#else
  const std::string prefix = process_mark(1);  // "<host>-1": the host part and its dash
  const std::size_t host_part = prefix.size() - 1;
  if (name.size() <= host_part || name.compare(0, host_part, prefix, 0, host_part) != 0) return false;
  const std::string digits(name.substr(host_part, name.find_first_not_of("0123456789", host_part) - host_part));
  if (digits.empty() || digits.size() > 9) return false;
  const long pid = std::stol(digits);
  return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM;
#endif
}

Status sync_to_disk(std::string_view path_text) {
  const std::string name(path_text);
#if defined(_WIN32)
  std::error_code ec;
  if (std::filesystem::is_directory(to_path(path_text), ec)) return Ok{};
  std::FILE* f = _wfopen(to_path(path_text).c_str(), L"r+b");
  if (f == nullptr) return Error{name, "", "cannot open it to flush it to disk", ErrorKind::io};
  const bool ok = std::fflush(f) == 0 && _commit(_fileno(f)) == 0;
  std::fclose(f);
  if (!ok) return Error{name, "", "cannot flush it to disk", ErrorKind::io};
  return Ok{};
#else
  const int fd = ::open(name.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return Error{name, "", std::string("cannot open it to sync it to disk: ") + std::strerror(errno), ErrorKind::io};
  const int failure = ::fsync(fd) == 0 ? 0 : errno;
  ::close(fd);
  // Some file systems cannot sync a folder (EINVAL): the rename is then as durable as they make it.
  if (failure != 0 && failure != EINVAL) {
    return Error{name, "", std::string("cannot sync it to disk: ") + std::strerror(failure), ErrorKind::io};
  }
  return Ok{};
#endif
}

Result<std::vector<std::uint8_t>> read_file(std::string_view path_text, std::size_t max_bytes) {
  return read_whole(std::string(path_text), to_path(path_text), max_bytes, 0, nullptr);
}

Result<std::vector<std::uint8_t>> read_file_checked(std::string_view path_text, std::size_t max_bytes,
                                                    std::size_t head_bytes, const FileHeadCheck& check) {
  return read_whole(std::string(path_text), to_path(path_text), max_bytes, head_bytes, &check);
}

Status write_file_atomic(std::string_view path_text, std::span<const std::uint8_t> bytes) {
  const std::string name(path_text);
  const std::filesystem::path path = to_path(path_text);
  // A rename would put a regular file where a device node, a FIFO or a folder was (as root,
  // -o /dev/null would replace /dev/null): only a regular file, or nothing, is replaced.
  std::error_code status_error;
  const std::filesystem::file_status status = std::filesystem::status(path, status_error);
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    return Error{name, "", not_a_file(status.type()) + "; it is not replaced", ErrorKind::io};
  }
  static std::atomic<unsigned> counter{0};
  const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
  remove_dead_temporaries(path);
  std::filesystem::path temp = path;
  temp += kTempMarker + process_mark() + "-" + std::to_string(stamp) + "-" + std::to_string(counter.fetch_add(1));
  if (Status written = write_durably(name, temp, bytes); !written.ok()) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    return written;
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    return Error{name, "", "cannot rename the temporary file into place: " + ec.message(), ErrorKind::io};
  }
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  return sync_to_disk(folder.string());
}

Status write_file_atomic(std::string_view path, std::string_view text) {
  return write_file_atomic(
      path, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

}  // namespace probekit
