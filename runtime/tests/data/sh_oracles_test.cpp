// SH against the oracles of ../shared/oracles: the synthetic cases (constant, directional
// lights, the sky+sun cube read by a tiny reader for that one uncompressed EXR), and, on the
// SH of every real image (the oracles' double reference), evaluation at the 14 normals,
// deringing non-negativity and the irradiance error of the storage encodings.
// Images themselves are decoded in io/tests/data/sh_real_images_test.cpp (probekit::io).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/half.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/latlong.h"
#include "probekit/runtime/sh/lights.h"
#include "probekit/runtime/sh/project.h"
#include "probekit/runtime/sh/storage.h"
#include "probekit/runtime/sh/window.h"
#include "probekit/testing/shared_data.h"

namespace probekit {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using probekit::testing::shared_path;

json load(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

std::array<double, 27> oracle_coeffs(const json& rgb) {
  std::array<double, 27> c{};
  for (int ch = 0; ch < 3; ++ch) {
    for (int i = 0; i < 9; ++i) c[static_cast<std::size_t>(9 * ch + i)] = rgb.at(i).at(ch).get<double>();
  }
  return c;
}

RadianceSh to_sh(const std::array<double, 27>& c) {
  RadianceSh sh;
  for (int ch = 0; ch < 3; ++ch) {
    for (int i = 0; i < 9; ++i) sh.at(ch, i) = static_cast<float>(c[static_cast<std::size_t>(9 * ch + i)]);
  }
  return sh;
}

double worst_rel_c0(const std::array<double, 27>& a, const std::array<double, 27>& b) {
  double w = 0.0;
  for (std::size_t k = 0; k < 27; ++k) w = std::max(w, std::fabs(a[k] - b[k]) / std::fabs(b[k / 9 * 9]));
  return w;
}

std::array<double, 27> as_double(const RadianceSh& sh) {
  std::array<double, 27> c{};
  for (int ch = 0; ch < 3; ++ch) {
    for (int i = 0; i < 9; ++i) c[static_cast<std::size_t>(9 * ch + i)] = sh.at(ch, i);
  }
  return c;
}

Vec3 vec(const json& j) { return {j.at(0).get<float>(), j.at(1).get<float>(), j.at(2).get<float>()}; }

std::vector<Vec3> fibonacci_sphere(int count) {
  std::vector<Vec3> d(static_cast<std::size_t>(count));
  const double golden = kPiD * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < count; ++k) {
    const double y = 1.0 - 2.0 * (k + 0.5) / count, r = std::sqrt(1.0 - y * y);
    d[static_cast<std::size_t>(k)] = {static_cast<float>(r * std::cos(golden * k)), static_cast<float>(y),
                                      static_cast<float>(r * std::sin(golden * k))};
  }
  return d;
}

// ---- A reader for exactly the kind of file sky_sun_cube64.exr is: OpenEXR 2, scanline,
// uncompressed, FLOAT channels. Anything else fails the test (it is not a general EXR reader).
struct FloatExr {
  int width = 0, height = 0;
  std::vector<float> rgb;  // packed RGB, rows top to bottom
};

bool read_uncompressed_float_exr(const fs::path& path, FloatExr& out, std::string& why) {
  const std::vector<unsigned char> b = probekit::testing::read_file_bytes(path);
  std::size_t p = 0;
  const auto need = [&](std::size_t n) { return p + n <= b.size(); };
  const auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, b.data() + at, 4);  // the test machine is little-endian like the file
    return v;
  };
  if (!need(8) || u32(0) != 20000630u) return why = "not an OpenEXR file", false;
  if ((u32(4) & 0xffu) != 2u || (u32(4) & ~0xffu) != 0u) return why = "not a plain scanline EXR 2", false;
  p = 8;
  std::vector<std::pair<std::string, int>> channels;  // name, pixel type
  int compression = -1;
  int xmin = 0, ymin = 0, xmax = -1, ymax = -1;
  for (;;) {
    if (!need(1)) return why = "truncated header", false;
    if (b[p] == 0) {
      ++p;
      break;
    }
    const std::string name(reinterpret_cast<const char*>(&b[p]));
    p += name.size() + 1;
    if (!need(1)) return why = "truncated header", false;
    const std::string type(reinterpret_cast<const char*>(&b[p]));
    p += type.size() + 1;
    if (!need(4)) return why = "truncated header", false;
    const std::uint32_t size = u32(p);
    p += 4;
    if (!need(size)) return why = "truncated attribute", false;
    if (name == "channels") {
      std::size_t q = p;
      while (q < p + size && b[q] != 0) {
        const std::string ch(reinterpret_cast<const char*>(&b[q]));
        q += ch.size() + 1;
        channels.emplace_back(ch, static_cast<int>(u32(q)));
        q += 16;
      }
    } else if (name == "compression") {
      compression = b[p];
    } else if (name == "dataWindow") {
      xmin = static_cast<int>(u32(p));
      ymin = static_cast<int>(u32(p + 4));
      xmax = static_cast<int>(u32(p + 8));
      ymax = static_cast<int>(u32(p + 12));
    }
    p += size;
  }
  if (compression != 0) return why = "compressed", false;
  if (channels.size() != 3) return why = "expected exactly 3 channels", false;
  for (const auto& c : channels) {
    if (c.second != 2) return why = "expected FLOAT channels", false;
  }
  out.width = xmax - xmin + 1;
  out.height = ymax - ymin + 1;
  if (out.width <= 0 || out.height <= 0) return why = "bad data window", false;
  const auto w = static_cast<std::size_t>(out.width);
  out.rgb.assign(w * static_cast<std::size_t>(out.height) * 3, 0.0f);
  const std::size_t table = p;
  for (int line = 0; line < out.height; ++line) {
    if (!need(8 * static_cast<std::size_t>(out.height))) return why = "truncated offset table", false;
    std::uint64_t off = 0;
    std::memcpy(&off, b.data() + table + 8 * static_cast<std::size_t>(line), 8);
    if (off + 8 + 12 * w > b.size()) return why = "chunk out of range", false;
    const int y = static_cast<int>(u32(off)) - ymin;
    if (y < 0 || y >= out.height || u32(off + 4) != 12 * w) return why = "bad chunk", false;
    for (std::size_t c = 0; c < 3; ++c) {
      const std::string& name = channels[c].first;
      const std::size_t dst = name == "R" ? 0 : (name == "G" ? 1 : 2);
      for (std::size_t x = 0; x < w; ++x) {
        std::memcpy(&out.rgb[(static_cast<std::size_t>(y) * w + x) * 3 + dst], b.data() + off + 8 + (c * w + x) * 4, 4);
      }
    }
  }
  return true;
}

