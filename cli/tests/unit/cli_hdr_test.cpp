// probekit hdr formats (table and CSV) and the usage errors of probekit hdr report.
#include <string>

#include <gtest/gtest.h>

#include "cli_runner.h"
#include "probekit/hdr/formats.h"

namespace probekit::cli {
namespace {

using test::line_count;
using test::run_probekit;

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

}  // namespace
}  // namespace probekit::cli
