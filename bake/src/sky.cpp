// Sky radiance: uniform, environment image (bilinear lat-long or cube lookup, rotation,
// intensity) and the Preetham-Shirley-Smits analytic daylight model with a directional sun.
#include "probekit/bake/sky.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "probekit/runtime/sh/cubemap.h"
#include "probekit/runtime/sh/latlong.h"
#include "probekit/runtime/sh/project.h"
#include "probekit/runtime/sh/rotate.h"

namespace probekit::bake {

namespace {

constexpr float kDegrees = kPi / 180.0f;

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

Vec3 sun_direction(float elevation_degrees, float azimuth_degrees) {
  const float el = elevation_degrees * kDegrees;
  const float az = azimuth_degrees * kDegrees;
  return normalize(Vec3{std::sin(az) * std::cos(el), std::sin(el), -std::cos(az) * std::cos(el)});
}

// ----------------------------------------------------------------------------------------------
// Environment images.

struct Sky::Environment {
  io::EnvironmentImage image;
  float intensity = 1.0f;
  Mat3 rotation;          // R: image direction -> world direction
  Mat3 inverse_rotation;  // R^T

  Vec3 texel(int face, int x, int y) const {
    const int n = image.image.width;
    return image.image.at(x, face * n + y);
  }

  // Bilinear lookup in a lat-long map: wraps around in u, clamps in v.
  Vec3 latlong(const Vec3& d) const {
    const int w = image.image.width;
    const int h = image.image.height;
    const LatLongUv uv = latlong_uv(d);
    const double fx = uv.u * w - 0.5;
    const double fy = std::clamp(uv.v * h - 0.5, 0.0, static_cast<double>(h - 1));
    const double x0f = std::floor(fx);
    const double y0f = std::floor(fy);
    const auto tx = static_cast<float>(fx - x0f);
    const auto ty = static_cast<float>(fy - y0f);
    const int x0 = ((static_cast<int>(x0f) % w) + w) % w;
    const int x1 = (x0 + 1) % w;
    const int y0 = static_cast<int>(y0f);
    const int y1 = std::min(y0 + 1, h - 1);
    const Vec3 top = image.image.at(x0, y0) * (1.0f - tx) + image.image.at(x1, y0) * tx;
    const Vec3 bottom = image.image.at(x0, y1) * (1.0f - tx) + image.image.at(x1, y1) * tx;
    return top * (1.0f - ty) + bottom * ty;
  }

  // Bilinear within the face the direction lands on, clamped at the face edges.
  Vec3 cube(const Vec3& d) const {
    const int n = image.face_size();
    const CubeTexel t = cube_direction_to_texel(CubeLayout::gl, d, n);
    const float fx = std::clamp((t.u + 1.0f) * 0.5f * static_cast<float>(n) - 0.5f, 0.0f, static_cast<float>(n - 1));
    const float fy = std::clamp((t.v + 1.0f) * 0.5f * static_cast<float>(n) - 0.5f, 0.0f, static_cast<float>(n - 1));
    const int x0 = static_cast<int>(fx);
    const int y0 = static_cast<int>(fy);
    const int x1 = std::min(x0 + 1, n - 1);
    const int y1 = std::min(y0 + 1, n - 1);
    const float tx = fx - static_cast<float>(x0);
    const float ty = fy - static_cast<float>(y0);
    const Vec3 top = texel(t.face, x0, y0) * (1.0f - tx) + texel(t.face, x1, y0) * tx;
    const Vec3 bottom = texel(t.face, x0, y1) * (1.0f - tx) + texel(t.face, x1, y1) * tx;
    return top * (1.0f - ty) + bottom * ty;
  }

