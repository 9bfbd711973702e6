// The lights a bake samples explicitly: KHR_lights_punctual lights (and an analytic sun) as
// delta lights, and emissive triangles as area lights.
//
// Units (docs/baking.md, "Light units"): probes hold radiance in the scene's emission unit,
// and glTF's photometric light units map onto it without extra factors:
//  - a directional light of intensity I lux puts irradiance E = I (times colour) on a surface
//    facing it;
//  - a point or spot light of I candela at distance d puts E = I / d^2 on a surface facing it
//    (inverse square law), times glTF's recommended range window
//    max(min(1 - (d / range)^4, 1), 0) when the light has a range;
//  - a spot light is further scaled by the KHR_lights_punctual reference cone curve:
//    t = clamp((cos(angle) - cos(outer)) / max(1e-3, cos(inner) - cos(outer)), 0, 1), scale t^2
//    (the spec's "steeper decline before levelling off" between the two cone angles);
//  - a Lambertian surface of albedo a under irradiance E reflects radiance a E / pi, so 1 lux on
//    a white surface gives 1 / pi in the emission unit (cd/m^2 when emission is read as nits).
// Realtime lights (scene::Light::baked == false) are left out entirely: the renderer draws them
// itself, and baking them too would count them twice.
//
// Emissive triangles are chosen with probability proportional to area x luminance of the
// material's emission factor (the emissive texture is evaluated at the sampled point, not in
// the weights), then a point uniformly on the triangle. The pdf of a light sample, and of a
// direction that happens to hit an emitter, in solid angle is p_triangle / area * d^2 / |cos|.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "probekit/bake/tracer.h"
#include "probekit/runtime/core/math.h"
#include "probekit/scene/scene.h"

namespace probekit::bake {

// A delta light in radiometric form.
struct PunctualLight {
  scene::LightType type = scene::LightType::point;
  Vec3 intensity{};  // colour x intensity: lux for directional lights, candela otherwise
  Vec3 position{};   // point and spot
  Vec3 to_light{};   // directional: unit direction from the scene towards the light
  Vec3 spot_axis{};  // spot: unit direction the light shines
  float range = std::numeric_limits<float>::infinity();
  float cone_scale = 1.0f;   // spot: 1 / max(1e-3, cos(inner) - cos(outer))
  float cone_offset = 0.0f;  // spot: -cos(outer) * cone_scale
  bool from_sky = false;     // the analytic sky's sun rather than a scene light
};

// How a punctual light reaches a point.
struct LightIncidence {
  Vec3 direction{};       // unit, from the point towards the light
  float distance = 0.0f;  // to the light; infinity for directional lights
  Vec3 irradiance{};      // on a surface facing the light, before shadowing; zero when out of reach
};

// glTF's range window and inverse square law, and the spot cone: see the top of this file.
// Returns false (and leaves out undefined) when the light contributes nothing at p.
bool punctual_incidence(const PunctualLight& light, const Vec3& p, LightIncidence& out);

// The reference cone curve alone, for cd = cos(angle from the spot axis).
float spot_cone_attenuation(const PunctualLight& light, float cd);

// Builds the PunctualLight of a scene light (any light type, baked or not).
PunctualLight make_punctual_light(const scene::Light& light);

// A point sampled on an emissive triangle.
struct EmitterSample {
  Vec3 position{};
  Vec3 normal{};          // unit front normal of the triangle
  Vec3 emission{};        // radiance leaving its front side at the point
  float pdf_area = 0.0f;  // probability density per unit area (triangle choice included)
  bool double_sided = false;
  std::uint32_t mesh = kNoHit;
  std::uint32_t triangle = 0;
};

class LightSet {
 public:
  // Collects the baked punctual lights of the scene, optionally a sun, and the emissive
  // triangles of the traced scene. tracer.scene() is the scene used.
  LightSet(const Tracer& tracer, std::span<const PunctualLight> extra_lights = {});

  std::span<const PunctualLight> punctual() const { return punctual_; }
  bool has_emitters() const { return !emitter_cdf_.empty(); }
  std::size_t emitter_count() const { return emitter_cdf_.size(); }
  std::size_t realtime_lights_skipped() const { return realtime_skipped_; }

  // Picks an emissive triangle with u_select and a point on it with (u1, u2), all in [0, 1).
  // Requires has_emitters().
  EmitterSample sample_emitter(float u_select, float u1, float u2) const;

  // The area density with which sample_emitter produces points of this triangle: its choice
  // probability over its area (0 for a triangle that is not an emitter).
  float emitter_pdf_area(std::uint32_t mesh, std::uint32_t triangle) const;

 private:
  const Tracer* tracer_;
  std::vector<PunctualLight> punctual_;
  std::size_t realtime_skipped_ = 0;
  // Emissive triangles in scene order, their cumulative weights (normalised to end at 1), and
  // for each mesh the index of its first emissive triangle (or -1).
  struct Emitter {
    Vec3 p0, e1, e2;  // the triangle: p0 + b1 e1 + b2 e2
    Vec3 normal;      // unit front normal
    Vec3 emission;    // the constant emission, when not textured
    std::uint32_t mesh;
    std::uint32_t triangle;
    float probability;
    float area;
    float pdf_area;
    bool textured;
    bool double_sided;
  };
  std::vector<Emitter> emitters_;
  std::vector<float> emitter_cdf_;
  std::vector<std::int64_t> mesh_first_emitter_;
};

}  // namespace probekit::bake
