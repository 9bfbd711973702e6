// Wavefront path tracing with next-event estimation and MIS (path_tracer.h).
#include "probekit/bake/path_tracer.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "probekit/bake/rng.h"
#include "probekit/bake/sampling.h"
#include "probekit/runtime/sh/lights.h"

namespace probekit::bake {

namespace {

// Shadow rays end a relative 1e-4 short of their light (ten float steps of the distance at
// any scale): a point light has no surface to hit, and the surface of an emissive triangle
// aimed at must not stop the ray aimed at it.
constexpr float kShadowRayShorten = 1.0f - 1e-4f;

struct PathState {
  Vec3 throughput{1.0f, 1.0f, 1.0f};
  Vec3 radiance{};
  Rng rng;
  float bsdf_pdf = 0.0f;  // solid-angle pdf of the direction that led to the next vertex
};

Vec3 finite_or_zero(const Vec3& v) { return is_finite(v) ? v : Vec3{}; }

}  // namespace

struct PathWorkspace::Buffers {
  std::vector<PathState> paths;
  std::vector<RTCRayHit> rays;
  std::vector<RTCRayHit> next_rays;
  std::vector<std::uint32_t> active;       // path index of rays[k]
  std::vector<std::uint32_t> next_active;
  std::vector<RTCRay> shadow;
  std::vector<Vec3> shadow_contribution;
  std::vector<std::uint32_t> shadow_path;
};

PathWorkspace::PathWorkspace() : buffers_(std::make_unique<Buffers>()) {}
PathWorkspace::~PathWorkspace() = default;
PathWorkspace::PathWorkspace(PathWorkspace&&) noexcept = default;
PathWorkspace& PathWorkspace::operator=(PathWorkspace&&) noexcept = default;

std::size_t PathWorkspace::max_bytes(std::size_t punctual_lights) {
  const std::size_t per_path = sizeof(PathState) + 2 * sizeof(RTCRayHit) + 2 * sizeof(std::uint32_t) +
                               (punctual_lights + 1) * (sizeof(RTCRay) + sizeof(Vec3) + sizeof(std::uint32_t));
  return kPathChunk * per_path;
}

PathTracer::PathTracer(const Tracer& tracer, const LightSet& lights, const Sky& sky, const PathSettings& settings)
    : tracer_(&tracer), lights_(&lights), sky_(&sky), settings_(settings) {}

void PathTracer::trace(std::span<const CameraRay> rays, std::span<Vec3> radiance, std::span<PrimaryHit> primary,
                       PathWorkspace& workspace, RayCounts& counts, RayCoherence primary_coherence) const {
  assert(radiance.size() == rays.size());
  assert(primary.empty() || primary.size() == rays.size());
  PathWorkspace::Buffers& b = workspace.buffers();
  const bool emitter_nee = settings_.sample_emitters && lights_->has_emitters();
  const std::span<const PunctualLight> punctual = lights_->punctual();

  for (std::size_t chunk_begin = 0; chunk_begin < rays.size(); chunk_begin += kPathChunk) {
    const std::size_t count = std::min(kPathChunk, rays.size() - chunk_begin);
    b.paths.assign(count, PathState{});
    b.rays.resize(count);
    b.next_rays.resize(count);
    b.active.resize(count);
    b.next_active.resize(count);
    if (!primary.empty()) std::fill_n(primary.begin() + static_cast<std::ptrdiff_t>(chunk_begin), count, PrimaryHit{});
    for (std::size_t i = 0; i < count; ++i) {
      const CameraRay& cr = rays[chunk_begin + i];
      b.paths[i].rng = Rng(cr.key);
      set_ray_hit(b.rays[i], cr.origin, cr.direction);
      b.active[i] = static_cast<std::uint32_t>(i);
    }
    std::size_t active = count;

    for (std::uint32_t depth = 0; active > 0; ++depth) {
      tracer_->intersect(std::span<RTCRayHit>(b.rays.data(), active),
                         depth == 0 ? primary_coherence : RayCoherence::incoherent);
      counts.intersect += active;
      b.shadow.clear();
      b.shadow_contribution.clear();
      b.shadow_path.clear();
      std::size_t next = 0;

      for (std::size_t k = 0; k < active; ++k) {
        const RTCRayHit& rh = b.rays[k];
        const std::uint32_t pi = b.active[k];
        PathState& path = b.paths[pi];
        const Vec3 dir{rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z};

        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
          path.radiance += mul(path.throughput, sky_->radiance(dir));
          continue;  // primary[] keeps its "miss" value
        }
        const SurfaceInteraction si = tracer_->interaction(dir, rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v);
        if (depth == 0 && !primary.empty()) {
          PrimaryHit& ph = primary[chunk_begin + pi];
          ph.hit = true;
          ph.distance = rh.ray.tfar;
          ph.back_face = si.back_face_black;
        }
        if (si.back_face_black) continue;

        if (si.emission.x > 0.0f || si.emission.y > 0.0f || si.emission.z > 0.0f) {
          // The density with which emitter sampling from the ray's origin would have found this
          // point, in solid angle.
          float pdf_light = 0.0f;
          if (emitter_nee || (depth == 0 && !primary.empty())) {
            const float cos_light = std::fabs(dot(si.geometric_normal, dir));
            const float pdf_area = lights_->emitter_pdf_area(rh.hit.geomID, rh.hit.primID);
            const float t = rh.ray.tfar;
            pdf_light = cos_light > 0.0f ? pdf_area * t * t / cos_light : 0.0f;
          }
          float weight = 1.0f;
          if (depth > 0 && emitter_nee) {
            // The same emitter could have been reached by the light sample at the previous
            // vertex: weight this (BSDF-sampled) estimate by the power heuristic.
            weight = power_heuristic(path.bsdf_pdf, pdf_light);
          }
          if (depth == 0 && !primary.empty()) {
            PrimaryHit& ph = primary[chunk_begin + pi];
            ph.emission = si.emission;
            ph.emitter_pdf = pdf_light;
          }
          path.radiance += mul(path.throughput, si.emission) * weight;
        }
        if (depth >= settings_.max_bounces) continue;
        if (!(max_component(si.albedo) > 0.0f)) continue;

        const Vec3& n = si.shading_normal;
        const Vec3& ng = si.geometric_normal;
        const Vec3 origin = offset_ray_origin(si.position, ng);
        const Vec3 brdf_weight = mul(path.throughput, si.albedo) * (1.0f / kPi);  // throughput x f

        // Next-event estimation: punctual lights.
        for (const PunctualLight& light : punctual) {
          LightIncidence inc;
          if (!punctual_incidence(light, si.position, inc)) continue;
          const float cos_s = dot(n, inc.direction);
          if (!(cos_s > 0.0f) || !(dot(ng, inc.direction) > 0.0f)) continue;
          RTCRay& r = b.shadow.emplace_back();
          set_ray(r, origin, inc.direction, std::isfinite(inc.distance) ? inc.distance * kShadowRayShorten : kInfinity);
          b.shadow_contribution.push_back(mul(brdf_weight, inc.irradiance) * cos_s);
          b.shadow_path.push_back(pi);
        }
        // Next-event estimation: one point on the emissive triangles, MIS-weighted. The three
        // numbers are drawn whether or not the sample is usable, so that a path's stream does
        // not depend on geometry tests.
        if (emitter_nee) {
          const float u0 = path.rng.next_float();
          const float u1 = path.rng.next_float();
          const float u2 = path.rng.next_float();
          const EmitterSample s = lights_->sample_emitter(u0, u1, u2);
          const Vec3 to = s.position - si.position;
          const float dist2 = dot(to, to);
          if (dist2 > 0.0f && s.pdf_area > 0.0f) {
            const float inv_dist = 1.0f / std::sqrt(dist2);
            const Vec3 wi = to * inv_dist;
            const float cos_s = dot(n, wi);
            float cos_l = -dot(s.normal, wi);
            if (s.double_sided) cos_l = std::fabs(cos_l);
            if (cos_s > 0.0f && cos_l > 0.0f && dot(ng, wi) > 0.0f &&
                (s.emission.x > 0.0f || s.emission.y > 0.0f || s.emission.z > 0.0f)) {
              const float pdf_light = s.pdf_area * dist2 / cos_l;
              const float weight = power_heuristic(pdf_light, cos_s / kPi);
              // The shadow ray stops a relative 1e-4 short of the emitter (ten float steps of
              // the distance at any scale), so the emitter itself cannot stop it.
              RTCRay& r = b.shadow.emplace_back();
              set_ray(r, origin, wi, dist2 * inv_dist * kShadowRayShorten);
              b.shadow_contribution.push_back(mul(brdf_weight, s.emission) * (cos_s * weight / pdf_light));
              b.shadow_path.push_back(pi);
            }
          }
        }

        // Scatter: cosine-weighted around the shading normal; f cos / pdf = albedo.
        const Vec3 local = sample_cosine_hemisphere(path.rng);
        const Vec3 wi = frame_from_normal(n).to_world(local);
        if (!(dot(wi, ng) > 0.0f) || !(local.z > 0.0f)) continue;
        path.throughput = mul(path.throughput, si.albedo);
        path.bsdf_pdf = local.z / kPi;
        if (depth + 1 >= settings_.russian_roulette_bounces) {
          const float survive = std::clamp(max_component(path.throughput), 0.05f, 1.0f);
          if (path.rng.next_float() >= survive) continue;
          path.throughput *= 1.0f / survive;
        }
        set_ray_hit(b.next_rays[next], origin, wi);
        b.next_active[next] = pi;
        ++next;
      }

      if (!b.shadow.empty()) {
        tracer_->occluded(std::span<RTCRay>(b.shadow), RayCoherence::incoherent);
        counts.occlusion += b.shadow.size();
        for (std::size_t j = 0; j < b.shadow.size(); ++j) {
          if (b.shadow[j].tfar != -kInfinity) b.paths[b.shadow_path[j]].radiance += b.shadow_contribution[j];
        }
      }
      std::swap(b.rays, b.next_rays);
      std::swap(b.active, b.next_active);
      active = next;
    }
    for (std::size_t i = 0; i < count; ++i) radiance[chunk_begin + i] = finite_or_zero(b.paths[i].radiance);
  }
}

RadianceSh PathTracer::punctual_direct_sh(const Vec3& p, RayCounts& counts) const {
  RadianceSh sh{};
  for (const PunctualLight& light : lights_->punctual()) {
    LightIncidence inc;
    if (!punctual_incidence(light, p, inc)) continue;
    Ray r;
    r.origin = p;
    r.direction = inc.direction;
    r.tfar = std::isfinite(inc.distance) ? inc.distance * kShadowRayShorten : kInfinity;
    ++counts.occlusion;
    if (tracer_->occluded(r)) continue;
    sh += sh_directional_light(inc.direction, inc.irradiance);
  }
  return sh;
}

}  // namespace probekit::bake
