// The radiance estimator: multi-bounce path tracing with next-event estimation, for Lambertian
// scenes lit by punctual lights, emissive surfaces and a sky.
//
// Method (Kajiya 1986; Veach 1997; PBRT 3, chapters 13-14):
//  - Paths start at a camera ray (a probe's capture direction) and scatter at Lambertian
//    surfaces with cosine-weighted directions, so the throughput is multiplied by the albedo.
//  - Next-event estimation at every scattering vertex: a shadow ray to each baked punctual light
//    (delta lights can only be reached this way) and one to a point sampled on the emissive
//    triangles (lights.h). Emitters are also found by the scattered rays; the two strategies
//    are combined with Veach's power heuristic, so the estimate stays unbiased and the light of
//    small bright emitters converges quickly.
//  - Emission seen directly by a camera ray counts in full; the sky counts on every escaping
//    ray (BSDF sampling only: the analytic sun is a punctual light, sky.h).
//  - Bounces: a path gathers light that reflected at most max_bounces times. Emission and sky
//    seen directly are 0 bounces; light arriving by one diffuse reflection is 1 bounce, and so
//    on. So max_bounces = 0 is "what the probe sees", 1 adds single-bounce light, and a closed
//    furnace of albedo a and emission E gives E (1 + a + ... + a^max_bounces) exactly.
//  - Russian roulette (Arvo and Kirk 1990) from russian_roulette_bounces on: a path continues
//    with probability min(1, max(throughput)) (at least 0.05) and is reweighted, so long paths
//    cost little and stay unbiased.
//  - Rays leave a surface from an origin offset along the geometric normal (sampling.h); a
//    direction the shading normal allows but the geometric one does not ends the path (light
//    cannot pass through the surface).
//
// Wavefront: paths advance together, a chunk of up to kPathChunk at a time: all closest-hit
// rays of one bounce are traced as one batch, then all shadow rays of that bounce. Every path
// draws its random numbers from its own counter-based stream (CameraRay::key), and each path's
// contributions are summed in a fixed order, so the result of a path does not depend on the
// batch it was traced in or on the thread.
//
// Thread safety: a PathTracer is immutable; a PathWorkspace holds the scratch buffers of one
// thread (use one per thread; reusing one across calls avoids allocation).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "probekit/bake/lights.h"
#include "probekit/bake/sky.h"
#include "probekit/bake/tracer.h"
#include "probekit/runtime/sh/types.h"

namespace probekit::bake {

inline constexpr std::size_t kPathChunk = 2048;
// Shadow rays a workspace queues before tracing them: a bounce with more (many lights facing
// many vertices) traces them in batches, so a workspace's size does not grow with the lights.
inline constexpr std::size_t kShadowBatch = 4 * kPathChunk;

struct PathSettings {
  std::uint32_t max_bounces = 3;               // see "Bounces" above
  std::uint32_t russian_roulette_bounces = 3;  // roulette starts after this many bounces
  bool sample_emitters = true;                 // next-event estimation towards emissive triangles
};

// A camera ray: radiance arriving at origin from `direction` is estimated (direction is where
// the ray goes; unit length). key seeds the path's random stream, Rng(key) (rng.h).
struct CameraRay {
  Vec3 origin{};
  Vec3 direction{0.0f, 0.0f, 1.0f};
  std::uint64_t key = 0;
};

// What a camera ray found first: for the invalid-probe test, and for callers that combine the
// emission seen directly with their own emitter samples (capture.h does).
struct PrimaryHit {
  float distance = kInfinity;  // to the first hit; infinity on a miss
  bool hit = false;
  bool back_face = false;  // the back of a single-sided surface (inside closed geometry)
  Vec3 emission{};         // emission of the first hit towards the ray (counted in full in the radiance)
  // Solid-angle density with which LightSet::sample_emitter, seen from the ray's origin, picks
  // this direction (0 when the first hit is not an emitter or emits nothing this way).
  float emitter_pdf = 0.0f;
};

// Rays traced, for statistics.
struct RayCounts {
  std::uint64_t intersect = 0;  // closest-hit rays
  std::uint64_t occlusion = 0;  // shadow rays
  std::uint64_t total() const { return intersect + occlusion; }
  RayCounts& operator+=(const RayCounts& o) {
    intersect += o.intersect;
    occlusion += o.occlusion;
    return *this;
  }
};

class PathWorkspace {
 public:
  PathWorkspace();
  ~PathWorkspace();
  PathWorkspace(PathWorkspace&&) noexcept;
  PathWorkspace& operator=(PathWorkspace&&) noexcept;
  struct Buffers;
  Buffers& buffers() { return *buffers_; }
  // Bytes one workspace holds at most, whatever the scene.
  static std::size_t max_bytes();

 private:
  std::unique_ptr<Buffers> buffers_;
};

class PathTracer {
 public:
  // All three references must outlive the PathTracer. The lights should include the sky's sun
  // when the sky has one (LightSet's extra_lights).
  PathTracer(const Tracer& tracer, const LightSet& lights, const Sky& sky, const PathSettings& settings);

  const Tracer& tracer() const { return *tracer_; }
  const LightSet& lights() const { return *lights_; }
  const Sky& sky() const { return *sky_; }
  const PathSettings& settings() const { return settings_; }

  // Estimates the radiance arriving along each camera ray: radiance[i] for rays[i] (one path per
  // ray; the caller averages several for less noise). primary, when not empty, receives what
  // each ray hit first. radiance.size() == rays.size(), and primary.size() == rays.size() or 0
  // (asserted). primary_coherence says how the camera rays are laid out (bounce rays are always
  // traced as incoherent).
  void trace(std::span<const CameraRay> rays, std::span<Vec3> radiance, std::span<PrimaryHit> primary,
             PathWorkspace& workspace, RayCounts& counts,
             RayCoherence primary_coherence = RayCoherence::coherent) const;

  // The light of the baked punctual lights arriving at point p without bouncing, as radiance SH
  // (each visible light is a delta: coefficients E Y_i(direction), sh/lights.h), with one shadow
  // ray per light that reaches p.
  RadianceSh punctual_direct_sh(const Vec3& p, RayCounts& counts) const;

 private:
  const Tracer* tracer_;
  const LightSet* lights_;
  const Sky* sky_;
  PathSettings settings_;
};

}  // namespace probekit::bake
