// write_hdr_report on generated images: the statistics count every pixel of an image measured
// in bands of rows, the pictures mark the right blocks at their viewing size, every input is
// checked before anything is written, and a failed or cancelled report leaves the output folder
// as it was.
#include "probekit/io/hdr_report.h"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <stb_image.h>

#include "probekit/io/exr.h"
#include "probekit/io/image.h"
#include "probekit/io/staging_folder.h"
#include "probekit/testing/shared_data.h"

namespace probekit::io {
namespace {

namespace fs = std::filesystem;

// Every file under dir (hidden ones too), relative path to contents.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    files[fs::relative(e.path(), dir).string()] =
        e.is_regular_file() ? std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()) : "/";
  }
  return files;
}

// 700 x 300 of 0.25 grey (measured in several bands of rows) with kBright pixels of 40, above
// what sRGB8 and 7e3 hold: one in each corner block, one on each side of a band boundary and
// one in the middle.
constexpr int kWidth = 700, kHeight = 300;
constexpr std::pair<int, int> kBright[] = {{0, 0}, {699, 299}, {10, 92}, {10, 93}, {350, 150}};

ImageRgb grey_with_bright_pixels() {
  ImageRgb image(kWidth, kHeight);
  std::fill(image.pixels.begin(), image.pixels.end(), 0.25f);
  for (const auto& [x, y] : kBright) {
    for (std::size_t c = 0; c < 3; ++c) image.pixels[image.index(x, y) + c] = 40.0f;
  }
  return image;
}

struct Rgb8 {
  int width = 0, height = 0;
  std::vector<unsigned char> pixels;
  const unsigned char* at(int x, int y) const {
    return &pixels[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3];
  }
};

Rgb8 read_png(const fs::path& path) {
  Rgb8 out;
  int channels = 0;
  unsigned char* data = stbi_load(path.string().c_str(), &out.width, &out.height, &channels, 3);
  if (data == nullptr) return out;
  out.pixels.assign(data, data + static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 3);
  stbi_image_free(data);
  return out;
}

bool red(const unsigned char* p) { return p[0] == 230 && p[1] == 0 && p[2] == 0; }

class HdrReportFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    ExrWriteOptions exr;
    exr.pixel_type = ExrPixelType::float32;
    ASSERT_TRUE(write_exr(image_, grey_with_bright_pixels(), exr).ok());
    std::ofstream(bad_, std::ios::binary) << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 4\ntruncated";
    options_.images = {image_};
    options_.output_dir = out_;
    options_.sweep_exposures = {1.0f};
  }

  probekit::testing::ScratchDir dir_{"probekit-hdr-report"};
  fs::path image_ = dir_ / "grey.exr", bad_ = dir_ / "bad.hdr", out_ = dir_ / "report";
  HdrReportOptions options_;
};

TEST_F(HdrReportFiles, CountsEveryPixelOfEveryBand) {
  const auto summary = write_hdr_report(options_);
  ASSERT_TRUE(summary.ok()) << summary.error().to_string();
  const std::size_t pixels = std::size_t{kWidth} * kHeight;
  for (const HdrReportFormat& f : summary->formats) {
    SCOPED_TRACE(std::string(hdr_format_info(f.format).name));
    EXPECT_EQ(f.raw.pixels, pixels);
    EXPECT_EQ(f.pre_exposed.pixels, pixels);
    EXPECT_EQ(f.raw.values, 3 * pixels);  // 0.25 and 40 are both far above the floor
    if (f.format == HdrFormat::srgb8 || f.format == HdrFormat::r10g10b10_7e3) {
      EXPECT_EQ(f.raw.clamped_pixels, std::size(kBright));  // exactly the bright pixels
      EXPECT_EQ(f.pre_exposed.clamped_pixels, std::size(kBright));
    }
    if (f.format == HdrFormat::rgba16f) {
      EXPECT_EQ(f.pre_exposed.lossy_pixels, 0u);
    }
  }
  EXPECT_TRUE(snapshot(out_).count("index.html"));
  for (const auto& [name, content] : snapshot(out_)) {
    EXPECT_NE(name.rfind(kStagingFolderPrefix, 0), 0u) << name << " left behind";
  }
}

