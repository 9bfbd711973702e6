// Probe capture: a cubemap of the radiance arriving at a point, stored as 16F and projected to
// L2 SH, plus what its rays saw first (for the invalid-probe test, validity.h).
//
// Cubemap: faces +X, -X, +Y, -Y, +Z, -Z in the OpenGL/Direct3D layout of ../shared/DESIGN.md
// (CubeLayout::gl), face_size^2 texels each, rows top to bottom, RGB. Each texel holds its mean
// radiance over its solid angle: the mean of samples_per_texel path-traced rays
// (path_tracer.h) whose directions are uniform over the texel's solid angle (the texel seen
// from the cube's centre is a spherical rectangle, sampled with Urena et al.'s area-preserving
// map, sampling.h), stratified on a k x k grid when samples_per_texel = k^2. (Points uniform in
// the face plane would crowd towards the face corners in solid angle: their plain mean is
// biased wherever radiance varies inside a texel, by 4 % on the SH of a small lamp at face
// size 8.) Before the texels are converted to IEEE half (round to nearest even) they are pre-exposed: multiplied
// by the power of two that brings the probe's brightest value under half the half range (1 when it is already
// there), so that a scene in physical units (the analytic sky's nits) never saturates. The SH is project_cubemap() of
// the half cube (exact texel solid angles, sh/project.h) with the exposure divided back out (exact: a power of two),
// so it holds radiance whatever the exposure. The cube returned to the caller holds radiance itself: a value beyond
// the half range (65504) saturates there, counted in CaptureStats::saturated_values; the SH is unaffected. Plus, with
// include_direct, the punctual lights' direct light as exact delta SH (path_tracer.h), which no cubemap texel could
// hold.
//
// Emitters seen directly: a small bright emitter covers few texels, and which of the rays
// through its edge texels hit it is the largest noise in a probe lit by one (a lamp seen from
// the room). So the SH also samples points on the emissive triangles from the probe
// (emitter_samples of them, with shadow rays) and combines both estimates of the directly seen
// emission with the power heuristic (Veach 1997): a camera ray that hit an emitter keeps the
// weight w = (spp / W_t)^2 / ((spp / W_t)^2 + (K p_light)^2) of its emission (spp / W_t is the
// camera rays' density in solid angle, W_t the solid angle of its texel, K the number of
// emitter samples), an emitter sample the complement, evaluated at its own direction. The cubemap keeps the full
// emission (it shows what the probe sees); only the SH is combined, so it differs from the projection of the stored
// cube by the reweighting. With path emitter sampling off (PathSettings::sample_emitters) or no emitters, the SH is the
// plain projection.
//
// Randomness: path r (texel r / samples_per_texel in face-major order) draws from sub-stream r
// of the probe's key (rng.h), so a capture is a pure function of (scene, point, settings, key).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "probekit/bake/path_tracer.h"
#include "probekit/bake/sampling.h"
#include "probekit/runtime/sh/types.h"

namespace probekit::bake {

inline constexpr int kMaxCaptureFaceSize = 1024;
inline constexpr int kMaxSamplesPerTexel = 65536;

struct CaptureSettings {
  int face_size = 16;          // texels per cube face edge, 1..kMaxCaptureFaceSize
  int samples_per_texel = 4;   // paths per texel, 1..kMaxSamplesPerTexel
  bool include_direct = true;  // add the punctual lights' direct light (delta SH)
  // Emitter samples from the probe for the directly seen emission (see above): -1 for
  // 6 face_size^2 (one a texel), 0 for none.
  int emitter_samples = -1;
  // Distance within which a front-facing hit counts as "in reach" (metres; validity.h).
  float reach = kInfinity;
  // Distance within which any hit counts as near, for the enclosure test (metres; validity.h);
  // 0: not counted.
  float enclosure = 0.0f;
};

// What the capture rays (one per texel sample) found first.
struct CaptureStats {
  std::uint32_t rays = 0;                 // camera rays cast
  std::uint32_t hits = 0;                 // of which hit something
  std::uint32_t back_hits = 0;            // hit the back of a single-sided surface
  std::uint32_t front_hits_in_reach = 0;  // hit a front (or double-sided) surface within reach
  float nearest_back = kInfinity;         // distance to the nearest back-face hit
  Vec3 nearest_back_direction{};          // unit direction of that hit
  float nearest_front = kInfinity;        // distance to the nearest front-face hit
  Vec3 nearest_front_direction{};
  // Values clamped to the half range: of the returned cube when one is asked for, else of the
  // pre-exposed cube the SH is projected from (only non-finite radiance saturates there).
  std::uint32_t saturated_values = 0;
  // Enclosure (validity.h): hits of either side within `enclosure` metres (0: not counted).
  float enclosure = 0.0f;
  std::uint32_t near_hits = 0;
  // The closed-solid survey (closed_solids.h, survey_solids): rays cast, rays whose first
  // closed-solid hit was a back face, and the nearest of those. All zero (and infinite) when no
  // survey was made.
  std::uint32_t solid_rays = 0;
  std::uint32_t solid_back_hits = 0;
  float nearest_solid_back = kInfinity;
  Vec3 nearest_solid_back_direction{};

