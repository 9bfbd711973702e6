// What the libFuzzer targets share: a check that aborts (libFuzzer and the sanitizers report an
// abort as a crash, with the input), and seed writing.
//
// Seeds: every target writes its own small seed corpus when the environment variable
// PROBEKIT_FUZZ_SEEDS names a folder (fuzz/run.sh does this before each run), from the
// library's own writers and a few hand-made inputs, and exits. A target knows its input layout
// (a selector byte, the files behind it) best, and no seed file has to live in the repository.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace probekit::fuzz {

// Aborts with a message when cond is false: an invariant of the reader under test was broken.
#define PROBEKIT_FUZZ_CHECK(cond)                                                        \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::fprintf(stderr, "%s:%d: fuzz check failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                      \
    }                                                                                    \
  } while (false)

class SeedWriter {
 public:
  explicit SeedWriter(std::filesystem::path folder) : folder_(std::move(folder)) {
    std::filesystem::create_directories(folder_);
  }
  // Writes one seed: an optional selector byte, then the bytes.
  void write(const std::string& name, std::span<const std::uint8_t> bytes, int selector = -1) {
    std::ofstream out(folder_ / name, std::ios::binary);
    if (selector >= 0) out.put(static_cast<char>(selector));
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!out) {
      std::fprintf(stderr, "cannot write seed %s\n", (folder_ / name).string().c_str());
      std::exit(1);
    }
    ++count_;
  }
  void write(const std::string& name, std::string_view text, int selector = -1) {
    write(name, {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()}, selector);
  }
  int count() const { return count_; }

 private:
  std::filesystem::path folder_;
  int count_ = 0;
};

// Defined by each target: writes its seeds.
void write_seeds(SeedWriter& seeds);

}  // namespace probekit::fuzz

// Runs before fuzzing: with PROBEKIT_FUZZ_SEEDS set, writes the seeds there and exits.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* folder = std::getenv("PROBEKIT_FUZZ_SEEDS"); folder != nullptr && *folder != '\0') {
    probekit::fuzz::SeedWriter seeds(folder);
    probekit::fuzz::write_seeds(seeds);
    std::fprintf(stderr, "wrote %d seeds to %s\n", seeds.count(), folder);
    std::exit(0);
  }
  return 0;
}