// ---- Synthetic oracles.

TEST(ShOracles, ConstantRadiance) {
  PROBEKIT_REQUIRE_SHARED("oracles/synthetic/sh_constant.json");
  const json o = load(shared_path("oracles/synthetic/sh_constant.json"));
  const auto expected = oracle_coeffs(o.at("sh_radiance_rgb"));
  std::vector<float> ones(static_cast<std::size_t>(64 * 64 * 6 * 3), 1.0f);
  const auto cube =
      project_cubemap_double(cube_from_vertical_strip(EnvImageView::rgb_f32(ones.data(), 64, 384), CubeLayout::gl));
  // The oracle's own cube64 c0 is exact to 1e-14; our weight tables are float: 1e-7.
  EXPECT_NEAR(cube[0], expected[0], 1e-7 * expected[0]);
  for (std::size_t k = 1; k < 9; ++k) EXPECT_NEAR(cube[k], 0.0, 1e-6);
  std::vector<float> ll(static_cast<std::size_t>(1024 * 512 * 3), 1.0f);
  const auto lat = project_latlong_double(EnvImageView::rgb_f32(ll.data(), 1024, 512));
  EXPECT_NEAR(lat[0], o.at("numeric_checks").at("own_latlong1024x512_exact_texel_solid_angle_c0").get<double>(), 1e-12);
  // google (float sums) is 3.7e-4 off at this size; we are at double rounding.
  EXPECT_LT(std::fabs(lat[0] - expected[0]), 1e-11);
  for (const json& e : o.at("irradiance")) {
    EXPECT_NEAR(eval_irradiance(to_sh(cube), vec(e.at("n"))).x, e.at("rgb").at(0).get<double>(), 2e-6);
  }
}

TEST(ShOracles, DirectionalLights) {
  PROBEKIT_REQUIRE_SHARED("oracles/synthetic/sh_directional.json");
  const json o = load(shared_path("oracles/synthetic/sh_directional.json"));
  int lights = 0;
  for (const json& light : o.at("lights")) {
    const json& dj = light.at("d");
    const Vec3 d{dj.at(0).get<float>(), dj.at(1).get<float>(), dj.at(2).get<float>()};
    const RadianceSh sh = sh_directional_light(d, {1, 1, 1});
    const auto expected = oracle_coeffs(light.at("sh_radiance_rgb"));
    for (std::size_t k = 0; k < 27; ++k) EXPECT_NEAR(as_double(sh)[k], expected[k], 1e-7) << lights << " " << k;
    const IrradianceSh irr = convolve_cosine(sh);
    for (const json& a : light.at("irradiance_along_angles_from_d")) {
      const double e = a.at("E_L2").get<double>();
      EXPECT_NEAR(eval_irradiance(irr, vec(a.at("n"))).y, e, 1e-6) << a.at("angle_deg");
      EXPECT_NEAR(e, a.at("E_L2_closed_form").get<double>(), 1e-12);
    }
    ++lights;
  }
  EXPECT_EQ(lights, 12);
}