  float back_face_ratio() const { return rays > 0 ? static_cast<float>(back_hits) / static_cast<float>(rays) : 0.0f; }
  float near_ratio() const { return rays > 0 ? static_cast<float>(near_hits) / static_cast<float>(rays) : 0.0f; }
  float solid_back_ratio() const {
    return solid_rays > 0 ? static_cast<float>(solid_back_hits) / static_cast<float>(solid_rays) : 0.0f;
  }
};

struct ProbeCapture {
  RadianceSh sh{};
  CaptureStats stats;
  RayCounts rays;
};

// Scratch of one thread (reusable across probes).
struct CaptureWorkspace {
  PathWorkspace paths;
  std::vector<CameraRay> camera_rays;
  std::vector<Vec3> radiance;
  std::vector<PrimaryHit> primary;
  std::vector<float> texels;          // 6 N^2 * 3 floats
  std::vector<std::uint16_t> cube16;  // 6 N^2 * 3 halves
  std::vector<float> scaled;          // 6 N^2 * 3 floats: the texels pre-exposed
  // Emitter samples seen from the probe and their shadow rays.
  struct EmitterValue {
    Vec3 emission;
    Vec3 direction;
    float scale;  // MIS weight / (samples x pdf)
  };
  std::vector<RTCRay> emitter_rays;
  std::vector<EmitterValue> emitter_values;
  // Per texel of one face (the same on every face, in face coordinates), for face size
  // texel_table_size: exact solid angles and the samplers of their spherical rectangles,
  // filled on first use.
  std::vector<double> solid_angles;
  std::vector<SphericalRectangle> rectangles;
  int texel_table_size = 0;
  std::span<const double> texel_solid_angles(int face_size);
  std::span<const SphericalRectangle> texel_rectangles(int face_size);
  void prepare_texel_tables(int face_size);

  // Bytes a workspace holds at most for these settings.
  static std::size_t max_bytes(const CaptureSettings& settings);
};

// Half values per cubemap of this face size: 6 N^2 * 3.
constexpr std::size_t cubemap_value_count(int face_size) {
  return static_cast<std::size_t>(6) * static_cast<std::size_t>(face_size) * static_cast<std::size_t>(face_size) * 3;
}

// Captures the probe at p. When cubemap is not empty it receives the 16F cubemap
// (cubemap.size() == cubemap_value_count(face_size), asserted). Settings must be in range
// (asserted; bake() checks user input).
ProbeCapture capture_probe(const PathTracer& tracer, const Vec3& p, const CaptureSettings& settings, std::uint64_t key,
                           CaptureWorkspace& workspace, std::span<std::uint16_t> cubemap = {});

// The same first-hit statistics from one ray per texel of a face_size cube (jittered inside the
// texel with numbers drawn from key), without shading: the cheap test of a candidate position
// when a probe is relocated. enclosure as in CaptureSettings (0: near hits not counted).
CaptureStats survey_probe(const Tracer& tracer, const Vec3& p, int face_size, float reach, std::uint64_t key,
                          RayCounts& counts, float enclosure = 0.0f);

// The unit direction through the continuous face position (fx, fy) in [0, n]^2 of a face of
// size n (texel (x, y) covers [x, x + 1) x [y, y + 1)).
Vec3 cube_sample_direction(int face, float fx, float fy, int n);

}  // namespace probekit::bake
