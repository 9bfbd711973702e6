// Every image in ../shared/data/hdr through the io readers: sizes, layouts, value statistics
// against the oracle files, exact texel values where they are known independently (the analytic
// sky_sun_cube64.exr, AllHalfValues.exr), and the OpenEXR cube re-layout checked against the
// matching lat-long images texel by texel.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probekit/io/environment_io.h"
#include "probekit/io/exr.h"
#include "probekit/runtime/core/half.h"
#include "probekit/runtime/sh/cubemap.h"
#include "probekit/runtime/sh/latlong.h"
#include "probekit/testing/shared_data.h"

namespace probekit::io {
namespace {

namespace fs = std::filesystem;
using probekit::testing::shared_path;

struct Expected {
  ImageFileFormat format;
  SourceLayout layout;
  int width, height;  // of the file
};

const std::map<std::string, Expected>& expected_images() {
  using F = ImageFileFormat;
  using L = SourceLayout;
  static const std::map<std::string, Expected> images = {
      {"blender-studiolights/city.exr", {F::openexr, L::latlong, 1024, 512}},
      {"blender-studiolights/courtyard.exr", {F::openexr, L::latlong, 1024, 512}},
      {"blender-studiolights/interior.exr", {F::openexr, L::latlong, 1024, 512}},
      {"blender-studiolights/night.exr", {F::openexr, L::latlong, 1024, 512}},
      {"blender-studiolights/studio.exr", {F::openexr, L::latlong, 1024, 512}},
      {"blender-studiolights/sunrise.exr", {F::openexr, L::latlong, 1024, 512}},
      {"blender-studiolights/sunset.exr", {F::openexr, L::latlong, 1024, 512}},
      {"openexr-images/MultiResolution/KernerEnvCube.exr", {F::openexr, L::openexr_cube, 256, 1536}},
      {"openexr-images/MultiResolution/KernerEnvLatLong.exr", {F::openexr, L::openexr_latlong, 1024, 512}},
      {"openexr-images/MultiResolution/OrientationCube.exr", {F::openexr, L::openexr_cube, 512, 3072}},
      {"openexr-images/MultiResolution/OrientationLatLong.exr", {F::openexr, L::openexr_latlong, 1024, 512}},
      {"openexr-images/MultiResolution/WavyLinesCube.exr", {F::openexr, L::openexr_cube, 256, 1536}},
      {"openexr-images/MultiResolution/WavyLinesLatLong.exr", {F::openexr, L::openexr_latlong, 1024, 512}},
      {"openexr-images/ScanLines/Desk.exr", {F::openexr, L::latlong, 644, 874}},
      {"openexr-images/TestImages/AllHalfValues.exr", {F::openexr, L::latlong, 256, 256}},
      {"openexr-images/TestImages/BrightRings.exr", {F::openexr, L::latlong, 800, 800}},
      {"openexr-images/TestImages/BrightRingsNanInf.exr", {F::openexr, L::latlong, 800, 800}},
      {"openexr-images/TestImages/GrayRampsHorizontal.exr", {F::openexr, L::latlong, 800, 800}},
      {"openexr-images/TestImages/WideColorGamut.exr", {F::openexr, L::latlong, 800, 800}},
      {"openexr-images/TestImages/WideFloatRange.exr", {F::openexr, L::latlong, 500, 500}},
      {"polyhaven-1k/dikhololo_night_1k.hdr", {F::radiance_hdr, L::latlong, 1024, 512}},
      {"polyhaven-1k/empty_warehouse_01_1k.hdr", {F::radiance_hdr, L::latlong, 1024, 512}},
      {"polyhaven-1k/forest_slope_1k.hdr", {F::radiance_hdr, L::latlong, 1024, 512}},
      {"polyhaven-1k/studio_small_03_1k.hdr", {F::radiance_hdr, L::latlong, 1024, 512}},
      {"polyhaven-1k/venice_sunset_1k.hdr", {F::radiance_hdr, L::latlong, 1024, 512}},
  };
  return images;
}

EnvironmentFile read_or_fail(const fs::path& path) {
  Result<EnvironmentFile> file = read_environment(path);
  if (!file.ok()) {
    ADD_FAILURE() << file.error().to_string();
    return {};
  }
  return std::move(file).value();
}

TEST(SharedImages, EveryImageReadsWithItsSizeAndLayout) {
  PROBEKIT_REQUIRE_SHARED("data/hdr");
  int seen = 0;
  for (const auto& entry : fs::recursive_directory_iterator(shared_path("data/hdr"))) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || (ext != ".exr" && ext != ".hdr")) continue;
    const std::string relative = fs::relative(entry.path(), shared_path("data/hdr")).generic_string();
    SCOPED_TRACE(relative);
    const EnvironmentFile file = read_or_fail(entry.path());
    ++seen;
    const auto it = expected_images().find(relative);
    if (it == expected_images().end()) continue;  // a new image: it must read, sizes unknown here
    const Expected& e = it->second;
    EXPECT_EQ(file.format, e.format);
    EXPECT_EQ(file.source_layout, e.layout);
    // A converted cube keeps the N x 6N shape.
    EXPECT_EQ(file.environment.image.width, e.width);
    EXPECT_EQ(file.environment.image.height, e.height);
    EXPECT_TRUE(file.environment.valid());
  }
  EXPECT_GE(seen, static_cast<int>(expected_images().size()));
}