class SkySunCube : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(shared_path("oracles/synthetic/sky_sun_cube64.exr"))) {
      GTEST_SKIP() << "shared test data not found: " << shared_path("oracles/synthetic").string();
    }
    oracle_ = load(shared_path("oracles/synthetic/sh_sky_sun_cube64.json"));
    std::string why;
    ASSERT_TRUE(read_uncompressed_float_exr(shared_path("oracles/synthetic/sky_sun_cube64.exr"), exr_, why)) << why;
    ASSERT_EQ(exr_.width, 64);
    ASSERT_EQ(exr_.height, 384);
  }
  CubeMapView cube() const {
    return cube_from_vertical_strip(EnvImageView::rgb_f32(exr_.rgb.data(), 64, 384), CubeLayout::gl);
  }
  json oracle_;
  FloatExr exr_;
};

TEST_F(SkySunCube, FloatAndDoubleProjectionMatchTheReference) {
  const auto ref = oracle_coeffs(oracle_.at("sh_radiance_rgb"));
  const auto dxm = oracle_coeffs(oracle_.at("sh_radiance_rgb_DirectXMath_SHProjectCubeMap"));
  for (const KernelChoice kernels : {KernelChoice::automatic, KernelChoice::portable}) {
    const char* name = kernels == KernelChoice::portable ? "portable" : "automatic";
    const double d = worst_rel_c0(project_cubemap_double(cube(), kernels), ref);
    const double f = worst_rel_c0(as_double(project_cubemap(cube(), kernels)), ref);
    std::ostringstream text;
    text << std::scientific << std::setprecision(2) << d << " (double), " << f << " (float)";
    RecordProperty(std::string("vs_reference_kernels_") + name, text.str());
    EXPECT_LT(d, 2e-7) << name;
    EXPECT_LT(f, 2e-7) << name;                    // the required bar is 2e-5
    EXPECT_LT(f * 100.0, worst_rel_c0(dxm, ref));  // DirectXMath: 5.9e-5
  }
  const RadianceSh sh = project_cubemap(cube());
  for (const json& e : oracle_.at("irradiance")) {
    const Vec3 got = eval_irradiance(sh, vec(e.at("n")));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], e.at("rgb").at(c).get<double>(), 2e-6 * 6.3);
  }
}

TEST_F(SkySunCube, HalfInputMatchesWithinHalfPrecision) {
  std::vector<std::uint16_t> h(exr_.rgb.size());
  for (std::size_t k = 0; k < h.size(); ++k) h[k] = float_to_half(exr_.rgb[k]);
  const auto ref = oracle_coeffs(oracle_.at("sh_radiance_rgb"));
  const auto got =
      project_cubemap_double(cube_from_vertical_strip(EnvImageView::rgb_f16(h.data(), 64, 384), CubeLayout::gl));
  EXPECT_LT(worst_rel_c0(got, ref), 4.9e-4);
  EXPECT_GT(worst_rel_c0(got, ref), 1e-7);  // it did read halves (rounding is visible)
}

TEST_F(SkySunCube, DeringedIsNonNegative) {
  const RadianceSh fixed = dering_sh(project_cubemap(cube()));
  const ShIrradianceExtrema e = sh_irradiance_extrema(fixed);
  for (int c = 0; c < 3; ++c) EXPECT_GE(e.min[c], 0.0f);
}

// ---- The SH of every real image (the oracles' double reference of the same definition).

struct RealOracle {
  std::string image;
  json j;
};

std::vector<RealOracle> real_oracles() {
  std::vector<RealOracle> out;
  const fs::path dir = shared_path("oracles/sh");
  if (!fs::exists(dir)) return out;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".json") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    json j = load(f);
    out.push_back({j.at("image").get<std::string>(), std::move(j)});
  }
  return out;
}

TEST(ShRealOracles, IrradianceAtTheFourteenNormals) {
  PROBEKIT_REQUIRE_SHARED("oracles/sh");
  const auto oracles = real_oracles();
  ASSERT_GE(oracles.size(), 15u);
  for (const RealOracle& o : oracles) {
    SCOPED_TRACE(o.image);
    const RadianceSh sh = to_sh(oracle_coeffs(o.j.at("sh_radiance_rgb")));
    const IrradianceSh irr = convolve_cosine(sh);
    std::vector<Vec3> normals;
    for (const json& e : o.j.at("irradiance")) normals.push_back(vec(e.at("n")));
    ASSERT_EQ(normals.size(), 14u);
    std::vector<Vec3> batched(normals.size());
    eval_irradiance_batch(irr, normals, batched);
    for (std::size_t k = 0; k < normals.size(); ++k) {
      const json& rgb = o.j.at("irradiance").at(k).at("rgb");
      const double scale = std::fabs(o.j.at("sh_radiance_rgb").at(0).at(1).get<double>()) * kPiD * 0.2820948;
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(eval_irradiance(irr, normals[k])[c], rgb.at(c).get<double>(), 1e-6 * scale + 1e-6);
        EXPECT_NEAR(batched[k][c], rgb.at(c).get<double>(), 1e-6 * scale + 1e-6);
      }
    }
  }
}