  Vec3 radiance(const Vec3& world_d) const {
    const Vec3 d = inverse_rotation * world_d;
    const Vec3 v = image.layout == io::EnvironmentLayout::latlong ? latlong(d) : cube(d);
    // Non-finite texels (damaged files) must not poison a whole probe: they count as black,
    // as the SH projection treats them.
    const Vec3 safe{std::isfinite(v.x) ? v.x : 0.0f, std::isfinite(v.y) ? v.y : 0.0f, std::isfinite(v.z) ? v.z : 0.0f};
    return safe * intensity;
  }
};

// ----------------------------------------------------------------------------------------------
// Preetham, Shirley and Smits 1999: the Perez distribution F(theta, gamma) =
// (1 + A e^(B / cos theta)) (1 + C e^(D gamma) + E cos^2 gamma) for luminance Y and the
// chromaticities x and y, each normalised to its zenith value.

struct Sky::Preetham {
  AnalyticSkyParams params;
  Vec3 to_sun;
  float theta_sun = 0.0f;
  std::array<float, 5> perez_y{}, perez_cx{}, perez_cy{};
  float zenith_y = 0.0f, zenith_cx = 0.0f, zenith_cy = 0.0f;  // Y in cd/m^2
  Vec3 ground{};

  static float perez(const std::array<float, 5>& c, float cos_theta, float gamma) {
    const float cos_gamma = std::cos(gamma);
    return (1.0f + c[0] * std::exp(c[1] / std::max(cos_theta, 1e-3f))) *
           (1.0f + c[2] * std::exp(c[3] * gamma) + c[4] * cos_gamma * cos_gamma);
  }

  void init() {
    const float t = params.turbidity;
    to_sun = sun_direction(params.sun_elevation_degrees, params.sun_azimuth_degrees);
    theta_sun = (90.0f - params.sun_elevation_degrees) * kDegrees;
    perez_y = {0.1787f * t - 1.4630f, -0.3554f * t + 0.4275f, -0.0227f * t + 5.3251f, 0.1206f * t - 2.5771f,
               -0.0670f * t + 0.3703f};
    perez_cx = {-0.0193f * t - 0.2592f, -0.0665f * t + 0.0008f, -0.0004f * t + 0.2125f, -0.0641f * t - 0.8989f,
                -0.0033f * t + 0.0452f};
    perez_cy = {-0.0167f * t - 0.2608f, -0.0950f * t + 0.0092f, -0.0079f * t + 0.2102f, -0.0441f * t - 1.6537f,
                -0.0109f * t + 0.0529f};
    const float chi = (4.0f / 9.0f - t / 120.0f) * (kPi - 2.0f * theta_sun);
    zenith_y = ((4.0453f * t - 4.9710f) * std::tan(chi) - 0.2155f * t + 2.4192f) * 1000.0f;  // kcd -> cd
    const float s = theta_sun, s2 = s * s, s3 = s2 * s, t2 = t * t;
    zenith_cx = t2 * (0.00166f * s3 - 0.00375f * s2 + 0.00209f * s) +
                t * (-0.02903f * s3 + 0.06377f * s2 - 0.03202f * s + 0.00394f) +
                (0.11693f * s3 - 0.21196f * s2 + 0.06052f * s + 0.25886f);
    zenith_cy = t2 * (0.00275f * s3 - 0.00610f * s2 + 0.00317f * s) +
                t * (-0.04214f * s3 + 0.08970f * s2 - 0.04153f * s + 0.00516f) +
                (0.15346f * s3 - 0.26756f * s2 + 0.06670f * s + 0.26688f);

    // Horizontal illuminance of the sky dome by midpoint quadrature over (theta, phi), plus the
    // sun's, for the ground's radiance.
    constexpr int kTheta = 64, kPhi = 128;
    Vec3 e_h{};
    for (int i = 0; i < kTheta; ++i) {
      const float theta = (static_cast<float>(i) + 0.5f) * (0.5f * kPi / kTheta);
      const float weight = std::cos(theta) * std::sin(theta) * (0.5f * kPi / kTheta) * (2.0f * kPi / kPhi);
      for (int j = 0; j < kPhi; ++j) {
        const float phi = (static_cast<float>(j) + 0.5f) * (2.0f * kPi / kPhi);
        const Vec3 d{std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)};
        e_h += sky(d) * weight;
      }
    }
    e_h += params.sun_color * (params.sun_illuminance * std::max(0.0f, to_sun.y));
    ground = e_h * (params.ground_albedo / kPi);
  }

