// Hand-built scenes for the baker's tests: quads and boxes with Lambertian and emissive
// materials, and helpers to bake single probes.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/bake/bake.h"
#include "probekit/bake/capture.h"
#include "probekit/bake/lights.h"
#include "probekit/bake/path_tracer.h"
#include "probekit/bake/sky.h"
#include "probekit/bake/tracer.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/scene/scene.h"

namespace probekit::bake::testing {

// A material of this albedo and emitted radiance (any magnitude: the factor is normalised and
// the rest goes into the emissive strength, as KHR_materials_emissive_strength does).
inline std::uint32_t add_material(scene::Scene& s, const Vec3& albedo, const Vec3& emission = {},
                                  bool double_sided = false) {
  scene::Material m;
  m.name = "material" + std::to_string(s.materials.size());
  m.base_color_factor = {albedo.x, albedo.y, albedo.z, 1.0f};
  const float peak = std::max({emission.x, emission.y, emission.z});
  if (peak > 0.0f) {
    m.emissive_factor = emission * (1.0f / peak);
    m.emissive_strength = peak;
  }
  m.double_sided = double_sided;
  s.materials.push_back(m);
  return static_cast<std::uint32_t>(s.materials.size() - 1);
}

// A parallelogram corner, corner + u, corner + u + v, corner + v; its front faces cross(u, v).
inline void add_quad(scene::Scene& s, std::uint32_t material, const Vec3& corner, const Vec3& u, const Vec3& v) {
  scene::Mesh mesh;
  mesh.name = "quad" + std::to_string(s.meshes.size());
  mesh.material = material;
  mesh.positions = {corner, corner + u, corner + u + v, corner + v};
  mesh.indices = {0, 1, 2, 0, 2, 3};
  s.meshes.push_back(std::move(mesh));
}

// An axis-aligned box of six quads whose fronts face outwards (inward = false) or inwards.
inline void add_box(scene::Scene& s, std::uint32_t material, const Vec3& lo, const Vec3& hi, bool inward) {
  const Vec3 d = hi - lo;
  const Vec3 X{d.x, 0, 0}, Y{0, d.y, 0}, Z{0, 0, d.z};
  struct Face {
    Vec3 corner, u, v;
  };
  const Face faces[6] = {
      {{hi.x, lo.y, lo.z}, Y, Z},  // +X
      {{lo.x, lo.y, lo.z}, Z, Y},  // -X
      {{lo.x, hi.y, lo.z}, Z, X},  // +Y
      {{lo.x, lo.y, lo.z}, X, Z},  // -Y
      {{lo.x, lo.y, hi.z}, X, Y},  // +Z
      {{lo.x, lo.y, lo.z}, Y, X},  // -Z
  };
  for (const Face& f : faces) {
    if (inward) {
      add_quad(s, material, f.corner, f.v, f.u);
    } else {
      add_quad(s, material, f.corner, f.u, f.v);
    }
  }
}

inline void finish(scene::Scene& s) {
  s.source = "test-scene";
  scene::update_bounds(s);
  const auto status = scene::validate_scene(s);
  ASSERT_TRUE(status.ok()) << status.error().to_string();
}

// Everything needed to trace a hand-built scene.
struct TraceRig {
  std::unique_ptr<Tracer> tracer;
  std::unique_ptr<LightSet> lights;
  Sky sky;
  std::unique_ptr<PathTracer> paths;

  TraceRig(const scene::Scene& s, const PathSettings& settings, Sky sky_in = {}) : sky(std::move(sky_in)) {
    auto t = Tracer::create(s);
    EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().to_string());
    tracer = std::move(t.value());
    std::vector<PunctualLight> extra;
    if (auto sun = sky.sun()) extra.push_back(*sun);
    lights = std::make_unique<LightSet>(*tracer, extra);
    paths = std::make_unique<PathTracer>(*tracer, *lights, sky, settings);
  }
};

// Irradiance of radiance SH at a normal, per channel.
inline Vec3 irradiance(const RadianceSh& sh, const Vec3& n) { return eval_irradiance(sh, normalize(n)); }

// A volume description of one probe at p (a tiny box around it).
inline scene::VolumeDescription single_probe_volume(const Vec3& p, const std::string& name = "probe") {
  scene::VolumeDescription d;
  d.name = name;
  d.source = name;
  d.box.centre = p;
  d.box.half_extents = {0.05f, 0.05f, 0.05f};
  d.density = {1, 1, 1};
  d.fade_distance = {0.05f, 0.05f, 0.05f};
  return d;
}

// A volume description of a density grid over a box, fading over a quarter of each half extent.
inline scene::VolumeDescription grid_volume(const std::string& name, const Vec3& centre, const Vec3& half,
                                            ProbeGridDims density) {
  scene::VolumeDescription d;
  d.name = name;
  d.source = "test";
  d.box.centre = centre;
  d.box.half_extents = half;
  d.density = density;
  d.fade_distance = half * 0.25f;
  d.environment_capture_point = centre;
  return d;
}

// A closed 4 m room (inward walls) lit by an emissive lamp under the ceiling, with a solid
// single-sided block of half size block_half at its centre (probes inside it are invalid).
inline scene::Scene lamp_room(float block_half) {
  scene::Scene s;
  const auto wall = add_material(s, {0.7f, 0.6f, 0.5f});
  const auto lamp = add_material(s, {0, 0, 0}, {8, 8, 8});
  const auto block = add_material(s, {0.2f, 0.4f, 0.6f});
  add_box(s, wall, {-2, -2, -2}, {2, 2, 2}, true);
  add_quad(s, lamp, {-0.5f, 1.95f, -0.5f}, {1.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f});
  add_box(s, block, {-block_half, -block_half, -block_half}, {block_half, block_half, block_half}, false);
  return s;
}

}  // namespace probekit::bake::testing
