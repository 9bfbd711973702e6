// Test helpers: locating ../shared (data and oracles) and making scratch folders.
//
// A user's clone has no ../shared, so every test that needs it calls PROBEKIT_REQUIRE_SHARED
// first, which skips the test with a message saying what is missing. The folder can be moved
// with the PROBEKIT_SHARED environment variable.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace probekit::testing {

inline std::filesystem::path shared_dir() {
  if (const char* env = std::getenv("PROBEKIT_SHARED"); env != nullptr && *env != '\0') {
    return env;
  }
  return PROBEKIT_SHARED_DIR;
}

// Path of a file below ../shared, e.g. shared_path("oracles/sh/sh_constant.json").
inline std::filesystem::path shared_path(const std::string& relative) { return shared_dir() / relative; }

inline std::filesystem::path source_dir() { return PROBEKIT_SOURCE_DIR; }

inline std::vector<unsigned char> read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The file's bytes as a string (empty when it cannot be read).
inline std::string read_file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A fresh, empty folder under the system temp dir, removed when the object goes away.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag = "probekit-test") {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / (tag + "-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace probekit::testing

// Skips the current test (with a message naming the missing file) unless the file below
// ../shared exists.
#define PROBEKIT_REQUIRE_SHARED(relative)                                                \
  do {                                                                                   \
    const auto probekit_required_path_ = ::probekit::testing::shared_path(relative);     \
    if (!std::filesystem::exists(probekit_required_path_)) {                             \
      GTEST_SKIP() << "shared test data not found: " << probekit_required_path_.string() \
                   << " (clone with ../shared beside it, or set PROBEKIT_SHARED)";       \
    }                                                                                    \
  } while (0)
