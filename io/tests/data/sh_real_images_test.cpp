// SH of the real images in ../shared/data/hdr, read by the io library and projected by the
// runtime, against the peer oracles in ../shared/oracles/sh (and the synthetic sky+sun cube).
// This is the end-to-end check of decoding, the lat-long mapping, the OpenEXR cube re-layout,
// and the non-finite policy.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probekit/io/environment_io.h"
#include "probekit/io/exr.h"
#include "probekit/runtime/sh/project.h"
#include "probekit/testing/shared_data.h"

namespace probekit::io {
namespace {

namespace fs = std::filesystem;
using probekit::testing::shared_path;

nlohmann::json load_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// The projection of a read environment, in double (27 values, channel-major).
std::array<double, 27> project(const EnvironmentImage& env) {
  const EnvImageView view = EnvImageView::rgb_f32(env.image.pixels.data(), env.image.width, env.image.height);
  if (env.layout == EnvironmentLayout::cube)
    return project_cubemap_double(cube_from_vertical_strip(view, CubeLayout::gl));
  return project_latlong_double(view);
}

// Largest |ours - oracle| over the 9 coefficients, relative to that channel's |c0|.
double worst_relative_to_c0(const std::array<double, 27>& sh, const nlohmann::json& oracle_rgb) {
  double worst = 0.0;
  for (int c = 0; c < 3; ++c) {
    const double c0 = std::abs(oracle_rgb.at(0).at(c).get<double>());
    for (int i = 0; i < 9; ++i) {
      const double expected = oracle_rgb.at(i).at(c).get<double>();
      worst = std::max(worst, std::abs(sh[static_cast<std::size_t>(c * 9 + i)] - expected) / c0);
    }
  }
  return worst;
}

TEST(ShRealImages, EveryOracleImageProjectsToItsOracleSh) {
  PROBEKIT_REQUIRE_SHARED("oracles/sh");
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(shared_path("oracles/sh"))) {
    if (entry.path().extension() != ".json") continue;
    const nlohmann::json oracle = load_json(entry.path());
    const std::string image = oracle.at("image").get<std::string>();
    SCOPED_TRACE(image);
    Result<EnvironmentFile> file = read_environment(shared_path("data/hdr/" + image));
    ASSERT_TRUE(file.ok()) << file.error().to_string();
    const std::string layout = oracle.at("layout").get<std::string>();
    EXPECT_EQ(file->environment.layout,
              layout == "openexr_cube" ? EnvironmentLayout::cube : EnvironmentLayout::latlong);
    const double worst = worst_relative_to_c0(project(file->environment), oracle.at("sh_radiance_rgb"));
    // The oracles are a double reference of the same definition. The required bar is 2e-5 of
    // c0; we measure 3e-9 to 7e-8, so hold 1e-6 (a wrong face, frame or decoder is off by 1e-3
    // to 1e-1).
    EXPECT_LT(worst, 1e-6);
    std::ostringstream text;
    text << std::scientific << std::setprecision(2) << worst;
    RecordProperty(image, text.str());
    ++checked;
  }
  EXPECT_GE(checked, 15);
}

TEST(ShRealImages, FloatProjectionOfTheKernerCubeMeetsTheOracle) {
  PROBEKIT_REQUIRE_SHARED("oracles/sh/sh_openexr-images_KernerEnvCube.json");
  const nlohmann::json oracle = load_json(shared_path("oracles/sh/sh_openexr-images_KernerEnvCube.json"));
  Result<EnvironmentFile> file = read_environment(shared_path("data/hdr/" + oracle.at("image").get<std::string>()));
  ASSERT_TRUE(file.ok()) << file.error().to_string();
  const EnvironmentImage& env = file->environment;
  const RadianceSh sh = project_cubemap(cube_from_vertical_strip(
      EnvImageView::rgb_f32(env.image.pixels.data(), env.image.width, env.image.height), CubeLayout::gl));
  std::array<double, 27> as_double{};
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < 9; ++i) as_double[static_cast<std::size_t>(c * 9 + i)] = sh.at(c, i);
  }
  EXPECT_LT(worst_relative_to_c0(as_double, oracle.at("sh_radiance_rgb")), 2e-5);
}

TEST(ShRealImages, ConvertedCubeEqualsProjectingTheOpenExrLayoutDirectly) {
  // Two independent routes: our texel permutation + GL geometry, and the runtime's OpenEXR face
  // geometry on the raw file layout. They sum the same texels with the same weights; only the
  // float rounding of the directions and of the per-row partial sums differs (about 3e-8 of c0).
  PROBEKIT_REQUIRE_SHARED("data/hdr/openexr-images/MultiResolution/KernerEnvCube.exr");
  const fs::path path = shared_path("data/hdr/openexr-images/MultiResolution/KernerEnvCube.exr");
  Result<EnvironmentFile> file = read_environment(path);
  Result<ExrImage> raw = read_exr(path);
  ASSERT_TRUE(file.ok() && raw.ok());
  const auto ours = project(file->environment);
  const auto direct = project_cubemap_double(cube_from_vertical_strip(
      EnvImageView::rgb_f32(raw->image.pixels.data(), raw->image.width, raw->image.height), CubeLayout::openexr));
  for (std::size_t k = 0; k < 27; ++k) EXPECT_NEAR(ours[k], direct[k], 2e-7 * std::abs(ours[k / 9 * 9])) << k;
}

TEST(ShRealImages, SkySunCubeStripMatchesItsOracle) {
  PROBEKIT_REQUIRE_SHARED("oracles/synthetic/sh_sky_sun_cube64.json");
  const nlohmann::json oracle = load_json(shared_path("oracles/synthetic/sh_sky_sun_cube64.json"));
  Result<EnvironmentFile> file = read_environment(shared_path("oracles/synthetic/sky_sun_cube64.exr"));
  ASSERT_TRUE(file.ok()) << file.error().to_string();
  EXPECT_LT(worst_relative_to_c0(project(file->environment), oracle.at("sh_radiance_rgb")), 1e-6);
}

TEST(ShRealImages, SameSceneAsCubeAndLatLongAgrees) {
  // KernerEnvCube and KernerEnvLatLong are one environment in two layouts: 3e-3 of c0 apart
  // (resampling), where a wrong face orientation or frame gives O(0.1).
  PROBEKIT_REQUIRE_SHARED("data/hdr/openexr-images/MultiResolution/KernerEnvLatLong.exr");
  const std::string dir = "data/hdr/openexr-images/MultiResolution/";
  Result<EnvironmentFile> cube = read_environment(shared_path(dir + "KernerEnvCube.exr"));
  Result<EnvironmentFile> latlong = read_environment(shared_path(dir + "KernerEnvLatLong.exr"));
  ASSERT_TRUE(cube.ok() && latlong.ok());
  const auto a = project(cube->environment);
  const auto b = project(latlong->environment);
  for (std::size_t k = 0; k < 27; ++k) EXPECT_NEAR(a[k], b[k], 4e-3 * std::abs(b[k / 9 * 9])) << k;
}

}  // namespace
}  // namespace probekit::io
