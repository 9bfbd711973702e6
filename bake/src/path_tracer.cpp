// Wavefront path tracing with next-event estimation and MIS (path_tracer.h).
#include "probekit/bake/path_tracer.h"

#include <algorithm>
#include <cmath>

#include "probekit/bake/rng.h"
#include "probekit/bake/sampling.h"
#include "probekit/runtime/core/assert.h"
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
  std::vector<std::uint32_t> active;  // path index of rays[k]
  std::vector<std::uint32_t> next_active;
  std::vector<RTCRay> shadow;
  std::vector<Vec3> shadow_contribution;
  std::vector<std::uint32_t> shadow_path;
};

PathWorkspace::PathWorkspace() : buffers_(std::make_unique<Buffers>()) {}
PathWorkspace::~PathWorkspace() = default;
PathWorkspace::PathWorkspace(PathWorkspace&&) noexcept = default;
PathWorkspace& PathWorkspace::operator=(PathWorkspace&&) noexcept = default;

std::size_t PathWorkspace::max_bytes() {
  const std::size_t per_path = sizeof(PathState) + 2 * sizeof(RTCRayHit) + 2 * sizeof(std::uint32_t);
  const std::size_t per_shadow_ray = sizeof(RTCRay) + sizeof(Vec3) + sizeof(std::uint32_t);
  return kPathChunk * per_path + kShadowBatch * per_shadow_ray;
}

PathTracer::PathTracer(const Tracer& tracer, const LightSet& lights, const Sky& sky, const PathSettings& settings)
    : tracer_(&tracer), lights_(&lights), sky_(&sky), settings_(settings) {}

namespace {

using Buffers = PathWorkspace::Buffers;

// What shading one bounce of a chunk needs.
struct Bounce {
  const Tracer& tracer;
  const LightSet& lights;
  const Sky& sky;
  const PathSettings& settings;
  bool emitter_nee;               // next-event estimation towards the emissive triangles
  std::uint32_t depth;            // 0: the camera rays
  std::span<PrimaryHit> primary;  // this chunk's first hits, or empty
  RayCounts& counts;
};

void begin_chunk(Buffers& b, std::span<const CameraRay> rays) {
  const std::size_t count = rays.size();
  b.paths.assign(count, PathState{});
  b.rays.resize(count);
  b.next_rays.resize(count);
  b.active.resize(count);
  b.next_active.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    b.paths[i].rng = Rng(rays[i].key);
    set_ray_hit(b.rays[i], rays[i].origin, rays[i].direction);
    b.active[i] = static_cast<std::uint32_t>(i);
  }
}

// The light a hit emissive surface adds, MIS-weighted against emitter sampling at the vertex
// before; the first hit's emission is also recorded in primary.
void add_emission(const Bounce& c, PathState& path, const RTCRayHit& rh, const SurfaceInteraction& si, const Vec3& dir,
                  PrimaryHit* ph) {
  // The density with which emitter sampling from the ray's origin would have found this point,
  // in solid angle.
  float pdf_light = 0.0f;
  if (c.emitter_nee || ph != nullptr) {
    const float cos_light = std::fabs(dot(si.geometric_normal, dir));
    const float pdf_area = c.lights.emitter_pdf_area(rh.hit.geomID, rh.hit.primID);
    const float t = rh.ray.tfar;
    pdf_light = cos_light > 0.0f ? pdf_area * t * t / cos_light : 0.0f;
  }
  float weight = 1.0f;
  if (c.depth > 0 && c.emitter_nee) {
    // The same emitter could have been reached by the light sample at the previous vertex:
    // weight this (BSDF-sampled) estimate by the power heuristic.
    weight = power_heuristic(path.bsdf_pdf, pdf_light);
  }
  if (ph != nullptr) {
    ph->emission = si.emission;
    ph->emitter_pdf = pdf_light;
  }
  path.radiance += mul(path.throughput, si.emission) * weight;
}