  // Radiance of the sky dome for d.y >= 0.
  Vec3 sky(const Vec3& d) const {
    const float cos_theta = std::max(d.y, 0.0f);
    const float gamma = std::acos(std::clamp(dot(d, to_sun), -1.0f, 1.0f));
    const float y = zenith_y * perez(perez_y, cos_theta, gamma) / perez(perez_y, 1.0f, theta_sun);
    const float cx = zenith_cx * perez(perez_cx, cos_theta, gamma) / perez(perez_cx, 1.0f, theta_sun);
    const float cy = zenith_cy * perez(perez_cy, cos_theta, gamma) / perez(perez_cy, 1.0f, theta_sun);
    if (!(cy > 0.0f) || !(y > 0.0f)) return {};
    // CIE xyY -> XYZ -> linear Rec.709 (sRGB primaries, D65).
    const float big_x = cx * y / cy;
    const float big_z = (1.0f - cx - cy) * y / cy;
    const Vec3 rgb{3.2406f * big_x - 1.5372f * y - 0.4986f * big_z, -0.9689f * big_x + 1.8758f * y + 0.0415f * big_z,
                   0.0557f * big_x - 0.2040f * y + 1.0570f * big_z};
    return max(rgb, Vec3{}) * params.sky_intensity;
  }

  Vec3 radiance(const Vec3& d) const { return d.y >= 0.0f ? sky(d) : ground; }
};

// ----------------------------------------------------------------------------------------------

Sky Sky::uniform(const Vec3& radiance) {
  Sky sky;
  sky.kind_ = SkyKind::uniform;
  sky.uniform_ = radiance;
  sky.description_ = "uniform (" + format_number(radiance.x) + ", " + format_number(radiance.y) + ", " +
                     format_number(radiance.z) + ")";
  return sky;
}

Result<Sky> Sky::environment(io::EnvironmentImage image, float intensity, float rotation_degrees,
                             const std::string& name) {
  if (!image.valid()) return Error{name, "sky", "the environment image is empty or not a cube of N x 6N"};
  if (!std::isfinite(intensity) || intensity < 0.0f) {
    return Error{name, "sky", "the sky intensity must be a finite number >= 0"};
  }
  if (!std::isfinite(rotation_degrees)) return Error{name, "sky", "the sky rotation must be finite"};
  auto env = std::make_shared<Environment>();
  const bool latlong = image.layout == io::EnvironmentLayout::latlong;
  const int w = image.image.width, h = image.image.height;
  env->image = std::move(image);
  env->intensity = intensity;
  env->rotation = to_mat3(quat_from_axis_angle({0.0f, 1.0f, 0.0f}, rotation_degrees * kDegrees));
  env->inverse_rotation = transpose(env->rotation);
  Sky sky;
  sky.kind_ = SkyKind::environment;
  sky.environment_ = std::move(env);
  sky.description_ = "environment " + name + " (" + (latlong ? "latlong " : "cube ") + std::to_string(w) + "x" +
                     std::to_string(h) + ", intensity " + format_number(intensity) + ", rotation " +
                     format_number(rotation_degrees) + " degrees)";
  // Radiance near the float range (an EXR of 3.4e38) projects to infinite SH: refused here,
  // where the file is known, rather than as a non-finite world after the bake.
  const RadianceSh sh = sky.radiance_sh();
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) {
      if (!std::isfinite(sh.at(c, i))) {
        return Error{name, "sky",
                     "the image's radiance (times the intensity) is too large: its SH projection overflows single "
                     "precision"};
      }
    }
  }
  return sky;
}

