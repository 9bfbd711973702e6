// probekit hdr report on real images from ../shared/data/hdr: it runs on two real images and on
// the NaN/Inf test image without failing, reports the non-finite pixels it saw, writes the page
// with its charts and pictures, and its numbers agree with the codecs' stated error bounds.
#include "probekit/io/hdr_report.h"

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "../unit/cli_runner.h"
#include "probekit/hdr/formats.h"

namespace probekit::cli {
namespace {

namespace fs = std::filesystem;
using probekit::testing::shared_path;
using test::run_probekit;
using test::slurp;

constexpr const char* kNanInf = "data/hdr/openexr-images/TestImages/BrightRingsNanInf.exr";
constexpr const char* kRamps = "data/hdr/openexr-images/TestImages/GrayRampsHorizontal.exr";
constexpr const char* kVenice = "data/hdr/polyhaven-1k/venice_sunset_1k.hdr";
constexpr const char* kCourtyard = "data/hdr/blender-studiolights/courtyard.exr";

const io::HdrReportFormat& find(const io::HdrReportSummary& s, HdrFormat f) {
  for (const io::HdrReportFormat& r : s.formats) {
    if (r.format == f) return r;
  }
  throw std::runtime_error("format missing");
}

TEST(HdrReport, CliRunsOnRealImagesAndTheNanInfImage) {
  PROBEKIT_REQUIRE_SHARED(kNanInf);
  PROBEKIT_REQUIRE_SHARED(kVenice);
  PROBEKIT_REQUIRE_SHARED(kCourtyard);
  probekit::testing::ScratchDir dir("probekit-hdr-report");
  const fs::path out = dir / "report";
  const auto r = run_probekit({"hdr", "report", shared_path(kVenice).string(), shared_path(kCourtyard).string(),
                               shared_path(kNanInf).string(), "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The non-finite pixels are reported (6 NaN and 12 Inf channel values in 12 pixels: the SH
  // oracle's nonfinite count for this image), on stdout and in the page.
  EXPECT_NE(r.out.find("BrightRingsNanInf.exr: 12 non-finite pixels (6 NaN, 12 Inf channel values)"), std::string::npos)
      << r.out;
  EXPECT_NE(r.err.find("image 3/3"), std::string::npos) << "progress on stderr";
  const std::string html = slurp(out / "index.html");
  ASSERT_FALSE(html.empty());
  for (const char* file : {"errors_relative.svg", "errors_display.svg", "banding_levels.svg", "banding_steps.svg",
                           "banding_smooth_all_raw.png", "banding_smooth_all_pre.png", "input_venice_sunset_1k.png",
                           "clamped_BrightRingsNanInf_7e3.png", "clamped_courtyard_r11g11b10f.png"}) {
    EXPECT_TRUE(fs::is_regular_file(out / file)) << file;
    EXPECT_NE(html.find(file), std::string::npos) << file << " not shown on the page";
  }
  for (const HdrFormatInfo& f : hdr_format_table())
    EXPECT_NE(html.find(std::string(f.title)), std::string::npos) << f.name;
  EXPECT_NE(slurp(out / "errors_relative.svg").find("<svg"), std::string::npos);

  // A missing input: exit 3 naming the file; the output folder argument is required (usage, exit 2).
  const auto missing = run_probekit({"hdr", "report", (dir / "nope.exr").string(), "-o", out.string()});
  EXPECT_EQ(missing.exit_code, 3);  // i/o: the image cannot be read
  EXPECT_NE(missing.err.find("probekit: error: "), std::string::npos);
  EXPECT_NE(missing.err.find("nope.exr"), std::string::npos);
  EXPECT_EQ(run_probekit({"hdr", "report", shared_path(kNanInf).string()}).exit_code, 2);
}

TEST(HdrReport, NumbersAgreeWithTheCodecBoundsAndTheBandingStudyShowsPreExposure) {
  PROBEKIT_REQUIRE_SHARED(kNanInf);
  PROBEKIT_REQUIRE_SHARED(kRamps);
  probekit::testing::ScratchDir dir("probekit-hdr-report-lib");
  io::HdrReportOptions options;
  options.images = {shared_path(kNanInf), shared_path(kRamps)};
  options.output_dir = dir / "report";
  const auto summary = io::write_hdr_report(options);
  ASSERT_TRUE(summary.ok()) << summary.error().to_string();
  ASSERT_EQ(summary->images.size(), 2u);
  EXPECT_EQ(summary->images[0].nan_values, 6u);
  EXPECT_EQ(summary->images[0].inf_values, 12u);
  EXPECT_EQ(summary->images[0].nonfinite_pixels, 12u);
  EXPECT_EQ(summary->images[1].nonfinite_pixels, 0u);
  EXPECT_EQ(summary->files.front(), "index.html");

  // Pre-exposed values above the floor (2^-12 x average) are normal numbers for these formats,
  // so the measured maximum relative error is within half an ulp (headers' bounds).
  const auto& half = find(*summary, HdrFormat::rgba16f).pre_exposed;
  const auto& r11 = find(*summary, HdrFormat::r11g11b10f).pre_exposed;
  EXPECT_GT(half.values, 1000000u);
  EXPECT_LE(half.max_relative, 1.0 / 2048 * 1.0001);
  EXPECT_LE(r11.max_relative, 1.0 / 64 * 1.0001);
  EXPECT_GT(r11.max_relative, 1.0 / 256);  // blue's 5-bit mantissa really shows
  EXPECT_EQ(r11.clamped_pixels, 0u);
  // A half target is visually lossless; sRGB8 clips everything stored above 1.
  EXPECT_LE(half.max_code, 1);
  EXPECT_GT(find(*summary, HdrFormat::srgb8).pre_exposed.clamped_pixels, 0u);

  // Banding (ramp 0: the generated dim ramp): stored as is, 7e3 keeps a handful of levels in its
  // denormals; pre-exposed it matches the float pipeline within a few levels.
  ASSERT_EQ(summary->banding_reference.size(), 2u);  // smooth ramp + GrayRampsHorizontal
  const double reference = summary->banding_reference[0].mean_levels;
  const auto& f7e3 = find(*summary, HdrFormat::r10g10b10_7e3);
  EXPECT_LT(f7e3.banding_raw[0].mean_levels, reference / 4);
  EXPECT_GT(f7e3.banding_pre_exposed[0].mean_levels, reference - 4);
  EXPECT_GT(f7e3.banding_raw[0].max_step, 8);
  EXPECT_GT(find(*summary, HdrFormat::rgba16f).banding_raw[0].mean_levels, reference - 2);
}

}  // namespace
}  // namespace probekit::cli
