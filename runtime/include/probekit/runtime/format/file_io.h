// Whole-file reads and crash-safe writes, standard library only.
//
// write_file_atomic writes to a temporary file in the target's directory and renames it over the
// target, so a crash or a full disk mid-write never leaves a damaged file where a good one was.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

#include "probekit/runtime/core/error.h"

namespace probekit {

// Reads a whole file. Refuses files larger than max_bytes (a forged or wrong path must not make
// us allocate gigabytes).
Result<std::vector<std::uint8_t>> read_file(const std::filesystem::path& path,
                                            std::size_t max_bytes = std::size_t{4} << 30);

// Writes bytes to path through a temporary file and a rename. On failure the old file (if any)
// is untouched and the temporary is removed.
Status write_file_atomic(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
// The same for text (its bytes as they are: no newline conversion).
Status write_file_atomic(const std::filesystem::path& path, std::string_view text);

}  // namespace probekit
