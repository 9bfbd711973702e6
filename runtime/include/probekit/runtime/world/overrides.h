// Local lighting overrides: lights an artist attaches to a volume so that, inside it, they are
// added as SH to whatever the world lookup samples there (weighted by the volume's fade weight).
//
// Units follow docs/conventions.md: radiance in the scene-referred units of the probes,
// a directional light given by the illuminance it puts on a surface facing it. All positions and
// directions are in world space (the lights do not move with the volume's box). Colours are RGB
// and may be negative: a negative light darkens (an artist's tool; the sum can ring negative).
//
// Directional and ambient lights do not depend on where in the volume the query is, so they are
// projected once (constant_override_sh). Area lights are projected at the query point
// (area_override_sh): a sphere subtends a cap that shrinks with distance, a rectangle a
// spherical quadrilateral.
#pragma once

#include <vector>

#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/types.h"

namespace probekit {

// A distant light: illuminance (lux, RGB) on a surface facing it, arriving from `direction`
// (unit vector from the lit point towards the light).
struct DirectionalOverride {
  Vec3 direction{0, 1, 0};
  Vec3 illuminance{};
  friend constexpr bool operator==(const DirectionalOverride&, const DirectionalOverride&) = default;
};

// Uniform radiance from every direction: a surface with any normal receives pi * radiance.
struct AmbientOverride {
  Vec3 radiance{};
  friend constexpr bool operator==(const AmbientOverride&, const AmbientOverride&) = default;
};

// A sphere of uniform surface radiance (a bulb, a glowing sign seen from afar).
struct SphereLightOverride {
  Vec3 centre{};
  float radius = 0.1f;  // metres, > 0
  Vec3 radiance{};
  friend constexpr bool operator==(const SphereLightOverride&, const SphereLightOverride&) = default;
};

// A rectangle of uniform surface radiance: corners centre +- half_u +- half_v (half_u and half_v
// perpendicular, non-zero). It emits on the side its normal cross(half_u, half_v) points to,
// or on both sides when two_sided (a light panel, a lit window, a billboard).
struct RectLightOverride {
  Vec3 centre{};
  Vec3 half_u{0.5f, 0, 0};
  Vec3 half_v{0, 0, 0.5f};
  Vec3 radiance{};
  bool two_sided = false;
  friend constexpr bool operator==(const RectLightOverride&, const RectLightOverride&) = default;
};

struct LightingOverrides {
  std::vector<DirectionalOverride> directional;
  std::vector<AmbientOverride> ambient;
  std::vector<SphereLightOverride> spheres;
  std::vector<RectLightOverride> rectangles;

  bool empty() const { return directional.empty() && ambient.empty() && spheres.empty() && rectangles.empty(); }
  bool has_area_lights() const { return !spheres.empty() || !rectangles.empty(); }
  std::size_t size() const { return directional.size() + ambient.size() + spheres.size() + rectangles.size(); }
  friend bool operator==(const LightingOverrides&, const LightingOverrides&) = default;
};

// The SH of the directional and ambient overrides (they are the same at every point).
RadianceSh constant_override_sh(const LightingOverrides& overrides);

// The SH of the sphere and rectangle overrides as seen from point p (their sum).
RadianceSh area_override_sh(const LightingOverrides& overrides, const Vec3& p);

// One sphere light seen from p: a cap of half-angle asin(radius / distance) around the direction
// to the centre (sh_spherical_light). A point inside the sphere sees it as from its surface (a
// hemisphere towards the centre), so the result is continuous across the surface.
RadianceSh sphere_light_sh(const SphereLightOverride& light, const Vec3& p);

// One rectangle light seen from p, projected exactly (no sampling): solid angle and the first and
// second moments of direction over the spherical quadrilateral it subtends. Zero behind a
// one-sided light and on the light's plane. Continuous in p except across the rectangle itself
// (a point passing through an emitting panel).
RadianceSh rect_light_sh(const RectLightOverride& light, const Vec3& p);

}  // namespace probekit
