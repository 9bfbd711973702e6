// std::filesystem::path overloads of the format area's file functions (format/file_io.h,
// format/probes_file.h), for tools that build paths with <filesystem>. A game that passes
// strings need not include <filesystem> at all: the string forms are the library's API and
// these forward to them (Windows: through UTF-8, so no name is lost to the ANSI code page).
//
// The overloads are templates that accept exactly std::filesystem::path, so a string or a
// string literal still goes to the string_view form without ambiguity when both are visible.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/probes_file.h"

namespace probekit {
namespace detail {

template <class P>
concept FilesystemPath = std::same_as<P, std::filesystem::path>;

// The path in the string convention of format/file_io.h.
inline std::string path_argument(const std::filesystem::path& path) {
#if defined(_WIN32)
  const std::u8string utf8 = path.u8string();
  return std::string(utf8.begin(), utf8.end());
#else
  return path.string();
#endif
}

}  // namespace detail

template <detail::FilesystemPath P>
Result<std::vector<std::uint8_t>> read_file(const P& path, std::size_t max_bytes = kMaxReadFileBytes) {
  return read_file(std::string_view(detail::path_argument(path)), max_bytes);
}

template <detail::FilesystemPath P>
Result<std::vector<std::uint8_t>> read_file_checked(const P& path, std::size_t max_bytes, std::size_t head_bytes,
                                                    const FileHeadCheck& check) {
  return read_file_checked(std::string_view(detail::path_argument(path)), max_bytes, head_bytes, check);
}

template <detail::FilesystemPath P>
Status write_file_atomic(const P& path, std::span<const std::uint8_t> bytes) {
  return write_file_atomic(std::string_view(detail::path_argument(path)), bytes);
}

template <detail::FilesystemPath P>
Status write_file_atomic(const P& path, std::string_view text) {
  return write_file_atomic(std::string_view(detail::path_argument(path)), text);
}

template <detail::FilesystemPath P>
Status write_probes_file(const P& path, const ProbeWorld& world, const ProbesWriteOptions& options = {}) {
  return write_probes_file(std::string_view(detail::path_argument(path)), world, options);
}

template <detail::FilesystemPath P>
Result<ProbeWorld> read_probes_file(const P& path, ProbesFileInfo* info = nullptr,
                                    const ProbesReadOptions& options = {}) {
  return read_probes_file(std::string_view(detail::path_argument(path)), info, options);
}

}  // namespace probekit
