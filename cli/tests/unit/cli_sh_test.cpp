// probekit sh project / sh render on a small generated environment: the table, the JSON, the
// pictures (PNG and EXR), coefficients JSON as render input, and failures on bad files.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <stb_image.h>

#include "cli_runner.h"
#include "probekit/io/environment_io.h"
#include "probekit/io/exr.h"
#include "probekit/runtime/core/math.h"

namespace probekit::cli {
namespace {

using test::line_count;
using test::run_probekit;

// Upper hemisphere radiance (2, 2, 3), lower (0.5, 0.25, 0.125), as a 64 x 32 lat-long map: the
// rows split exactly at the horizon.
io::EnvironmentImage sky_and_ground() {
  io::EnvironmentImage env{io::EnvironmentLayout::latlong, io::ImageRgb(64, 32)};
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 64; ++x) env.image.set(x, y, y < 16 ? Vec3{2.0f, 2.0f, 3.0f} : Vec3{0.5f, 0.25f, 0.125f});
  }
  return env;
}

class CliSh : public ::testing::Test {
 protected:
  void SetUp() override {
    io::EnvironmentWriteOptions options;
    options.pixel_type = io::ExrPixelType::float32;
    ASSERT_TRUE(io::write_environment_exr(image_, sky_and_ground(), options).ok());
  }
  probekit::testing::ScratchDir dir_{"probekit-cli-sh"};
  std::string image_ = (dir_ / "sky.exr").string();
};

// Analytic projection of the two-level environment: c0 = 2 sqrt(pi) (up + down) / 2, and the
// y-band coefficient c1 = -sqrt(3 / 4pi) * pi (up - down); everything odd in x or z vanishes.
double expected_c0(double up, double down) { return std::sqrt(kPiD) * (up + down); }
double expected_c1(double up, double down) { return -0.48860251190291992 * kPiD * (up - down); }

TEST_F(CliSh, ProjectJsonHasTheCoefficientsAndImageInfo) {
  const auto r = run_probekit({"sh", "project", image_, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "probekit.sh");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["window"], "none");
  ASSERT_EQ(j["sh_radiance_rgb"].size(), 9u);
  const double up[3] = {2, 2, 3}, down[3] = {0.5, 0.25, 0.125};
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(j["sh_radiance_rgb"][0][c].get<double>(), expected_c0(up[c], down[c]), 1e-9);
    // Centre-sampled rows see y slightly off its row average: 1.2e-3 relative at 32 rows.
    EXPECT_NEAR(j["sh_radiance_rgb"][1][c].get<double>(), expected_c1(up[c], down[c]),
                2e-3 * std::abs(expected_c1(up[c], down[c])));
    // Terms odd in x or z cancel up to the float rounding of the texel directions.
    EXPECT_NEAR(j["sh_radiance_rgb"][3][c].get<double>(), 0.0, 1e-6);
    EXPECT_NEAR(j["sh_radiance_rgb"][2][c].get<double>(), 0.0, 1e-6);
  }
  EXPECT_EQ(j["image"]["format"], "OpenEXR");
  EXPECT_EQ(j["image"]["layout"], "latlong");
  EXPECT_EQ(j["image"]["width"], 64);
  EXPECT_EQ(j["image"]["height"], 32);
  EXPECT_EQ(j["image"]["file"], image_);
}

TEST_F(CliSh, ProjectTablePrintsEveryCoefficient) {
  const auto r = run_probekit({"sh", "project", image_});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("lat-long map, 64 x 32"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("window: none"), std::string::npos);
  char c0[32];
  std::snprintf(c0, sizeof c0, "%12.6g", expected_c0(2, 0.5));
  EXPECT_NE(r.out.find(c0), std::string::npos) << "c0 " << c0 << " not in\n" << r.out;
  EXPECT_GE(line_count(r.out), 9 + 6);
}

TEST_F(CliSh, WindowsChangeBandsOneAndTwoOnly) {
  const auto none = nlohmann::json::parse(run_probekit({"sh", "project", image_, "--json"}).out);
  const auto hann = nlohmann::json::parse(run_probekit({"sh", "project", image_, "--json", "--window", "hann"}).out);
  EXPECT_EQ(hann["window"], "hann");
  EXPECT_NEAR(hann["sh_radiance_rgb"][0][0].get<double>(), none["sh_radiance_rgb"][0][0].get<double>(), 1e-6);
  // Hann of width 3 weighs band 1 by 0.75.
  EXPECT_NEAR(hann["sh_radiance_rgb"][1][0].get<double>(), 0.75 * none["sh_radiance_rgb"][1][0].get<double>(), 1e-5);
  const auto dering = run_probekit({"sh", "project", image_, "--json", "--window", "dering"});
  EXPECT_EQ(dering.exit_code, 0) << dering.err;
}

