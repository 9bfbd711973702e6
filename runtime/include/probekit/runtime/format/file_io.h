// Whole-file reads and crash-safe writes, standard library only.
//
// write_file_atomic writes to a temporary file in the target's directory and renames it over the
// target, so a crash or a full disk mid-write never leaves a damaged file where a good one was.
//
// Paths are strings: UTF-8 on Windows, the bytes as given elsewhere (the file system's own
// names). The std::filesystem::path overloads are in format/file_io_fs.h, for tools that
// already use <filesystem>; this header does not include it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "probekit/runtime/core/error.h"

namespace probekit {

// read_file's default limit: 4 GiB.
inline constexpr std::size_t kMaxReadFileBytes = std::size_t{4} << 30;

// Reads a whole file. Refuses files larger than max_bytes (a forged or wrong path must not make
// us allocate gigabytes; kind limit) and paths that are not regular files: a FIFO, a device, a
// socket or a folder is an io Error naming the path, found without blocking (POSIX: the path is
// opened once with O_NONBLOCK and checked by fstat before anything is read).
Result<std::vector<std::uint8_t>> read_file(std::string_view path, std::size_t max_bytes = kMaxReadFileBytes);

// A reader's look at a file before it is read whole: its first bytes (at most the head_bytes
// asked for; fewer when the file is shorter) and its size. A reader with a magic number
// refuses a wrong file here, before gigabytes of it are allocated and read.
using FileHeadCheck = std::function<Status(std::span<const std::uint8_t> head, std::uint64_t size)>;

// read_file, with check called on the file's first bytes before the rest is read; an Error
// from check is returned as it is. The file is still opened once and read once.
Result<std::vector<std::uint8_t>> read_file_checked(std::string_view path, std::size_t max_bytes,
                                                    std::size_t head_bytes, const FileHeadCheck& check);

// Writes bytes to path through a temporary file and a rename. On failure the old file (if any)
// is untouched and the temporary is removed. The temporary's bytes reach the disk (fsync)
// before the rename, and the rename itself (the folder is synced after it), so that after a
// power loss the path holds the old bytes or the new ones, never an empty or partial file. A path that exists and is not a regular file (a
// device node, a FIFO, a folder; symbolic links followed) is refused, an io Error, and left as
// it is.
Status write_file_atomic(std::string_view path, std::span<const std::uint8_t> bytes);
// The same for text (its bytes as they are: no newline conversion).
Status write_file_atomic(std::string_view path, std::string_view text);

// A process's mark in the names of what it leaves while it writes (temporaries, staging
// folders): "<host>-<pid>", the host name with '-' read as '_', so that a later run can tell what
// a process of its own machine left and is gone. pid 0: this process.
std::string process_mark(long pid = 0);
// Whether `name` begins with the process_mark() of a process of this machine that no longer
// runs. Marks of other machines (a shard on another host writing into a shared folder) and of
// live processes give false, as do names without a mark. POSIX; false on Windows.
bool marked_by_dead_local_process(std::string_view name);

// Asks the operating system to put a file's bytes, or a folder's entries (the names renamed into
// it), on the disk before returning (fsync). An io Error names the path. On Windows folders are
// not synced (the system offers no way) and files are flushed with their handle.
Status sync_to_disk(std::string_view path);

}  // namespace probekit