TEST(SharedImages, ValueStatisticsMatchTheOracles) {
  PROBEKIT_REQUIRE_SHARED("oracles/sh");
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(shared_path("oracles/sh"))) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    const nlohmann::json oracle = nlohmann::json::parse(in);
    const std::string image = oracle.at("image").get<std::string>();
    SCOPED_TRACE(image);
    const EnvironmentFile file = read_or_fail(shared_path("data/hdr/" + image));
    EXPECT_EQ(file.environment.image.width, oracle.at("width").get<int>());
    EXPECT_EQ(file.environment.image.height, oracle.at("height").get<int>());
    const ImageValueStats stats = image_value_stats(file.environment.image);
    EXPECT_FLOAT_EQ(stats.max_finite, oracle.at("max_channel_value").get<float>());
    EXPECT_EQ(stats.negative_count, oracle.at("negative_channel_values").at("count").get<std::size_t>());
    EXPECT_EQ(stats.nan_count, oracle.at("nonfinite").at("nan_channel_values").get<std::size_t>());
    EXPECT_EQ(stats.inf_count, oracle.at("nonfinite").at("inf_channel_values").get<std::size_t>());
    ++checked;
  }
  EXPECT_GE(checked, 15);
}

// The analytic sky+sun function of ../shared/oracles/synthetic/sh_sky_sun_cube64.json,
// evaluated in double as the generator did.
std::array<double, 3> sky_sun(double x, double y, double z) {
  const double ground[3] = {0.18, 0.15, 0.12}, horizon[3] = {1.00, 0.85, 0.70}, zenith[3] = {0.15, 0.35, 0.90},
               sun[3] = {40, 36, 30};
  const double s[3] = {0.35 / 0.99171, 0.6 / 0.99171, -0.72 / 0.99171};
  const double t = std::clamp((y + 0.15) / 0.30, 0.0, 1.0);
  const double w = t * t * (3 - 2 * t);
  const double a = 0.5 + 0.5 * y;
  std::array<double, 3> out{};
  for (int k = 0; k < 3; ++k) {
    const double sky = horizon[k] + (zenith[k] - horizon[k]) * a;
    out[static_cast<std::size_t>(k)] =
        ground[k] + (sky - ground[k]) * w + sun[k] * std::exp(48 * (x * s[0] + y * s[1] + z * s[2] - 1));
  }
  return out;
}