TEST_F(CliSh, RenderPngShowsSkyUpGroundDown) {
  const std::string png = (dir_ / "sky.png").string();
  const auto r = run_probekit({"sh", "render", image_, "-o", png, "--size", "40"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(png), std::string::npos);
  int w = 0, h = 0, n = 0;
  stbi_uc* pixels = stbi_load(png.c_str(), &w, &h, &n, 3);
  ASSERT_NE(pixels, nullptr);
  EXPECT_EQ(w, 120);
  EXPECT_EQ(h, 40);
  auto green = [&](int x, int y) { return pixels[(y * w + x) * 3 + 1]; };
  EXPECT_GT(green(40, 1), green(40, 38));    // lat-long: normals up see the sky
  EXPECT_GT(green(100, 3), green(100, 36));  // sphere: lit from above
  EXPECT_EQ(green(80, 0), 0);                // sphere panel corner: background
  stbi_image_free(pixels);
}

TEST_F(CliSh, RenderExrIsLinearIrradianceOverPi) {
  const std::string exr = (dir_ / "sky_sh.exr").string();
  ASSERT_EQ(run_probekit({"sh", "render", image_, "-o", exr, "--size", "16"}).exit_code, 0);
  Result<io::ExrImage> picture = io::read_exr(exr);
  ASSERT_TRUE(picture.ok()) << picture.error().to_string();
  ASSERT_EQ(picture->image.width, 48);
  // The mean of E / pi over all normals is the mean radiance: (up + down) / 2 for this sky.
  double sum = 0.0;
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 32; ++x) {
      const double weight = std::cos(kPiD * y / 16) - std::cos(kPiD * (y + 1) / 16);
      sum += weight * picture->image.at(x, y).x;
    }
  }
  EXPECT_NEAR(sum / (2 * 32), (2.0 + 0.5) / 2, 1e-4);
}

TEST_F(CliSh, RenderFromCoefficientsJsonEqualsRenderFromTheImage) {
  const std::string json_path = (dir_ / "sky_sh.json").string();
  const auto project = run_probekit({"sh", "project", image_, "--json"});
  ASSERT_EQ(project.exit_code, 0);
  std::ofstream(json_path) << project.out;
  const std::string a = (dir_ / "a.png").string(), b = (dir_ / "b.png").string();
  ASSERT_EQ(run_probekit({"sh", "render", image_, "-o", a, "--size", "24"}).exit_code, 0);
  const auto r = run_probekit({"sh", "render", json_path, "-o", b, "--size", "24"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::slurp(a), test::slurp(b));
  // An explicit exposure changes the picture.
  ASSERT_EQ(run_probekit({"sh", "render", json_path, "-o", b, "--size", "24", "--exposure", "2"}).exit_code, 0);
  EXPECT_NE(test::slurp(a), test::slurp(b));
}

// Exit 1 for bad data, 3 for a file that cannot be read or written.
void expect_failure_naming(const std::vector<std::string>& args, const std::string& file, int exit_code = 1) {
  const auto r = run_probekit(args);
  EXPECT_EQ(r.exit_code, exit_code) << r.err;
  EXPECT_EQ(r.err.rfind("probekit: error: " + file + ": ", 0), 0u) << r.err;
  EXPECT_EQ(line_count(r.err), 1) << r.err;
}

TEST_F(CliSh, TruncatedNonImageAndDirectoryInputsFail) {
  const std::string bytes = test::slurp(image_);
  const std::string cut = (dir_ / "cut.exr").string();
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const std::string text = (dir_ / "notes.hdr").string();
  std::ofstream(text) << "these are notes, not an image\n";
  const std::string bad_json = (dir_ / "bad.json").string();
  std::ofstream(bad_json) << "{\"sh_radiance_rgb\": [1, 2, 3]}";
  const std::string out = (dir_ / "o.png").string();
  for (const std::string& file : {cut, text}) {
    expect_failure_naming({"sh", "project", file}, file);
    expect_failure_naming({"sh", "render", file, "-o", out}, file);
  }
  expect_failure_naming({"sh", "project", dir_.path().string()}, dir_.path().string(), 3);
  expect_failure_naming({"sh", "render", dir_.path().string(), "-o", out}, dir_.path().string(), 3);
  expect_failure_naming({"sh", "render", bad_json, "-o", out}, bad_json);
  expect_failure_naming({"sh", "project", bad_json}, bad_json);
  EXPECT_FALSE(std::filesystem::exists(out)) << "a failed render must not leave a picture";
}

// Radiance at the top of the float range: the projection is exact in double (the JSON prints
// it; it printed null before), and what needs float SH (the table's irradiance, the picture)
// is refused naming the file instead of showing infinities.
TEST_F(CliSh, RadianceBeyondWhatSingleSHCoefficientsHoldIsRefused) {
  io::EnvironmentImage env = sky_and_ground();
  for (float& v : env.image.pixels) v = 3.4e38f;  // c0 = 2 sqrt(pi) L = 1.2e39
  const std::string huge = (dir_ / "huge.exr").string();
  io::EnvironmentWriteOptions options;
  options.pixel_type = io::ExrPixelType::float32;
  ASSERT_TRUE(io::write_environment_exr(huge, env, options).ok());
  const auto json = run_probekit({"sh", "project", huge, "--json"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const double c0 = nlohmann::json::parse(json.out)["sh_radiance_rgb"][0][0].get<double>();
  EXPECT_NEAR(c0 / (2.0 * std::sqrt(kPiD) * 3.4e38), 1.0, 1e-6);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"sh", "project", huge},
        std::vector<std::string>{"sh", "project", huge, "--window", "hann"},
        std::vector<std::string>{"sh", "render", huge, "-o", (dir_ / "o.png").string()}}) {
    const auto r = run_probekit(args);
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_NE(r.err.find(huge), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("overflows single precision"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "o.png"));
}

TEST_F(CliSh, UnwritableOutputFailsWithTheIoCode) {
  const std::string out = (dir_ / "no-such-dir" / "o.png").string();
  expect_failure_naming({"sh", "render", image_, "-o", out}, out, 3);
}

}  // namespace
}  // namespace probekit::cli
