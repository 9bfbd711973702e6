// probekit hdr formats (table and CSV), and probekit hdr report: its usage errors, its peak
// memory on a large image, and an output folder left as it was when an input is bad or the
// report is interrupted.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "cli_runner.h"
#include "probekit/hdr/formats.h"
#include "probekit/testing/sanitizers.h"

namespace probekit::cli {
namespace {

namespace fs = std::filesystem;
using test::line_count;
using test::run_probekit;
using test::slurp;

// A run-length Radiance file of width x height made of runs of 127 texels (a few bytes a row
// whatever the width), with values from about 0.004 to 500 so that the formats differ.
void write_run_length_hdr(const fs::path& path, int width, int height) {
  std::ofstream out(path, std::ios::binary);
  out << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y " << height << " +X " << width << "\n";
  for (int y = 0; y < height; ++y) {
    out << '\x02' << '\x02' << static_cast<char>(width >> 8) << static_cast<char>(width & 0xff);
    for (int c = 0; c < 4; ++c) {
      for (int x = 0, run = 0; x < width; x += 127, ++run) {
        const int values[4] = {64 + run * 3 % 192, 64 + y * 191 / std::max(height - 1, 1), 128 + (run + y) % 128,
                               122 + (run + y / 64) % 16};
        out << static_cast<char>(128 + std::min(127, width - x)) << static_cast<char>(values[c]);
      }
    }
  }
}

// Every file under dir, hidden ones included: relative path to contents ("/" for a folder).
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    files[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? slurp(e.path()) : "/";
  return files;
}

class CliHdrReport : public ::testing::Test {
 protected:
  void SetUp() override {
    write_run_length_hdr(small_, 64, 32);
    std::ofstream(bad_, std::ios::binary) << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 4\ntruncated";
  }

  probekit::testing::ScratchDir dir_{"probekit-cli-hdr"};
  fs::path small_ = dir_ / "small.hdr", bad_ = dir_ / "bad.hdr", out_ = dir_ / "report";
};

TEST(CliHdr, FormatsPrintsEveryFormat) {
  const auto table = run_probekit({"hdr", "formats"});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  for (const HdrFormatInfo& f : hdr_format_table()) {
    EXPECT_NE(table.out.find(std::string(f.name)), std::string::npos) << f.name;
    EXPECT_NE(table.out.find(std::string(f.notes)), std::string::npos) << f.name;
  }
  const auto csv = run_probekit({"hdr", "formats", "--csv"});
  ASSERT_EQ(csv.exit_code, 0);
  EXPECT_EQ(line_count(csv.out), kHdrFormatCount + 1);
  EXPECT_NE(csv.out.find("r11g11b10f,R11G11B10F,\"R11G11B10_FLOAT\",32,6.502e+04,9.537e-07,yes,yes,0,1"),
            std::string::npos)
      << csv.out;
  EXPECT_NE(csv.out.find("rgba16f,RGBA16F,\"R16G16B16A16_FLOAT\",64,"), std::string::npos);
}

TEST(CliHdr, ReportUsageErrors) {
  EXPECT_EQ(run_probekit({"hdr"}).exit_code, 2);
  EXPECT_EQ(run_probekit({"hdr", "report"}).exit_code, 2);
  EXPECT_EQ(run_probekit({"hdr", "report", "a.exr", "-o", "x", "--tonemap", "nope"}).exit_code, 2);
  const auto bad = run_probekit({"hdr", "report", "/no/such/file.exr", "-o", "/tmp/probekit-never-written"});
  EXPECT_EQ(bad.exit_code, 3);  // i/o: the image cannot be read
  EXPECT_NE(bad.err.find("probekit: error: /no/such/file.exr"), std::string::npos) << bad.err;
}

// 2048 x 1024 (24 MiB as float RGB): the report holds the decoded image and a few MB besides
// (109 MB peak before, with a copy per codec round trip and per picture; 43 MB now).
TEST_F(CliHdrReport, PeakMemoryIsAboutOneImage) {
  const fs::path large = dir_ / "large.hdr";
  write_run_length_hdr(large, 2048, 1024);
  const auto r = test::run_probekit_within({"hdr", "report", large.string(), "-o", out_.string(), "-q"},
                                           std::chrono::seconds(60));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  if (probekit::testing::kAddressSanitizer) GTEST_SKIP() << probekit::testing::kPeakMemoryUnderAsan;
  const long image_kib = 2048L * 1024 * 12 / 1024;
  EXPECT_LT(r.max_rss_kib, image_kib * 5 / 4 + 20 * 1024) << "KiB at the peak, for a " << image_kib << " KiB image";
}

// A bad second image: refused before anything is written, naming the file; an earlier report
// in the output folder stays as it was, and a missing output folder is not created.
TEST_F(CliHdrReport, ABadSecondImageLeavesTheOutputFolderAsItWas) {
  const auto fresh = run_probekit({"hdr", "report", small_.string(), bad_.string(), "-o", out_.string()});
  EXPECT_EQ(fresh.exit_code, 1) << fresh.err;
  EXPECT_NE(fresh.err.find("probekit: error: " + bad_.string()), std::string::npos) << fresh.err;
  EXPECT_FALSE(fs::exists(out_));

  ASSERT_EQ(run_probekit({"hdr", "report", small_.string(), "-o", out_.string(), "-q"}).exit_code, 0);
  const auto before = snapshot(out_);
  ASSERT_TRUE(before.count("index.html"));
  const auto again = run_probekit({"hdr", "report", small_.string(), bad_.string(), "-o", out_.string()});
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find(bad_.string()), std::string::npos) << again.err;
  EXPECT_TRUE(snapshot(out_) == before) << "the earlier report was touched";
}

// Ctrl-C, and what schedulers and closing terminals send, while the second image is measured
// (the first one's pictures are staged by then): the report stops, exit 130, and the earlier
// report is left exactly as it was, without a staging folder.
class CliHdrReportCancel : public CliHdrReport, public ::testing::WithParamInterface<int> {};

TEST_P(CliHdrReportCancel, StopsCleanlyAndLeavesTheOutputFolderAsItWas) {
  const fs::path large = dir_ / "large.hdr";
  write_run_length_hdr(large, 2048, 1024);  // about 2 s of measuring on a 2-core machine
  ASSERT_EQ(run_probekit({"hdr", "report", small_.string(), "-o", out_.string(), "-q"}).exit_code, 0);
  const auto before = snapshot(out_);
  const std::string out = (dir_ / "stdout").string(), err = (dir_ / "stderr").string();
  const pid_t pid = test::spawn_probekit({"hdr", "report", small_.string(), large.string(), "-o", out_.string()}, out,
                                         err);
  ASSERT_GT(pid, 0);
  const auto start = std::chrono::steady_clock::now();
  while (slurp(err).find("image 2/2") == std::string::npos &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  kill(pid, GetParam());
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << GetParam() << " instead of stopping: " << slurp(err);
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(err);
  EXPECT_NE(slurp(err).find("hdr report cancelled; nothing was written"), std::string::npos) << slurp(err);
  EXPECT_TRUE(snapshot(out_) == before) << "the earlier report was touched or a staging folder left";
}

INSTANTIATE_TEST_SUITE_P(Signals, CliHdrReportCancel, ::testing::Values(SIGINT, SIGTERM, SIGHUP),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return std::string(p.param == SIGINT ? "SIGINT" : p.param == SIGTERM ? "SIGTERM" : "SIGHUP");
                         });

}  // namespace
}  // namespace probekit::cli
