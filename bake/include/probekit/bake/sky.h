// The sky: radiance arriving from infinitely far away along rays that leave the scene.
//
// Kinds:
//  - none: black (indoor scenes, or scenes lit only by their own lights);
//  - uniform: one radiance in every direction (the white-furnace tests use it);
//  - environment: an HDR image (io::EnvironmentImage, lat-long or cube, glTF frame) scaled by
//    an intensity and turned about +Y by a rotation: the sky radiance along direction d is
//    intensity * image(R^T d) with R the rotation by `rotation_degrees` about +Y (positive turns
//    -Z towards -X: what the image shows at -Z appears at R(-Z)). Looked up bilinearly.
//  - analytic: the Preetham, Shirley and Smits daylight model ("A Practical Analytic Model for
//    Daylight", SIGGRAPH 1999): Perez sky luminance and chromaticity from the turbidity and the
//    sun position, in cd/m^2 (nits), converted from CIE xyY to linear Rec.709 and scaled by
//    sky_intensity; below the horizon a uniform ground of radiance ground_albedo * E_h / pi, with
//    E_h the horizontal illuminance of sky and sun. The sun itself is a directional light of
//    sun_illuminance lux (sun()), sampled with shadow rays like the scene's lights: a disc of
//    half a degree would be found by chance only, and its radiance does not fit a 16F texel.
//
// Sun position: elevation above the horizon (0..90 degrees) and azimuth measured from -Z towards
// +X (seen from above, clockwise): the direction towards the sun is
// (sin(az) cos(el), sin(el), -cos(az) cos(el)).
//
// A Sky is immutable and cheap to copy (an environment image is shared); safe from any thread.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "probekit/bake/lights.h"
#include "probekit/io/environment.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/types.h"

namespace probekit::bake {

enum class SkyKind { none, uniform, environment, analytic };

struct AnalyticSkyParams {
  float sun_elevation_degrees = 45.0f;  // [0, 90]
  float sun_azimuth_degrees = 0.0f;     // any; from -Z towards +X
  float turbidity = 3.0f;               // [1.7, 10]: 2 very clear, 3 clear, 6 hazy, 10 overcast-like
  float sun_illuminance = 100000.0f;    // lux on a surface facing the sun; 0 leaves the sun out
  Vec3 sun_color{1.0f, 1.0f, 1.0f};     // linear RGB multiplier of the sun
  float sky_intensity = 1.0f;           // multiplies the Preetham radiance (nits)
  float ground_albedo = 0.2f;           // [0, 1], the ground seen below the horizon
};

class Sky {
 public:
  Sky() = default;  // none: black

  static Sky uniform(const Vec3& radiance);
  // name is used in errors and the bake log (the file the image came from). The image must be
  // valid(); intensity >= 0 and finite, rotation finite.
  static Result<Sky> environment(io::EnvironmentImage image, float intensity, float rotation_degrees,
                                 const std::string& name);
  // Checks the parameter ranges above.
  static Result<Sky> analytic(const AnalyticSkyParams& params);

  SkyKind kind() const { return kind_; }
  // Radiance arriving from direction d (unit), sun excluded.
  Vec3 radiance(const Vec3& d) const;
  // The analytic sun as a directional light (none for the other kinds or a zero illuminance).
  std::optional<PunctualLight> sun() const;
  // The L2 projection of radiance() over the sphere (sun excluded): exact projection of the
  // image's texels (then rotated and scaled) for environments, of a 6 x 64^2 rendering for the
  // analytic sky.
  RadianceSh radiance_sh() const;
  // A one-line description for logs: "environment sky.exr (latlong 2048x1024, intensity 1, rotation 0)".
  const std::string& description() const { return description_; }
  // Bytes its environment image holds (0 for the other kinds), for a bake's memory estimate.
  std::uint64_t memory_bytes() const;

 private:
  struct Environment;
  struct Preetham;

  SkyKind kind_ = SkyKind::none;
  Vec3 uniform_{};
  std::shared_ptr<const Environment> environment_;
  std::shared_ptr<const Preetham> preetham_;
  std::string description_ = "none";
};

// The unit direction towards a sun at this elevation and azimuth (degrees), convention above.
Vec3 sun_direction(float elevation_degrees, float azimuth_degrees);

}  // namespace probekit::bake