TEST(SharedImages, SkySunCubeStripHoldsTheAnalyticFunctionInD3DGlFaces) {
  PROBEKIT_REQUIRE_SHARED("oracles/synthetic/sky_sun_cube64.exr");
  const EnvironmentFile file = read_or_fail(shared_path("oracles/synthetic/sky_sun_cube64.exr"));
  ASSERT_EQ(file.source_layout, SourceLayout::cube_strip);
  const EnvironmentImage& env = file.environment;
  ASSERT_EQ(env.face_size(), 64);
  int far = 0;
  double worst = 0.0;
  for (int face = 0; face < 6; ++face) {
    for (int y = 0; y < 64; ++y) {
      for (int x = 0; x < 64; ++x) {
        // The D3D/GL direction, normalised in double.
        const double u = 2.0 * (x + 0.5) / 64 - 1, v = 2.0 * (y + 0.5) / 64 - 1;
        const double dirs[6][3] = {{1, -v, -u}, {-1, -v, u}, {u, 1, v}, {u, -1, -v}, {u, -v, 1}, {-u, -v, -1}};
        const double* d = dirs[face];
        const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        const auto expected = sky_sun(d[0] / len, d[1] / len, d[2] / len);
        const Vec3 got = env.image.at(x, face * 64 + y);
        for (int k = 0; k < 3; ++k) {
          const double e = expected[static_cast<std::size_t>(k)];
          const double rel = std::abs(got[k] - e) / e;
          worst = std::max(worst, rel);
          if (rel > 1.2e-7) ++far;  // float rounding is at most 6e-8 relative; allow exp() ulps
        }
      }
    }
  }
  EXPECT_EQ(far, 0) << "worst relative difference " << worst;
}

TEST(SharedImages, AllHalfValuesDecodesEveryHalfBitPattern) {
  PROBEKIT_REQUIRE_SHARED("data/hdr/openexr-images/TestImages/AllHalfValues.exr");
  Result<ExrImage> exr = read_exr(shared_path("data/hdr/openexr-images/TestImages/AllHalfValues.exr"));
  ASSERT_TRUE(exr.ok()) << exr.error().to_string();
  EXPECT_EQ(exr->info.pixel_type, ExrPixelType::half);
  const ImageRgb& image = exr->image;
  // Pixel (x, y) holds the half with bits 256 y + x in every channel; the float we return must
  // convert back to exactly those bits (NaN payloads included).
  int wrong = 0;
  for (int y = 0; y < 256; ++y) {
    for (int x = 0; x < 256; ++x) {
      for (int c = 0; c < 3; ++c) {
        if (float_to_half(image.at(x, y)[c]) != static_cast<std::uint16_t>(256 * y + x)) ++wrong;
      }
    }
  }
  EXPECT_EQ(wrong, 0);
}

TEST(SharedImages, LuminanceOnlyImageIsGrey) {
  PROBEKIT_REQUIRE_SHARED("data/hdr/openexr-images/TestImages/GrayRampsHorizontal.exr");
  Result<ExrImage> exr = read_exr(shared_path("data/hdr/openexr-images/TestImages/GrayRampsHorizontal.exr"));
  ASSERT_TRUE(exr.ok()) << exr.error().to_string();
  EXPECT_EQ(exr->info.channels, "Y");
  float largest = 0.0f;
  for (std::size_t i = 0; i < exr->image.pixels.size(); i += 3) {
    ASSERT_EQ(exr->image.pixels[i], exr->image.pixels[i + 1]);
    ASSERT_EQ(exr->image.pixels[i], exr->image.pixels[i + 2]);
    largest = std::max(largest, exr->image.pixels[i]);
  }
  EXPECT_EQ(largest, 18.0f);
}

