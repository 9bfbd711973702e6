// The shared sky options (sky_option.h).
#include "sky_option.h"

#include <cstdio>
#include <filesystem>
#include <utility>

#include "cli_args.h"
#include "command_registry.h"
#include "probekit/bake/hemisphere_sky.h"
#include "probekit/io/environment_io.h"

namespace probekit::cli {

void add_sky_options(CLI::App& cmd, SkyOptions& o) {
  cmd.add_option("--sky", o.sky,
                 "sky seen by rays that leave the scene: auto (default: the sky the glTF's scene extras describe, as "
                 "probekit track writes, else none), none (black), analytic (Preetham sky and sun), or an environment "
                 "image (.exr/.hdr, lat-long or cube)");
  cmd.add_option("--sky-intensity", o.intensity, "multiplies the sky's radiance (default 1)")
      ->check(finite_range(0.0f, 1e9f));
  cmd.add_option("--sky-rotation", o.rotation_degrees, "turns an environment sky about +Y, degrees (default 0)")
      ->check(finite_range(-3600.0f, 3600.0f));
  cmd.add_option("--sun-elevation", o.analytic.sun_elevation_degrees,
                 "analytic sky: sun above the horizon, degrees (default 45)")
      ->check(finite_range(0.0f, 90.0f));
  cmd.add_option("--sun-azimuth", o.analytic.sun_azimuth_degrees,
                 "analytic sky: sun azimuth from -Z towards +X, degrees (default 0)")
      ->check(finite_range(-3600.0f, 3600.0f));
  cmd.add_option("--turbidity", o.analytic.turbidity, "analytic sky: haze, 1.7 (clear) to 10 (hazy) (default 3)")
      ->check(finite_range(1.7f, 10.0f));
  cmd.add_option(
         "--sun-illuminance", o.analytic.sun_illuminance,
         "analytic sky: the sun's illuminance in lux, a directional light with shadows; 0: no sun (default 100000)")
      ->check(finite_range(0.0f, 1e9f));
}

std::string sky_file(const SkyOptions& o) {
  return o.sky == "auto" || o.sky == "none" || o.sky == "analytic" ? std::string() : o.sky;
}

bake::BakeLighting sky_lighting(const SkyOptions& o) {
  bake::BakeLighting l;
  const std::string file = sky_file(o);
  l.sky = file.empty() ? o.sky : "file";
  if (!file.empty()) {
    std::error_code ec;
    const std::filesystem::path absolute = std::filesystem::absolute(file, ec);
    l.sky_file = ec ? file : absolute.lexically_normal().string();
  }
  l.sky_intensity = o.intensity;
  l.sky_rotation_degrees = o.rotation_degrees;
  l.analytic = o.analytic;
  l.analytic.sky_intensity = o.intensity;
  return l;
}

std::string describe_sky(const SkyOptions& o) {
  char text[256];
  if (o.sky == "analytic") {
    std::snprintf(text, sizeof text,
                  "analytic (intensity %g, sun %g deg elevation, %g deg azimuth, turbidity %g, sun %g lux)",
                  static_cast<double>(o.intensity), static_cast<double>(o.analytic.sun_elevation_degrees),
                  static_cast<double>(o.analytic.sun_azimuth_degrees), static_cast<double>(o.analytic.turbidity),
                  static_cast<double>(o.analytic.sun_illuminance));
    return text;
  }
  if (o.sky == "none") return "none";
  if (!sky_file(o).empty()) {
    std::snprintf(text, sizeof text, " (intensity %g, rotation %g deg)", static_cast<double>(o.intensity),
                  static_cast<double>(o.rotation_degrees));
    return o.sky + text;
  }
  std::snprintf(text, sizeof text, "auto (intensity %g)", static_cast<double>(o.intensity));
  return text;
}

bake::Sky load_sky(const SkyOptions& o, const scene::Scene& scene, std::uint64_t memory_limit_bytes) {
  if (o.sky == "auto") {
    if (!scene.sky) return bake::Sky{};
    return bake::scene_sky({scene.sky->sky_radiance * o.intensity, scene.sky->ground_radiance * o.intensity});
  }
  if (o.sky == "none") return bake::Sky{};
  if (o.sky == "analytic") {
    bake::AnalyticSkyParams p = o.analytic;
    p.sky_intensity = o.intensity;
    return value_or_throw(bake::Sky::analytic(p));
  }
  io::ImageLimits limits;
  const std::uint64_t affordable = memory_limit_bytes / (3 * sizeof(float));  // the float RGB image
  if (memory_limit_bytes != 0 && affordable < limits.max_pixels) limits.max_pixels = affordable;
  auto read = io::read_environment(o.sky, limits);
  if (!read.ok() && read.error().kind == ErrorKind::limit && limits.max_pixels == affordable) {
    Error e = read.error();
    e.message += "; --memory-limit " + format_bytes(memory_limit_bytes) + " leaves room for " +
                 std::to_string(affordable) + " pixels";
    throw ToolError(e);
  }
  io::EnvironmentFile file = value_or_throw(std::move(read));
  return value_or_throw(bake::Sky::environment(std::move(file.environment), o.intensity, o.rotation_degrees, o.sky));
}

}  // namespace probekit::cli
