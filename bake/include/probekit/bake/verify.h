// Verification of a baked probe world: how well does the world's lookup light a dynamic object,
// measured against path-traced reference irradiance at random points of the volumes, with the
// error that L2 spherical harmonics impose by themselves measured separately.
//
// For each point p (verify_world):
//  1. Placement: a volume is drawn with probability proportional to its box volume and p
//     uniformly inside its box (fade region included: the blend towards what lies beneath is
//     part of what is measured). A candidate inside geometry is rejected and redrawn: its first
//     hits (one ray per texel of a survey cube, capture.h's survey_probe) see back faces of
//     single-sided surfaces in more than back_face_threshold of the directions, the bake's own
//     invalid-probe test (validity.h), or (with reject_solids, the default) more than half of a
//     closed-solid survey's rays find the back of a closed solid first, whatever the materials'
//     sidedness (closed_solids.h: the bake's inside-solid test). Points in open space far from everything are kept,
//     unless reject_outside_world asks for the bake's other test too: no front-facing surface within the volume's reach
//     (validity.h's volume_reach with the default settings), which keeps the measurement to where a player can be (the
//     void behind a closed room's walls is left out). With a region, only the part of each volume inside that world box
//     is drawn from (volumes are weighted by the part of their bounding box inside it, the point drawn there and
//     redrawn when it falls outside the volume's oriented box); with a height band, a candidate whose height above the
//     surface below it (a ray cast down, -Y) is outside [lo, hi], or that has no surface below, is redrawn. Both count
//     in candidates_outside.
//  2. Normals: the spherical Fibonacci set of `normals` directions (Gonzalez 2010, "Measurement of
//     areas on a sphere using Fibonacci and latitude-longitude lattices"), turned by a random
//     rotation per point, so that many points cover every direction evenly.
//  3. Reference: E_ref(p, n) = pi * mean of L(w_k) over reference_samples cosine-weighted
//     directions w_k about n (stratified on a k x k grid when the count is k^2; Malley's method),
//     each L a path-traced radiance estimate (path_tracer.h: the bake's estimator, with its
//     bounces), plus, with include_direct, the punctual lights' direct light
//     sum_l E_l max(0, n.d_l) with a shadow ray each (exact: what the bake packs into probes as
//     delta SH). Its standard error is estimated from the samples.
//  4. World: E_world = the irradiance of WorldLookup::sample_sh(p) at n (world/lookup.h, what a
//     game object at p receives).
//  5. SH floor: E_floor = the irradiance at n of the exact L2 projection at p itself: a probe
//     captured at p exactly as the bake captures one (capture_probe, floor_face_size,
//     floor_samples_per_texel, include_direct). The world cannot do better than this at p; the
//     difference between E_world and E_floor is what interpolation, invalid probes, fading and
//     leaks add; the difference between E_floor and E_ref is L2 truncation (plus capture noise).
//
// Errors are relative, on luminance Y (../shared/DESIGN.md):
//   world    |Y_world - Y_ref| / d      floor |Y_floor - Y_ref| / d      interpolation |Y_world - Y_floor| / d
// with d = max(Y_ref, error_floor_fraction * mean Y_ref over all samples), so that a normal facing
// a black corner (Y_ref near 0) does not dominate the statistics with a meaningless ratio. The
// report gives median, 95th percentile, maximum and mean of each, the signed mean of the world
// error (negative: the world is too dark), the worst samples with what lit them (the lookup's
// breakdown, WorldLookup::explain: which volumes and the global probe, with their shares), and
// the leak figure: the share of samples whose world error is above leak_ratio times their floor
// error (both relative to the same d), where interpolation, fading or light through walls, not
// L2 itself, made the error. The same figures per volume kind: volumes are grouped by name with
// a trailing number taken off ("road 3" and "road 4" are the kind "road"; unnamed volumes are
// "volume").
//
// Determinism: every random number is keyed by (seed, point, attempt, ...) (rng.h); points run in
// parallel (oneTBB) but each is computed by one task, and the statistics are computed after, in
// point order: the same inputs and settings give the same report whatever the thread count
// (timings aside).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "probekit/bake/capture.h"
#include "probekit/bake/path_tracer.h"
#include "probekit/bake/validity.h"
#include "probekit/io/png.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/world/probe_world.h"