TEST(SharedImages, TiledMipMappedFilesReportLevels) {
  PROBEKIT_REQUIRE_SHARED("data/hdr/openexr-images/MultiResolution/KernerEnvCube.exr");
  Result<ExrImage> exr = read_exr(shared_path("data/hdr/openexr-images/MultiResolution/KernerEnvCube.exr"));
  ASSERT_TRUE(exr.ok()) << exr.error().to_string();
  EXPECT_TRUE(exr->info.tiled);
  EXPECT_EQ(exr->info.level_count, 11);  // 1536 -> 1
  EXPECT_EQ(exr->info.envmap, ExrEnvmap::cube);
  EXPECT_TRUE(exr->info.has_alpha);
  EXPECT_EQ(exr->info.channels, "R,G,B");
}

// Mean over sample directions of the largest channel difference between the cube (nearest
// texel) and the lat-long map (nearest pixel). Nearest-texel sampling of two different
// resamplings of sharp text and lines leaves a floor that depends on the picture.
double cube_latlong_difference(const ImageRgb& cube_strip, CubeLayout layout, const ImageRgb& latlong) {
  const int n = cube_strip.width;
  double sum = 0.0;
  int count = 0;
  for (int j = 2; j < 128; j += 4) {
    for (int i = 1; i < 256; i += 4) {
      const Vec3 d = latlong_pixel_direction(i, j, 256, 128);
      const CubeTexel t = cube_direction_to_texel(layout, d, n);
      const Vec3 a = cube_strip.at(t.x, t.face * n + t.y);
      const LatLongUv uv = latlong_uv(d);
      const int px = std::min(latlong.width - 1, static_cast<int>(uv.u * latlong.width));
      const int py = std::min(latlong.height - 1, static_cast<int>(uv.v * latlong.height));
      const Vec3 b = latlong.at(px, py);
      sum += std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)});
      ++count;
    }
  }
  return sum / count;
}

struct CubePair {
  const char* name;  // the test's name
  const char* cube;
  const char* latlong;
  double max_mean_difference;  // measured 0.060, 0.038 and 0.0096 with the right layout
};

// GoogleTest prints parameters into test names (and CTest's discovered names): keep them short
// and stable.
void PrintTo(const CubePair& pair, std::ostream* os) { *os << pair.name; }

class CubeMatchesLatLong : public ::testing::TestWithParam<CubePair> {};

TEST_P(CubeMatchesLatLong, ConvertedCubeShowsTheSameEnvironmentAsTheLatLongMap) {
  const std::string dir = "data/hdr/openexr-images/MultiResolution/";
  const CubePair& pair = GetParam();
  PROBEKIT_REQUIRE_SHARED(dir + pair.cube);
  const EnvironmentFile cube = read_or_fail(shared_path(dir + pair.cube));
  const EnvironmentFile latlong = read_or_fail(shared_path(dir + pair.latlong));
  ASSERT_EQ(cube.environment.layout, EnvironmentLayout::cube);
  const double converted = cube_latlong_difference(cube.environment.image, CubeLayout::gl, latlong.environment.image);
  EXPECT_LT(converted, pair.max_mean_difference);
  // The raw OpenEXR faces read as if they were D3D/GL faces differ at least twice as much
  // (measured 2.5 to 11 times): the check above can tell a wrong layout.
  Result<ExrImage> raw = read_exr(shared_path(dir + pair.cube));
  ASSERT_TRUE(raw.ok());
  EXPECT_GT(cube_latlong_difference(raw->image, CubeLayout::gl, latlong.environment.image), 2.0 * converted);
}

INSTANTIATE_TEST_SUITE_P(OpenExrEnvironments, CubeMatchesLatLong,
                         ::testing::Values(CubePair{"Orientation", "OrientationCube.exr", "OrientationLatLong.exr",
                                                    0.07},
                                           CubePair{"WavyLines", "WavyLinesCube.exr", "WavyLinesLatLong.exr", 0.045},
                                           CubePair{"Kerner", "KernerEnvCube.exr", "KernerEnvLatLong.exr", 0.012}),
                         [](const ::testing::TestParamInfo<CubePair>& param) { return std::string(param.param.name); });

}  // namespace
}  // namespace probekit::io