TEST(ShRealOracles, DeringingIsNonNegativeAndKeepsRingFreeImages) {
  PROBEKIT_REQUIRE_SHARED("oracles/sh");
  const std::vector<Vec3> dirs = fibonacci_sphere(20000);
  for (const RealOracle& o : real_oracles()) {
    SCOPED_TRACE(o.image);
    const RadianceSh sh = to_sh(oracle_coeffs(o.j.at("sh_radiance_rgb")));
    Vec3 t;
    const RadianceSh fixed = dering_sh(sh, 1e-4f, &t);
    const ShIrradianceExtrema before = sh_irradiance_extrema(sh), after = sh_irradiance_extrema(fixed);
    const IrradianceSh irr = convolve_cosine(fixed);
    for (int c = 0; c < 3; ++c) {
      EXPECT_GE(after.min[c], 0.0f);
      float sampled = INFINITY;
      for (const Vec3& n : dirs) sampled = std::min(sampled, eval_irradiance(irr, n)[c]);
      EXPECT_GE(sampled, 0.0f);
      // Only what rang is changed.
      if (before.min[c] > 1e-4f * before.max[c]) {
        EXPECT_EQ(t[c], 1.0f);
      }
      if (before.min[c] < 0.0f) {
        EXPECT_LT(t[c], 1.0f);
      }
    }
    // The contrast it costs: the peak irradiance over the mean (the directional part that
    // deringing scales down), and the minimum, in the green channel.
    const double mean = kPiD * 0.28209479177387814 * static_cast<double>(sh.at(1, 0));
    std::ostringstream s;
    s << std::setprecision(4) << "t " << t.x << " " << t.y << " " << t.z << "; G max/mean " << before.max.y / mean
      << " -> " << after.max.y / mean << ", G min/mean " << before.min.y / mean << " -> " << after.min.y / mean;
    RecordProperty(o.image, s.str());
  }
}

// Largest irradiance error of an encoding over many normals, relative to the channel's mean
// irradiance (pi c0 Y00) and to the irradiance at that normal.
struct EncodingError {
  double rel_mean = 0.0;
};

EncodingError encoding_error(const RadianceSh& sh, ShEncoding e, const std::vector<Vec3>& dirs) {
  std::vector<std::uint8_t> bytes(sh_encoded_size(e));
  encode_sh(sh, e, bytes);
  const RadianceSh back = decode_sh(e, bytes);
  const IrradianceSh a = convolve_cosine(sh), b = convolve_cosine(back);
  EncodingError err;
  for (int c = 0; c < 3; ++c) {
    const double mean = kPiD * 0.28209479177387814 * std::fabs(sh.at(c, 0));
    for (const Vec3& n : dirs) {
      const double d = std::fabs(static_cast<double>(eval_irradiance(a, n)[c]) - eval_irradiance(b, n)[c]);
      err.rel_mean = std::max(err.rel_mean, d / mean);
    }
  }
  return err;
}

TEST(ShRealOracles, StorageEncodingsStayWithinTheirStatedIrradianceError) {
  PROBEKIT_REQUIRE_SHARED("oracles/sh");
  const std::vector<Vec3> dirs = fibonacci_sphere(2000);
  double worst_half = 0.0, worst_compact = 0.0;
  for (const RealOracle& o : real_oracles()) {
    SCOPED_TRACE(o.image);
    const RadianceSh sh = to_sh(oracle_coeffs(o.j.at("sh_radiance_rgb")));
    EXPECT_EQ(encoding_error(sh, ShEncoding::float32, dirs).rel_mean, 0.0);
    const double h = encoding_error(sh, ShEncoding::half, dirs).rel_mean;
    const double q = encoding_error(sh, ShEncoding::compact32, dirs).rel_mean;
    worst_half = std::max(worst_half, h);
    worst_compact = std::max(worst_compact, q);
    std::ostringstream s;
    s << std::setprecision(3) << "half " << h << ", compact32 " << q << " (of mean irradiance)";
    RecordProperty(o.image, s.str());
    // docs/spherical-harmonics.md states: half <= 1e-3, compact32 <= 1e-2 of the mean irradiance.
    EXPECT_LT(h, 1e-3);
    EXPECT_LT(q, 1e-2);
  }
  std::cout << "worst irradiance error over the real images, relative to the mean: half " << worst_half
            << ", compact32 " << worst_compact << "\n";
}

}  // namespace
}  // namespace probekit
