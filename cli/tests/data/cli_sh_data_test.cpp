// probekit sh project / sh render on every image in ../shared/data/hdr (the required check),
// the printed coefficients against the oracles, and clear errors for truncated copies.
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../unit/cli_runner.h"

namespace probekit::cli {
namespace {

namespace fs = std::filesystem;
using probekit::testing::shared_path;
using test::run_probekit;

std::vector<fs::path> sample_images() {
  std::vector<fs::path> out;
  for (const auto& entry : fs::recursive_directory_iterator(shared_path("data/hdr"))) {
    const std::string ext = entry.path().extension().string();
    if (entry.is_regular_file() && (ext == ".exr" || ext == ".hdr")) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Oracle coefficients by image path relative to data/hdr.
std::map<std::string, nlohmann::json> oracles() {
  std::map<std::string, nlohmann::json> out;
  for (const auto& entry : fs::directory_iterator(shared_path("oracles/sh"))) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    nlohmann::json j = nlohmann::json::parse(in);
    out[j.at("image").get<std::string>()] = j.at("sh_radiance_rgb");
  }
  return out;
}

TEST(CliShData, ProjectAndRenderWorkOnEverySampleImage) {
  PROBEKIT_REQUIRE_SHARED("data/hdr");
  PROBEKIT_REQUIRE_SHARED("oracles/sh");
  const auto expected = oracles();
  probekit::testing::ScratchDir dir("probekit-cli-data");
  int with_oracle = 0;
  for (const fs::path& image : sample_images()) {
    const std::string relative = fs::relative(image, shared_path("data/hdr")).generic_string();
    SCOPED_TRACE(relative);
    const auto project = run_probekit({"sh", "project", image.string(), "--json"});
    ASSERT_EQ(project.exit_code, 0) << project.err;
    const nlohmann::json j = nlohmann::json::parse(project.out);
    ASSERT_EQ(j.at("sh_radiance_rgb").size(), 9u);
    for (const auto& coefficient : j["sh_radiance_rgb"]) {
      for (const auto& value : coefficient) EXPECT_TRUE(value.is_number()) << value;  // not null: finite
    }
    if (const auto it = expected.find(relative); it != expected.end()) {
      for (int c = 0; c < 3; ++c) {
        const double c0 = std::abs(it->second[0][c].get<double>());
        for (int i = 0; i < 9; ++i) {
          EXPECT_NEAR(j["sh_radiance_rgb"][i][c].get<double>(), it->second[i][c].get<double>(), 1e-6 * c0)
              << i << "," << c;
        }
      }
      ++with_oracle;
    }
    const fs::path png = dir / (image.stem().string() + ".png");
    const auto render = run_probekit({"sh", "render", image.string(), "-o", png.string(), "--size", "32"});
    ASSERT_EQ(render.exit_code, 0) << render.err;
    EXPECT_GT(fs::file_size(png), 100u);
  }
  EXPECT_GE(with_oracle, 15);
}

TEST(CliShData, TruncatedSampleImagesFailWithAClearError) {
  PROBEKIT_REQUIRE_SHARED("data/hdr");
  probekit::testing::ScratchDir dir("probekit-cli-data");
  for (const std::string relative : {"polyhaven-1k/forest_slope_1k.hdr", "blender-studiolights/city.exr",
                                     "openexr-images/MultiResolution/KernerEnvCube.exr"}) {
    const std::string bytes = test::slurp(shared_path("data/hdr/" + relative));
    const std::string cut = (dir / fs::path(relative).filename()).string();
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 2 / 3);
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"sh", "project", cut},
          std::vector<std::string>{"sh", "render", cut, "-o", (dir / "x.png").string()}}) {
      const auto r = run_probekit(args);
      EXPECT_EQ(r.exit_code, 1) << relative << ": " << r.err;
      EXPECT_EQ(r.err.rfind("probekit: error: " + cut + ": ", 0), 0u) << r.err;
      EXPECT_EQ(test::line_count(r.err), 1) << r.err;
    }
  }
}

}  // namespace
}  // namespace probekit::cli
