// Whole-file reads and temporary-file-plus-rename writes.
#include "probekit/runtime/format/file_io.h"

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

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

}  // namespace

Result<std::vector<std::uint8_t>> read_file(std::string_view path_text, std::size_t max_bytes) {
  const std::string name(path_text);
  const std::filesystem::path path = to_path(path_text);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Error{name, "", "is a directory, not a file", ErrorKind::io};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{name, "", std::string("cannot open: ") + std::strerror(errno), ErrorKind::io};
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) return Error{name, "", "cannot determine the file size", ErrorKind::io};
  if (static_cast<std::uint64_t>(size) > max_bytes) {
    return Error{name, "", "file is larger than the limit of " + std::to_string(max_bytes) + " bytes",
                 ErrorKind::limit};
  }
  in.seekg(0, std::ios::beg);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  if (!bytes.empty() && !in.read(reinterpret_cast<char*>(bytes.data()), size)) {
    return Error{name, "", "read failed", ErrorKind::io};
  }
  return bytes;
}

Status write_file_atomic(std::string_view path_text, std::span<const std::uint8_t> bytes) {
  const std::string name(path_text);
  const std::filesystem::path path = to_path(path_text);
  static std::atomic<unsigned> counter{0};
  const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
  std::filesystem::path temp = path;
  temp += ".tmp-" + std::to_string(stamp) + "-" + std::to_string(counter.fetch_add(1));
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) {
      return Error{name, "", std::string("cannot create a temporary file beside it: ") + std::strerror(errno),
                   ErrorKind::io};
    }
    if (!bytes.empty())
      out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      out.close();
      std::error_code ignored;
      std::filesystem::remove(temp, ignored);
      return Error{name, "", "write failed (disk full?)", ErrorKind::io};
    }
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    return Error{name, "", "cannot rename the temporary file into place: " + ec.message(), ErrorKind::io};
  }
  return Ok{};
}

Status write_file_atomic(std::string_view path, std::string_view text) {
  return write_file_atomic(
      path, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

}  // namespace probekit