// The clamped pictures are the image box-filtered 2:1 (384 pixels at most per half), the map in
// red exactly in the blocks that hold a clamped pixel, whichever band it was measured in.
TEST_F(HdrReportFiles, PicturesMarkTheBlocksOfClampedPixels) {
  ASSERT_TRUE(write_hdr_report(options_).ok());
  const Rgb8 f7e3 = read_png(out_ / "clamped_grey_7e3.png");  // stored at about 0.25, 0.4% steps
  ASSERT_EQ(f7e3.width, 2 * 350 + 4);
  ASSERT_EQ(f7e3.height, 150);
  const int map_x = 350 + 4;
  int red_blocks = 0;
  for (int y = 0; y < f7e3.height; ++y) {
    for (int x = 0; x < 350; ++x) red_blocks += red(f7e3.at(map_x + x, y)) ? 1 : 0;
  }
  EXPECT_EQ(red_blocks, 4);  // (10, 92) and (10, 93) share block (5, 46)
  for (const auto& [x, y] : kBright) EXPECT_TRUE(red(f7e3.at(map_x + x / 2, y / 2))) << x << ", " << y;
  const Rgb8 half = read_png(out_ / "clamped_grey_rgba16f.png");
  ASSERT_EQ(half.width, f7e3.width);
  for (const auto& [x, y] : kBright) EXPECT_FALSE(red(half.at(map_x + x / 2, y / 2)));
  const Rgb8 thumbnail = read_png(out_ / "input_grey.png");
  EXPECT_EQ(thumbnail.width, 233);  // 700 / 3: at most 256 wide
  EXPECT_EQ(thumbnail.height, 100);
  std::ifstream page(out_ / "index.html");
  const std::string html((std::istreambuf_iterator<char>(page)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("Each half 350&times;150 pixels: the 700&times;300 image box-filtered, 2&times;2 pixels to one."),
            std::string::npos);
}

TEST_F(HdrReportFiles, ABadSecondImageWritesNothing) {
  options_.images = {image_, bad_};
  const auto fresh = write_hdr_report(options_);
  ASSERT_FALSE(fresh.ok());
  EXPECT_EQ(fresh.error().file, bad_.string());
  EXPECT_FALSE(fs::exists(out_)) << "the output folder was created before the inputs were checked";

  options_.images = {image_};
  ASSERT_TRUE(write_hdr_report(options_).ok());
  const auto before = snapshot(out_);
  options_.images = {image_, bad_};
  EXPECT_FALSE(write_hdr_report(options_).ok());
  EXPECT_TRUE(snapshot(out_) == before) << "the previous report was touched";
}

// Cancelled while an image is measured, and while the banding study runs (when the staging
// folder already holds that image's pictures): nothing is written, the staging folder is gone.
TEST_F(HdrReportFiles, ACancelledReportWritesNothing) {
  ASSERT_TRUE(write_hdr_report(options_).ok());
  const auto before = snapshot(out_);
  for (const char* step : {"image 1/1", "banding: smooth"}) {
    SCOPED_TRACE(step);
    std::atomic<bool> cancel{false};
    options_.progress = [&](const std::string& line) {
      if (line.rfind(step, 0) == 0) cancel = true;
    };
    const auto cancelled = write_hdr_report(options_, &cancel);
    ASSERT_FALSE(cancelled.ok());
    EXPECT_EQ(cancelled.error().kind, ErrorKind::cancelled);
    EXPECT_EQ(cancelled.error().file, out_.string());
    EXPECT_TRUE(snapshot(out_) == before);
  }
  fs::remove_all(out_);
  std::atomic<bool> cancel{true};
  EXPECT_EQ(write_hdr_report(options_, &cancel).error().kind, ErrorKind::cancelled);
  EXPECT_FALSE(fs::exists(out_));
}

}  // namespace
}  // namespace probekit::io