namespace probekit::bake {

inline constexpr int kMaxVerifyPoints = 1 << 20;
inline constexpr int kMaxVerifyNormals = 256;
inline constexpr float kDefaultErrorFloorFraction = 0.05f;

struct VerifySettings {
  int points = 64;                   // 1..kMaxVerifyPoints
  int normals = 6;                   // per point, 1..kMaxVerifyNormals
  int reference_samples = 4096;      // cosine-weighted paths per (point, normal), 1..kMaxSamplesPerTexel * 64
  int floor_face_size = 16;          // the SH-floor capture (capture.h), 1..kMaxCaptureFaceSize
  int floor_samples_per_texel = 16;  // 1..kMaxSamplesPerTexel
  bool include_direct = true;        // as the bake: punctual lights' direct light in probes and reference
  float back_face_threshold = kDefaultBackFaceThreshold;  // (0, 1]: rejects points inside geometry
  bool reject_outside_world = false;                      // also reject points with no front face within reach
  bool reject_solids = true;  // also reject points inside the scene's closed solids, any sidedness (validity.h)
  int survey_face_size = kDefaultSurveyFaceSize;            // 1..256: 6 N^2 rays per candidate
  int max_attempts = 64;                                    // candidates per point before it is given up, 1..65536
  float error_floor_fraction = kDefaultErrorFloorFraction;  // [0, 1], see "Errors"
  int worst_samples = 8;                                    // how many of the worst samples the report lists, 0..1000
  std::uint64_t seed = 1;
  // Points only inside this world box (min <= max on each axis, finite); none: the whole volumes.
  std::optional<Aabb> region;
  // Points only at heights in [lo, hi] metres above the surface below them (0 <= lo <= hi, finite).
  std::optional<std::array<float, 2>> height_band;
  float leak_ratio = 3.0f;  // > 0: a sample is a leak when its world error is above this times its floor error
};

// Checks the ranges above; the Error names the setting.
Status validate_verify_settings(const VerifySettings& settings);

// One (point, normal) measurement. Irradiance values are RGB in the scene's units.
struct VerifySample {
  std::uint32_t point = 0;   // index of the point
  std::uint32_t volume = 0;  // the volume it was drawn in
  Vec3 position{};
  Vec3 normal{};
  Vec3 reference{};               // E_ref
  float reference_stderr = 0.0f;  // standard error of Y_ref (luminance)
  Vec3 world{};                   // E_world
  Vec3 floor{};                   // E_floor
  float world_error = 0.0f;       // relative errors, see "Errors"
  float floor_error = 0.0f;
  float interpolation_error = 0.0f;
  float world_signed = 0.0f;  // (Y_world - Y_ref) / d
};

// Order statistics of one error over all samples. The p-th percentile is the nearest-rank
// value (the smallest value with at least p% of the samples at or below it).
struct ErrorStats {
  double median = 0.0;
  double p95 = 0.0;
  double max = 0.0;
  double mean = 0.0;
};
ErrorStats error_stats(std::vector<double> values);

// The errors of a group of samples: one volume kind.
struct VerifyGroup {
  std::string kind;                    // the volumes' name with a trailing number taken off
  std::vector<std::uint32_t> volumes;  // world indices of the volumes of this kind
  std::uint32_t points = 0;
  ErrorStats world;
  ErrorStats floor;
  double leak_share = 0.0;  // share of its samples that are leaks (see "Errors")
};

// The kind of a volume's name (see "Errors").
std::string volume_kind(const std::string& name);

// What lit a point: the lookup's shares (WorldLookup::explain), largest first.
struct VerifyLitBy {
  struct Share {
    std::uint32_t volume = 0;
    float effective = 0.0f;  // its share of the final lighting
  };
  std::vector<Share> volumes;
  float global = 0.0f;  // the global probe's share
};

struct VerifyReport {
  VerifySettings settings;
  std::uint32_t points_requested = 0;
  std::uint32_t points_used = 0;                 // points placed in valid space
  std::uint64_t candidates_rejected = 0;         // candidates found inside geometry (or outside the world)
  std::uint64_t candidates_outside = 0;          // candidates outside the region or the height band
  std::vector<std::uint32_t> points_per_volume;  // where the used points fell
  std::vector<VerifySample> samples;             // points_used * normals, point-major
  double mean_reference_luminance = 0.0;
  double median_reference_noise = 0.0;  // median over samples of stderr / d: the measurement's own noise
  ErrorStats world;
  ErrorStats floor;
  ErrorStats interpolation;
  double world_bias = 0.0;                // mean of world_signed
  std::vector<std::uint32_t> worst;       // indices into samples, largest world error first
  std::vector<VerifyLitBy> worst_lit_by;  // for each of worst, what lit its point
  std::vector<std::string> volume_names;  // the world's, by index
  double leak_share = 0.0;                // share of all samples that are leaks (see "Errors")
  std::vector<VerifyGroup> kinds;         // per volume kind, in order of the kind's first volume
  RayCounts rays;
  double seconds = 0.0;
};

// The measurement described above. The world must pass validate_world (an Error otherwise).
// Errors: bad settings, an invalid world, no volume to place points in, or no point found in
// valid space after max_attempts candidates each.
Result<VerifyReport> verify_world(const PathTracer& tracer, const ProbeWorld& world, const VerifySettings& settings);

// Reference irradiance at p for a surface with unit normal n (step 3), with its standard error
// (of luminance) in *stderr_out when given. paths = reference_samples. Deterministic in key.
Vec3 reference_irradiance(const PathTracer& tracer, const Vec3& p, const Vec3& n, int paths, bool include_direct,
                          std::uint64_t key, PathWorkspace& workspace, RayCounts& counts, float* stderr_out = nullptr);

// The punctual lights' direct irradiance at p on a surface of unit normal n (shadow rays
// included): sum over visible lights of E max(0, n.d).
Vec3 punctual_direct_irradiance(const PathTracer& tracer, const Vec3& p, const Vec3& n, RayCounts& counts);

// The spherical Fibonacci set of count unit directions (before any rotation).
std::vector<Vec3> fibonacci_directions(int count);

// A human-readable summary: settings, the three error rows (median, p95, max, mean), the noise
// of the reference, the leak share, the errors per volume kind, and the worst samples with what
// lit them.
std::string format_verify_table(const VerifyReport& report);

// The whole report as JSON (settings, counts, statistics, and every sample).
std::string verify_report_json(const VerifyReport& report);

// A figure of the report for people and docs: the cumulative distribution of the three errors
// (share of samples whose error is at most x, x on a log axis from 0.1 %), with their median and
// 95th percentile in the legend. width in 320..4096, height in 200..4096 (clamped). 8-bit sRGB.
io::ImageRgb8 render_verify_figure(const VerifyReport& report, int width = 800, int height = 440);

}  // namespace probekit::bake
