// The exit codes a build server can act on (docs/conventions.md): 1 bad data, 2 usage, 3 i/o,
// and the table in --help. Cancellation (130) is tested with the bake (cli_bake_test.cpp).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli_runner.h"
#include "probekit/runtime/format/crc32.h"
#include "probekit/testing/shared_data.h"

namespace probekit::cli {
namespace {

using test::line_count;
using test::run_probekit;
using test::slurp;

constexpr int kData = 1, kUsage = 2, kIo = 3;

std::filesystem::path example(const char* name) {
  return probekit::testing::source_dir() / "examples" / "worlds" / name;
}

void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// A .probes file written by the program itself.
std::string good_probes(const probekit::testing::ScratchDir& dir) {
  const std::string path = (dir / "good.probes").string();
  EXPECT_EQ(run_probekit({"convert", example("pit_lane.json").string(), path}).exit_code, 0);
  return slurp(path);
}

TEST(CliExitCodes, AMissingOrUnreadableInputIsAnIoError) {
  probekit::testing::ScratchDir dir("probekit-cli-exit");
  const std::string missing = (dir / "none.probes").string();
  const auto r = run_probekit({"inspect", missing});
  EXPECT_EQ(r.exit_code, kIo) << r.err;
  EXPECT_EQ(r.err.rfind("probekit: error: " + missing + ": ", 0), 0u) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  std::filesystem::create_directories(dir / "folder.probes");
  const auto folder = run_probekit({"inspect", (dir / "folder.probes").string()});
  EXPECT_EQ(folder.exit_code, kIo) << folder.err;
}

TEST(CliExitCodes, AnOutputThatCannotBeWrittenIsAnIoError) {
  probekit::testing::ScratchDir dir("probekit-cli-exit");
  const auto r =
      run_probekit({"convert", example("pit_lane.json").string(), (dir / "no" / "such" / "w.probes").string()});
  EXPECT_EQ(r.exit_code, kIo) << r.err;
  EXPECT_EQ(r.err.rfind("probekit: error: ", 0), 0u) << r.err;
}

TEST(CliExitCodes, NonFiniteOrMeaninglessNumberOptionsAreUsageErrors) {
  probekit::testing::ScratchDir dir("probekit-cli-exit");
  const std::string world = example("pit_lane.json").string();
  // Each passes a plain range check (every comparison with NaN is false); each must exit 2
  // before any work, naming the option.
  const std::vector<std::vector<std::string>> cases = {
      {"bake", world, "-o", (dir / "w.probes").string(), "--sun-elevation", "nan"},
      {"bake", world, "-o", (dir / "w.probes").string(), "--turbidity", "inf"},
      {"verify", world, "--max-p95", "nan"},
      {"verify", world, "--max-p95", "-1"},
      {"hdr", "report", "-o", (dir / "r").string(), "--key", "inf", world},
      {"demo", "--out", (dir / "d").string(), "--length", "nan"},
      // Not "no limit" (only 0 says that), and below any bake.
      {"bake", world, "-o", (dir / "w.probes").string(), "--memory-limit", "0.4"},
      {"bake", world, "-o", (dir / "w.probes").string(), "--memory-limit", "1e-30"},
  };
  for (const auto& args : cases) {
    const auto r = run_probekit(args);
    EXPECT_EQ(r.exit_code, kUsage) << args[0] << " " << args[args.size() - 1] << ": " << r.err;
    EXPECT_NE(r.err.find(args[0] == "hdr" ? "--key" : args[args.size() - 2]), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "w.probes"));
}

// An empty value is not "0" nor "not given": `--seed ''` baked with seed 0, coordinates read
// '' as 0, and `--shard ''` baked the whole world instead of a part.
TEST(CliExitCodes, EmptyOptionValuesAreUsageErrors) {
  probekit::testing::ScratchDir dir("probekit-cli-exit");
  const std::string world = example("pit_lane.json").string();
  const std::string out = (dir / "w.probes").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"bake", world, "-o", out, "--seed", ""}, "--seed"},
      {{"bake", world, "-o", out, "--shard", ""}, "--shard"},
      {{"bake", world, "-o", out, "--global", "point:,,"}, "--global point"},
      {{"bake", world, "-o", out, "--log", ""}, "--log"},
      {{"sample", world, "", "0", "0"}, "point"},
      {{"demo", "--out", (dir / "d").string(), "--seed", ""}, "--seed"},
  };
  for (const auto& [args, option] : cases) {
    const auto r = run_probekit(args);
    EXPECT_EQ(r.exit_code, kUsage) << option << ": " << r.err;
    EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(dir / "d"));
}

TEST(CliExitCodes, BadDataExitsOne) {
  probekit::testing::ScratchDir dir("probekit-cli-exit");
  const std::string bytes = good_probes(dir);
  ASSERT_GT(bytes.size(), 100u);
  // Truncated: malformed.
  const auto truncated = dir / "truncated.probes";
  write_bytes(truncated, bytes.substr(0, bytes.size() - 7));
  auto r = run_probekit({"inspect", truncated.string()});
  EXPECT_EQ(r.exit_code, kData) << r.err;
  EXPECT_NE(r.err.find("truncated.probes: header"), std::string::npos) << r.err;
  // A version this build does not read (header CRC recomputed): unsupported, still bad data.
  std::string newer = bytes;
  newer[8] = 2;
  const std::uint32_t crc = crc32(std::span(reinterpret_cast<const std::uint8_t*>(newer.data()), std::size_t{60}));
  for (int k = 0; k < 4; ++k) newer[60 + static_cast<std::size_t>(k)] = static_cast<char>((crc >> (8 * k)) & 0xffu);
  const auto version = dir / "newer.probes";
  write_bytes(version, newer);
  r = run_probekit({"inspect", version.string()});
  EXPECT_EQ(r.exit_code, kData) << r.err;
  EXPECT_NE(r.err.find("unsupported version 2"), std::string::npos) << r.err;
}

TEST(CliExitCodes, UsageErrorsExitTwo) {
  probekit::testing::ScratchDir dir("probekit-cli-exit");
  EXPECT_EQ(run_probekit({"inspect"}).exit_code, kUsage);
  EXPECT_EQ(run_probekit({"convert", example("pit_lane.json").string(), (dir / "x.txt").string()}).exit_code, kUsage);
}

// An allocation that fails outside any reader (a 4096^2 picture under a 160 MB address-space
// limit) exits 4 and still names the command and its input.
TEST(CliExitCodes, OutOfMemoryExitsFourNamingTheCommandAndItsFiles) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer reserves more address space than the limit allows";
#endif
  probekit::testing::ScratchDir dir("probekit-cli-exit");
  const std::string sky = (probekit::testing::source_dir() / "examples" / "sunny_sky.exr").string();
  const std::string command = "ulimit -v 160000; exec '" + std::string(PROBEKIT_CLI_PATH) + "' sh render '" + sky +
                              "' -o '" + (dir / "big.png").string() + "' --size 4096";
  const test::RunResult r = test::run_program({"sh", "-c", command}, {}, std::chrono::seconds(60));
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("out of memory in 'probekit sh render' (its files: " + sky + ")"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "big.png"));
}

TEST(CliExitCodes, HelpListsTheTable) {
  const auto r = run_probekit({"--help"});
  ASSERT_EQ(r.exit_code, 0);
  for (const char* line : {"Exit codes:", "  1    bad input data", "  2    usage", "  3    i/o", "  4    out of memory",
                           "  5    internal error", "  130  cancelled"}) {
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  }
}

}  // namespace
}  // namespace probekit::cli