// Traces the queued shadow rays, adds the light of those that arrive and empties the queue. A
// path's contributions are added in the order they were queued, so when the queue is traced
// (at the end of a bounce or when full) does not change the sums.
void resolve_shadows(const Tracer& tracer, Buffers& b, RayCounts& counts) {
  if (b.shadow.empty()) return;
  tracer.occluded(std::span<RTCRay>(b.shadow), RayCoherence::incoherent);
  counts.occlusion += b.shadow.size();
  for (std::size_t j = 0; j < b.shadow.size(); ++j) {
    if (b.shadow[j].tfar != -kInfinity) b.paths[b.shadow_path[j]].radiance += b.shadow_contribution[j];
  }
  b.shadow.clear();
  b.shadow_contribution.clear();
  b.shadow_path.clear();
}

// Queues a shadow ray for path pi carrying `contribution` when it arrives (kShadowBatch at most).
void queue_shadow_ray(const Bounce& c, Buffers& b, std::uint32_t pi, const Vec3& origin, const Vec3& dir, float tfar,
                      const Vec3& contribution) {
  if (b.shadow.size() == kShadowBatch) resolve_shadows(c.tracer, b, c.counts);
  set_ray(b.shadow.emplace_back(), origin, dir, tfar);
  b.shadow_contribution.push_back(contribution);
  b.shadow_path.push_back(pi);
}

// Next-event estimation: a shadow ray towards every punctual light that faces the vertex.
void add_punctual_shadow_rays(const Bounce& c, Buffers& b, std::uint32_t pi, const SurfaceInteraction& si,
                              const Vec3& origin, const Vec3& brdf_weight) {
  const Vec3& n = si.shading_normal;
  const Vec3& ng = si.geometric_normal;
  for (const PunctualLight& light : c.lights.punctual()) {
    LightIncidence inc;
    if (!punctual_incidence(light, si.position, inc)) continue;
    const float cos_s = dot(n, inc.direction);
    if (!(cos_s > 0.0f) || !(dot(ng, inc.direction) > 0.0f)) continue;
    queue_shadow_ray(c, b, pi, origin, inc.direction,
                     std::isfinite(inc.distance) ? inc.distance * kShadowRayShorten : kInfinity,
                     mul(brdf_weight, inc.irradiance) * cos_s);
  }
}

// Next-event estimation: one point on the emissive triangles, MIS-weighted. The three numbers
// are drawn whether or not the sample is usable, so that a path's stream does not depend on
// geometry tests.
void add_emitter_shadow_ray(const Bounce& c, Buffers& b, std::uint32_t pi, const SurfaceInteraction& si,
                            const Vec3& origin, const Vec3& brdf_weight) {
  PathState& path = b.paths[pi];
  const float u0 = path.rng.next_float();
  const float u1 = path.rng.next_float();
  const float u2 = path.rng.next_float();
  const EmitterSample s = c.lights.sample_emitter(u0, u1, u2);
  const Vec3 to = s.position - si.position;
  const float dist2 = dot(to, to);
  if (!(dist2 > 0.0f && s.pdf_area > 0.0f)) return;
  const float inv_dist = 1.0f / std::sqrt(dist2);
  const Vec3 wi = to * inv_dist;
  const float cos_s = dot(si.shading_normal, wi);
  float cos_l = -dot(s.normal, wi);
  if (s.double_sided) cos_l = std::fabs(cos_l);
  if (!(cos_s > 0.0f && cos_l > 0.0f && dot(si.geometric_normal, wi) > 0.0f &&
        (s.emission.x > 0.0f || s.emission.y > 0.0f || s.emission.z > 0.0f))) {
    return;
  }
  const float pdf_light = s.pdf_area * dist2 / cos_l;
  const float weight = power_heuristic(pdf_light, cos_s / kPi);
  // The shadow ray stops a relative 1e-4 short of the emitter (ten float steps of the distance
  // at any scale), so the emitter itself cannot stop it.
  queue_shadow_ray(c, b, pi, origin, wi, dist2 * inv_dist * kShadowRayShorten,
                   mul(brdf_weight, s.emission) * (cos_s * weight / pdf_light));
}

