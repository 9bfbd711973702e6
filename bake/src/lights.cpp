// Punctual-light incidence (KHR_lights_punctual units and falloffs) and the emissive-triangle
// distribution for next-event estimation (lights.h).
#include "probekit/bake/lights.h"

#include <algorithm>
#include <cmath>

#include "probekit/bake/sampling.h"

namespace probekit::bake {

PunctualLight make_punctual_light(const scene::Light& light) {
  PunctualLight out;
  out.type = light.type;
  out.intensity = light.color * light.intensity;
  out.position = light.position;
  out.range = light.range;
  const Vec3 shine = normalize(light.direction);
  out.to_light = -shine;
  out.spot_axis = shine;
  if (light.type == scene::LightType::spot) {
    const float cos_outer = std::cos(light.outer_cone_angle);
    const float cos_inner = std::cos(light.inner_cone_angle);
    out.cone_scale = 1.0f / std::max(1e-3f, cos_inner - cos_outer);
    out.cone_offset = -cos_outer * out.cone_scale;
  }
  return out;
}

float spot_cone_attenuation(const PunctualLight& light, float cd) {
  const float t = std::clamp(cd * light.cone_scale + light.cone_offset, 0.0f, 1.0f);
  return t * t;
}

bool punctual_incidence(const PunctualLight& light, const Vec3& p, LightIncidence& out) {
  if (light.type == scene::LightType::directional) {
    out.direction = light.to_light;
    out.distance = kInfinity;
    out.irradiance = light.intensity;
    return max_component(out.irradiance) > 0.0f;
  }
  const Vec3 d = light.position - p;
  const float dist2 = dot(d, d);
  if (!(dist2 > 0.0f)) return false;  // at the light itself: no defined direction
  const float dist = std::sqrt(dist2);
  if (!(dist < light.range)) return false;
  out.direction = d * (1.0f / dist);
  out.distance = dist;
  float scale = 1.0f / dist2;
  if (std::isfinite(light.range)) {
    const float r = dist / light.range;
    const float r2 = r * r;
    scale *= std::clamp(1.0f - r2 * r2, 0.0f, 1.0f);
  }
  if (light.type == scene::LightType::spot) scale *= spot_cone_attenuation(light, dot(light.spot_axis, -out.direction));
  out.irradiance = light.intensity * scale;
  return scale > 0.0f && max_component(out.irradiance) > 0.0f;
}

LightSet::LightSet(const Tracer& tracer, std::span<const PunctualLight> extra_lights) : tracer_(&tracer) {
  const scene::Scene& scene = tracer.scene();
  for (const scene::Light& light : scene.lights) {
    if (!light.baked) {
      ++realtime_skipped_;
      continue;
    }
    PunctualLight l = make_punctual_light(light);
    if (max_component(l.intensity) > 0.0f) punctual_.push_back(l);
  }
  for (const PunctualLight& l : extra_lights) {
    if (max_component(l.intensity) > 0.0f) punctual_.push_back(l);
  }

  mesh_first_emitter_.assign(scene.meshes.size(), -1);
  double total = 0.0;
  std::vector<double> weights;
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const scene::Mesh& mesh = scene.meshes[m];
    if (mesh.material >= scene.materials.size()) continue;
    const scene::Material& material = scene.materials[mesh.material];
    const float power = luminance(material.emission_factor());
    if (!material.emissive() || !(power > 0.0f)) continue;
    mesh_first_emitter_[m] = static_cast<std::int64_t>(emitters_.size());
    const auto mi = static_cast<std::uint32_t>(m);
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
      const auto tri = static_cast<std::uint32_t>(t);
      const float area = tracer.triangle_area(mi, tri);
      Emitter e;
      e.p0 = tracer.point_at(mi, tri, 0.0f, 0.0f);
      e.e1 = tracer.point_at(mi, tri, 1.0f, 0.0f) - e.p0;
      e.e2 = tracer.point_at(mi, tri, 0.0f, 1.0f) - e.p0;
      e.normal = tracer.front_normal(mi, tri);
      e.emission = material.emission_factor();
      e.mesh = mi;
      e.triangle = tri;
      e.probability = 0.0f;
      e.area = area;
      e.textured = material.emissive_texture.present();
      e.double_sided = material.double_sided;
      emitters_.push_back(e);
      const double w = static_cast<double>(area) * static_cast<double>(power);
      weights.push_back(w);
      total += w;
    }
  }
  if (!(total > 0.0)) {
    emitters_.clear();
    std::fill(mesh_first_emitter_.begin(), mesh_first_emitter_.end(), -1);
    return;
  }
  emitter_cdf_.resize(emitters_.size());
  double running = 0.0;
  for (std::size_t i = 0; i < emitters_.size(); ++i) {
    emitters_[i].probability = static_cast<float>(weights[i] / total);
    running += weights[i];
    emitter_cdf_[i] = static_cast<float>(running / total);
  }
  emitter_cdf_.back() = 1.0f;
  for (Emitter& e : emitters_) e.pdf_area = e.area > 0.0f ? e.probability / e.area : 0.0f;
}

EmitterSample LightSet::sample_emitter(float u_select, float u1, float u2) const {
  // The first triangle whose cumulative weight exceeds u_select; zero-weight triangles (zero
  // area) have an empty interval and are never chosen.
  const auto it = std::upper_bound(emitter_cdf_.begin(), emitter_cdf_.end(), u_select);
  const std::size_t i =
      std::min<std::size_t>(static_cast<std::size_t>(it - emitter_cdf_.begin()), emitters_.size() - 1);
  const Emitter& e = emitters_[i];
  const Barycentric b = sample_uniform_triangle(u1, u2);
  EmitterSample s;
  s.mesh = e.mesh;
  s.triangle = e.triangle;
  s.position = e.p0 + e.e1 * b.b1 + e.e2 * b.b2;
  s.normal = e.normal;
  s.emission = e.textured ? tracer_->emission_at(e.mesh, e.triangle, b.b1, b.b2) : e.emission;
  s.pdf_area = e.pdf_area;
  s.double_sided = e.double_sided;
  return s;
}

float LightSet::emitter_pdf_area(std::uint32_t mesh, std::uint32_t triangle) const {
  if (mesh >= mesh_first_emitter_.size()) return 0.0f;
  const std::int64_t first = mesh_first_emitter_[mesh];
  if (first < 0) return 0.0f;
  const auto i = static_cast<std::size_t>(first) + triangle;
  return i < emitters_.size() ? emitters_[i].pdf_area : 0.0f;
}

}  // namespace probekit::bake