Result<Sky> Sky::analytic(const AnalyticSkyParams& params) {
  const auto bad = [](const std::string& what) { return Error{"", "analytic sky", what}; };
  if (!(params.sun_elevation_degrees >= 0.0f && params.sun_elevation_degrees <= 90.0f)) {
    return bad("the sun elevation must be between 0 and 90 degrees (the model has no night sky)");
  }
  if (!std::isfinite(params.sun_azimuth_degrees)) return bad("the sun azimuth must be finite");
  if (!(params.turbidity >= 1.7f && params.turbidity <= 10.0f)) return bad("the turbidity must be between 1.7 and 10");
  if (!(params.sun_illuminance >= 0.0f) || !std::isfinite(params.sun_illuminance)) {
    return bad("the sun illuminance must be a finite number >= 0");
  }
  if (!is_finite(params.sun_color) || params.sun_color.x < 0.0f || params.sun_color.y < 0.0f ||
      params.sun_color.z < 0.0f) {
    return bad("the sun colour must be finite and >= 0");
  }
  if (!(params.sky_intensity >= 0.0f) || !std::isfinite(params.sky_intensity)) {
    return bad("the sky intensity must be a finite number >= 0");
  }
  if (!(params.ground_albedo >= 0.0f && params.ground_albedo <= 1.0f))
    return bad("the ground albedo must be in [0, 1]");
  auto model = std::make_shared<Preetham>();
  model->params = params;
  model->init();
  Sky sky;
  sky.kind_ = SkyKind::analytic;
  sky.preetham_ = std::move(model);
  sky.description_ = "analytic (Preetham; sun elevation " + format_number(params.sun_elevation_degrees) + ", azimuth " +
                     format_number(params.sun_azimuth_degrees) + ", turbidity " + format_number(params.turbidity) +
                     ", sun " + format_number(params.sun_illuminance) + " lux, sky intensity " +
                     format_number(params.sky_intensity) + ")";
  return sky;
}

Vec3 Sky::radiance(const Vec3& d) const {
  switch (kind_) {
    case SkyKind::none: return {};
    case SkyKind::uniform: return uniform_;
    case SkyKind::environment: return environment_->radiance(d);
    case SkyKind::analytic: return preetham_->radiance(d);
  }
  return {};
}

std::optional<PunctualLight> Sky::sun() const {
  if (kind_ != SkyKind::analytic || !(preetham_->params.sun_illuminance > 0.0f)) return std::nullopt;
  PunctualLight light;
  light.type = scene::LightType::directional;
  light.intensity = preetham_->params.sun_color * preetham_->params.sun_illuminance;
  light.to_light = preetham_->to_sun;
  light.from_sky = true;
  return light;
}

std::uint64_t Sky::memory_bytes() const {
  return environment_ ? environment_->image.image.pixels.size() * sizeof(float) : 0;
}

RadianceSh Sky::radiance_sh() const {
  switch (kind_) {
    case SkyKind::none: return {};
    case SkyKind::uniform: {
      // The constant function projects onto Y_00 only: c_0 = L * 4 pi * Y_00 = 2 sqrt(pi) L.
      RadianceSh sh;
      const float k = 2.0f * std::sqrt(kPi);
      sh.ch[0][0] = uniform_.x * k;
      sh.ch[1][0] = uniform_.y * k;
      sh.ch[2][0] = uniform_.z * k;
      return sh;
    }
    case SkyKind::environment: {
      const io::ImageRgb& img = environment_->image.image;
      const EnvImageView view = EnvImageView::rgb_f32(img.pixels.data(), img.width, img.height);
      const RadianceSh local = environment_->image.layout == io::EnvironmentLayout::latlong
                                   ? project_latlong(view)
                                   : project_cubemap(cube_from_vertical_strip(view, CubeLayout::gl));
      return rotate_sh(local, environment_->rotation) * environment_->intensity;
    }
    case SkyKind::analytic: {
      constexpr int kFace = 64;
      std::vector<float> pixels(static_cast<std::size_t>(6 * kFace * kFace * 3));
      for (int f = 0; f < 6; ++f) {
        for (int y = 0; y < kFace; ++y) {
          for (int x = 0; x < kFace; ++x) {
            const Vec3 l = preetham_->radiance(cube_texel_direction(CubeLayout::gl, f, x, y, kFace));
            const std::size_t i = (static_cast<std::size_t>((f * kFace + y) * kFace + x)) * 3;
            pixels[i] = l.x;
            pixels[i + 1] = l.y;
            pixels[i + 2] = l.z;
          }
        }
      }
      return project_cubemap(
          cube_from_vertical_strip(EnvImageView::rgb_f32(pixels.data(), kFace, 6 * kFace), CubeLayout::gl));
    }
  }
  return {};
}

}  // namespace probekit::bake