// Scatter: cosine-weighted around the shading normal (f cos / pdf = albedo), then Russian
// roulette. False when the path ends here.
bool scatter(const Bounce& c, PathState& path, const SurfaceInteraction& si, const Vec3& origin, RTCRayHit& next_ray) {
  const Vec3 local = sample_cosine_hemisphere(path.rng);
  const Vec3 wi = frame_from_normal(si.shading_normal).to_world(local);
  if (!(dot(wi, si.geometric_normal) > 0.0f) || !(local.z > 0.0f)) return false;
  path.throughput = mul(path.throughput, si.albedo);
  path.bsdf_pdf = local.z / kPi;
  if (c.depth + 1 >= c.settings.russian_roulette_bounces) {
    const float survive = std::clamp(max_component(path.throughput), 0.05f, 1.0f);
    if (path.rng.next_float() >= survive) return false;
    path.throughput *= 1.0f / survive;
  }
  set_ray_hit(next_ray, origin, wi);
  return true;
}

// One path vertex: the sky on a miss, else emission, shadow rays and the next ray (appended at
// b.next_rays[next], which grows by one when the path goes on).
void shade_vertex(const Bounce& c, Buffers& b, std::size_t k, std::size_t& next) {
  const RTCRayHit& rh = b.rays[k];
  const std::uint32_t pi = b.active[k];
  PathState& path = b.paths[pi];
  const Vec3 dir{rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z};
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
    path.radiance += mul(path.throughput, c.sky.radiance(dir));
    return;  // primary[] keeps its "miss" value
  }
  const SurfaceInteraction si = c.tracer.interaction(dir, rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v);
  PrimaryHit* ph = c.depth == 0 && !c.primary.empty() ? &c.primary[pi] : nullptr;
  if (ph != nullptr) {
    ph->hit = true;
    ph->distance = rh.ray.tfar;
    ph->back_face = si.back_face_black;
  }
  if (si.back_face_black) return;
  if (si.emission.x > 0.0f || si.emission.y > 0.0f || si.emission.z > 0.0f) add_emission(c, path, rh, si, dir, ph);
  if (c.depth >= c.settings.max_bounces) return;
  if (!(max_component(si.albedo) > 0.0f)) return;
  const Vec3 origin = offset_ray_origin(si.position, si.geometric_normal);
  const Vec3 brdf_weight = mul(path.throughput, si.albedo) * (1.0f / kPi);  // throughput x f
  add_punctual_shadow_rays(c, b, pi, si, origin, brdf_weight);
  if (c.emitter_nee) add_emitter_shadow_ray(c, b, pi, si, origin, brdf_weight);
  if (!scatter(c, path, si, origin, b.next_rays[next])) return;
  b.next_active[next] = pi;
  ++next;
}

}  // namespace

void PathTracer::trace(std::span<const CameraRay> rays, std::span<Vec3> radiance, std::span<PrimaryHit> primary,
                       PathWorkspace& workspace, RayCounts& counts, RayCoherence primary_coherence) const {
  PROBEKIT_ASSERT(radiance.size() == rays.size(), "radiance needs one entry per ray");
  PROBEKIT_ASSERT(primary.empty() || primary.size() == rays.size(), "primary must be empty or have one entry per ray");
  Buffers& b = workspace.buffers();
  const bool emitter_nee = settings_.sample_emitters && lights_->has_emitters();
  for (std::size_t chunk_begin = 0; chunk_begin < rays.size(); chunk_begin += kPathChunk) {
    const std::size_t count = std::min(kPathChunk, rays.size() - chunk_begin);
    const std::span<PrimaryHit> chunk_primary = primary.empty() ? primary : primary.subspan(chunk_begin, count);
    std::fill(chunk_primary.begin(), chunk_primary.end(), PrimaryHit{});
    begin_chunk(b, rays.subspan(chunk_begin, count));
    std::size_t active = count;
    for (std::uint32_t depth = 0; active > 0; ++depth) {
      tracer_->intersect(std::span<RTCRayHit>(b.rays.data(), active),
                         depth == 0 ? primary_coherence : RayCoherence::incoherent);
      counts.intersect += active;
      const Bounce bounce{*tracer_, *lights_, *sky_, settings_, emitter_nee, depth, chunk_primary, counts};
      std::size_t next = 0;
      for (std::size_t k = 0; k < active; ++k) shade_vertex(bounce, b, k, next);
      resolve_shadows(*tracer_, b, counts);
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
