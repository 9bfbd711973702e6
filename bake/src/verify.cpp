// Verification of a baked world against path-traced reference irradiance, with the L2 floor
// measured separately (verify.h).
#include "probekit/bake/verify.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include "ftz_guard.h"
#include "preview_text.h"
#include "probekit/bake/closed_solids.h"
#include "probekit/bake/rng.h"
#include "probekit/bake/sampling.h"
#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/world/lookup.h"

namespace probekit::bake {

namespace {

constexpr std::uint64_t kVerifyTag = 0x766572696679ull;  // "verify"
constexpr float kShadowShorten = 0.999f;                 // shadow rays to point lights stop short of the light

Error setting_error(const std::string& element, const std::string& message) {
  return Error{"", element, message, ErrorKind::invalid_argument};
}

// A uniformly distributed rotation from three uniform numbers (Shoemake, "Uniform random
// rotations", Graphics Gems III, 1992).
Mat3 random_rotation(float u1, float u2, float u3) {
  const float a = std::sqrt(1.0f - u1);
  const float b = std::sqrt(u1);
  const float t1 = 2.0f * kPi * u2;
  const float t2 = 2.0f * kPi * u3;
  return to_mat3(Quat{a * std::sin(t1), a * std::cos(t1), b * std::sin(t2), b * std::cos(t2)});
}

struct PointWork {
  bool placed = false;
  std::uint32_t volume = 0;
  Vec3 position{};
  std::uint64_t rejected = 0;
  std::uint64_t outside = 0;  // outside the region or the height band
  std::vector<VerifySample> samples;
  RayCounts rays;
};

struct Scratch {
  PathWorkspace paths;
  CaptureWorkspace capture;
  std::vector<CameraRay> rays;
  std::vector<Vec3> radiance;
};

// Nearest-rank percentile of sorted values.
double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const auto n = static_cast<double>(sorted.size());
  auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * n));
  rank = std::clamp<std::size_t>(rank, 1, sorted.size());
  return sorted[rank - 1];
}

Vec3 reference_with_scratch(const PathTracer& tracer, const Vec3& p, const Vec3& n, int paths, bool include_direct,
                            std::uint64_t key, Scratch& s, RayCounts& counts, float* stderr_out) {
  const auto count = static_cast<std::size_t>(paths);
  const int side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(paths))));
  const bool stratified = side * side == paths;
  const Frame frame = frame_from_normal(n);
  s.rays.resize(count);
  s.radiance.resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint64_t path_key = hash_key({key, static_cast<std::uint64_t>(k)});
    Rng rng(hash_key({path_key, 0xd1ec7ull}));
    float u1 = rng.next_float();
    float u2 = rng.next_float();
    if (stratified) {
      const auto i = static_cast<int>(k);
      u1 = (static_cast<float>(i % side) + u1) / static_cast<float>(side);
      u2 = (static_cast<float>(i / side) + u2) / static_cast<float>(side);
    }
    CameraRay& ray = s.rays[k];
    ray.origin = p;
    ray.direction = normalize(frame.to_world(sample_cosine_hemisphere(u1, u2)));
    ray.key = path_key;
  }
  tracer.trace(s.rays, s.radiance, {}, s.paths, counts, RayCoherence::incoherent);
  // E = pi * mean L for cosine-weighted directions (pdf cos / pi).
  double sum[3] = {0, 0, 0};
  double sum_y = 0.0, sum_y2 = 0.0;
  for (const Vec3& l : s.radiance) {
    for (int c = 0; c < 3; ++c) sum[c] += static_cast<double>(l[c]);
    const double y = luminance(l);
    sum_y += y;
    sum_y2 += y * y;
  }
  const double inv = 1.0 / static_cast<double>(count);
  Vec3 e{static_cast<float>(kPiD * sum[0] * inv), static_cast<float>(kPiD * sum[1] * inv),
         static_cast<float>(kPiD * sum[2] * inv)};
  if (stderr_out != nullptr) {
    const double mean = sum_y * inv;
    const double var =
        count > 1
            ? std::max(0.0, (sum_y2 * inv - mean * mean) * static_cast<double>(count) / static_cast<double>(count - 1))
            : 0.0;
    *stderr_out = static_cast<float>(kPiD * std::sqrt(var * inv));
  }
  if (include_direct) e += punctual_direct_irradiance(tracer, p, n, counts);
  return e;
}

std::string percent(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%7.2f%%", 100.0 * v);
  return buf;
}

std::string vec_text(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f)", static_cast<double>(v.x), static_cast<double>(v.y),
                static_cast<double>(v.z));
  return buf;
}

nlohmann::ordered_json vec_json(const Vec3& v) { return nlohmann::ordered_json::array({v.x, v.y, v.z}); }

nlohmann::ordered_json stats_json(const ErrorStats& s) {
  return {{"median", s.median}, {"p95", s.p95}, {"max", s.max}, {"mean", s.mean}};
}

}  // namespace

Status validate_verify_settings(const VerifySettings& s) {
  if (s.points < 1 || s.points > kMaxVerifyPoints)
    return setting_error("points", "must be between 1 and " + std::to_string(kMaxVerifyPoints));
  if (s.normals < 1 || s.normals > kMaxVerifyNormals) {
    return setting_error("normals", "must be between 1 and " + std::to_string(kMaxVerifyNormals));
  }
  if (s.reference_samples < 1 || s.reference_samples > kMaxSamplesPerTexel * 64) {
    return setting_error("samples", "must be between 1 and " + std::to_string(kMaxSamplesPerTexel * 64));
  }
  if (s.floor_face_size < 1 || s.floor_face_size > kMaxCaptureFaceSize) {
    return setting_error("floor face size", "must be between 1 and " + std::to_string(kMaxCaptureFaceSize));
  }
  if (s.floor_samples_per_texel < 1 || s.floor_samples_per_texel > kMaxSamplesPerTexel) {
    return setting_error("floor samples", "must be between 1 and " + std::to_string(kMaxSamplesPerTexel));
  }
  if (!(s.back_face_threshold > 0.0f && s.back_face_threshold <= 1.0f)) {
    return setting_error("back-face threshold", "must be in (0, 1]");
  }
  if (s.survey_face_size < 1 || s.survey_face_size > 256) return setting_error("survey face size", "must be 1..256");
  if (s.max_attempts < 1 || s.max_attempts > 65536) return setting_error("attempts", "must be 1..65536");
  if (!(s.error_floor_fraction >= 0.0f && s.error_floor_fraction <= 1.0f)) {
    return setting_error("error floor", "must be in [0, 1]");
  }
  if (s.worst_samples < 0 || s.worst_samples > 1000) return setting_error("worst samples", "must be 0..1000");
  if (s.region) {
    const Aabb& b = *s.region;
    if (!is_finite(b.min) || !is_finite(b.max) || !(b.min.x <= b.max.x && b.min.y <= b.max.y && b.min.z <= b.max.z))
      return setting_error("region",
                           "needs finite MINX,MINY,MINZ,MAXX,MAXY,MAXZ with each minimum at most its maximum");
  }
  if (s.height_band) {
    const auto [lo, hi] = *s.height_band;
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo >= 0.0f && lo <= hi))
      return setting_error("height band", "needs finite LO,HI with 0 <= LO <= HI (metres above the surface below)");
  }
  if (!(s.leak_ratio > 0.0f && std::isfinite(s.leak_ratio))) return setting_error("leak ratio", "must be above 0");
  return Ok{};
}

std::string volume_kind(const std::string& name) {
  std::size_t end = name.size();
  while (end > 0 && std::isdigit(static_cast<unsigned char>(name[end - 1])) != 0) --end;
  if (end < name.size()) {
    while (end > 0 && (name[end - 1] == ' ' || name[end - 1] == '_' || name[end - 1] == '-' || name[end - 1] == '#' ||
                       name[end - 1] == '.'))
      --end;
  }
  return end == 0 ? std::string("volume") : name.substr(0, end);
}

ErrorStats error_stats(std::vector<double> values) {
  ErrorStats out;
  if (values.empty()) return out;
  std::sort(values.begin(), values.end());
  out.median = percentile(values, 50.0);
  out.p95 = percentile(values, 95.0);
  out.max = values.back();
  double sum = 0.0;
  for (const double v : values) sum += v;
  out.mean = sum / static_cast<double>(values.size());
  return out;
}

std::vector<Vec3> fibonacci_directions(int count) {
  std::vector<Vec3> out;
  out.reserve(static_cast<std::size_t>(std::max(count, 0)));
  // Golden-angle spiral in equal-area bands of z.
  const double golden = kPiD * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    out.push_back(normalize(
        Vec3{static_cast<float>(r * std::cos(phi)), static_cast<float>(r * std::sin(phi)), static_cast<float>(z)}));
  }
  return out;
}

Vec3 punctual_direct_irradiance(const PathTracer& tracer, const Vec3& p, const Vec3& n, RayCounts& counts) {
  Vec3 e{};
  for (const PunctualLight& light : tracer.lights().punctual()) {
    LightIncidence inc;
    if (!punctual_incidence(light, p, inc)) continue;
    const float cos_theta = dot(n, inc.direction);
    if (cos_theta <= 0.0f) continue;
    Ray r;
    r.origin = p;
    r.direction = inc.direction;
    r.tfar = std::isfinite(inc.distance) ? inc.distance * kShadowShorten : kInfinity;
    ++counts.occlusion;
    if (tracer.tracer().occluded(r)) continue;
    e += inc.irradiance * cos_theta;
  }
  return e;
}

Vec3 reference_irradiance(const PathTracer& tracer, const Vec3& p, const Vec3& n, int paths, bool include_direct,
                          std::uint64_t key, PathWorkspace& workspace, RayCounts& counts, float* stderr_out) {
  PROBEKIT_ASSERT(paths >= 1, "needs at least one path");
  Scratch s;
  std::swap(s.paths, workspace);
  const Vec3 e = reference_with_scratch(tracer, p, n, paths, include_direct, key, s, counts, stderr_out);
  std::swap(s.paths, workspace);
  return e;
}

namespace {

Aabb bounding_box(const OrientedBox& box) {
  Aabb b{Vec3{kInfinity, kInfinity, kInfinity}, Vec3{-kInfinity, -kInfinity, -kInfinity}};
  for (int corner = 0; corner < 8; ++corner) {
    Vec3 local;
    for (int a = 0; a < 3; ++a) local[a] = ((corner >> a) & 1) != 0 ? box.half_extents[a] : -box.half_extents[a];
    const Vec3 p = local_to_world(box, local);
    for (int a = 0; a < 3; ++a) {
      b.min[a] = std::min(b.min[a], p[a]);
      b.max[a] = std::max(b.max[a], p[a]);
    }
  }
  return b;
}

Aabb intersection(const Aabb& a, const Aabb& b) {
  Aabb out;
  for (int k = 0; k < 3; ++k) {
    out.min[k] = std::max(a.min[k], b.min[k]);
    out.max[k] = std::max(out.min[k], std::min(a.max[k], b.max[k]));
  }
  return out;
}

double box_volume(const Aabb& b) {
  const Vec3 d = b.size();
  return static_cast<double>(d.x) * static_cast<double>(d.y) * static_cast<double>(d.z);
}

bool inside_box(const OrientedBox& box, const Vec3& p) {
  const Vec3 local = world_to_local(box, p);
  // A hair of slack: a point drawn on the box's own face must not be lost to rounding.
  for (int a = 0; a < 3; ++a) {
    if (std::fabs(local[a]) > box.half_extents[a] * (1.0f + 1e-5f)) return false;
  }
  return true;
}

// Metres from p down (-Y) to the first surface; infinity when there is none.
float height_above_surface(const Tracer& tracer, const Vec3& p, RayCounts& counts) {
  Ray down;
  down.origin = p;
  down.direction = {0.0f, -1.0f, 0.0f};
  ++counts.intersect;
  const Hit hit = tracer.intersect(down);
  return hit.valid() ? hit.t : kInfinity;
}

// What placing and measuring one point needs: the world, its lookup, and how points are drawn.
struct PointContext {
  PointContext(const PathTracer& t, const ProbeWorld& w, const VerifySettings& s)
      : tracer(t), world(w), settings(s), lookup(w) {
    // Volumes are drawn by box volume; in a region, by the volume of the part of their bounding
    // box inside it (times the share of that box the volume fills).
    for (const ProbeVolume& v : world.volumes) {
      const Vec3 h = v.box.half_extents;
      const double box = 8.0 * static_cast<double>(h.x) * static_cast<double>(h.y) * static_cast<double>(h.z);
      if (settings.region) {
        const Aabb bounds = bounding_box(v.box);
        draw_boxes.push_back(intersection(bounds, *settings.region));
        const double whole = box_volume(bounds);
        total += whole > 0.0 ? box * box_volume(draw_boxes.back()) / whole : 0.0;
      } else {
        total += box;
      }
      cumulative.push_back(total);
    }
    // The bake's reach per volume, for reject_outside_world.
    for (const ProbeVolume& v : world.volumes) reach.push_back(volume_reach(v, ValiditySettings{}));
    base_normals = fibonacci_directions(settings.normals);
    floor_capture.face_size = settings.floor_face_size;
    floor_capture.samples_per_texel = settings.floor_samples_per_texel;
    floor_capture.include_direct = settings.include_direct;
    floor_capture.reach = kInfinity;
    if (settings.reject_solids) solids = ClosedSolids::find(tracer.tracer().scene());
  }
  std::size_t pick_volume(double pick) const {
    return static_cast<std::size_t>(
        std::min<std::ptrdiff_t>(std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
                                 static_cast<std::ptrdiff_t>(cumulative.size()) - 1));
  }

  const PathTracer& tracer;
  const ProbeWorld& world;
  const VerifySettings& settings;
  const WorldLookup lookup;
  std::vector<double> cumulative;
  double total = 0.0;
  std::vector<float> reach;
  std::vector<Vec3> base_normals;
  CaptureSettings floor_capture;
  std::vector<Aabb> draw_boxes;  // with a region: per volume, where its points are drawn
  ClosedSolids solids;           // with reject_solids: the scene's closed solids (closed_solids.h)
};

// The samples of a placed point: its normals (the base set under a random turn), each with the
// path-traced reference, the world's irradiance and the exact-L2 floor's.
void measure_point(const PointContext& c, std::size_t i, std::uint64_t key, Rng& rng, PointWork& w, Scratch& s) {
  const VerifySettings& settings = c.settings;
  const Mat3 turn = random_rotation(rng.next_float(), rng.next_float(), rng.next_float());
  const ProbeCapture floor = capture_probe(c.tracer, w.position, c.floor_capture, hash_key({key, 2}), s.capture);
  w.rays += floor.rays;
  const RadianceSh world_sh = c.lookup.sample_sh(w.position);
  for (std::size_t k = 0; k < c.base_normals.size(); ++k) {
    VerifySample sample;
    sample.point = static_cast<std::uint32_t>(i);
    sample.volume = w.volume;
    sample.position = w.position;
    sample.normal = normalize(turn * c.base_normals[k]);
    sample.reference =
        reference_with_scratch(c.tracer, w.position, sample.normal, settings.reference_samples, settings.include_direct,
                               hash_key({key, 3, k}), s, w.rays, &sample.reference_stderr);
    sample.world = eval_irradiance(world_sh, sample.normal);
    sample.floor = eval_irradiance(floor.sh, sample.normal);
    w.samples.push_back(sample);
  }
}

// A candidate in volume vi: uniform in its box, or in the part of its bounding box inside the region.
Vec3 draw_candidate(const PointContext& c, std::size_t vi, Rng& rng) {
  const ProbeVolume& vol = c.world.volumes[vi];
  Vec3 p;
  if (c.settings.region) {
    const Aabb& b = c.draw_boxes[vi];
    for (int a = 0; a < 3; ++a) p[a] = b.min[a] + rng.next_float() * (b.max[a] - b.min[a]);
    return p;
  }
  for (int a = 0; a < 3; ++a) p[a] = (2.0f * rng.next_float() - 1.0f) * vol.box.half_extents[a];
  return local_to_world(vol.box, p);
}

// Whether a candidate lies in its volume (drawn from a region's box, it may not), in the region
// and in the height band.
bool within_limits(const PointContext& c, std::size_t vi, const Vec3& p, PointWork& w) {
  if (c.settings.region && (!inside_box(c.world.volumes[vi].box, p) || !c.settings.region->contains(p))) return false;
  if (c.settings.height_band) {
    const float h = height_above_surface(c.tracer.tracer(), p, w.rays);
    if (!(h >= (*c.settings.height_band)[0] && h <= (*c.settings.height_band)[1])) return false;
  }
  return true;
}

// Point i: candidates drawn until one lies in valid space (or the attempts run out), then measured.
void verify_point(const PointContext& c, std::size_t i, PointWork& w, Scratch& s) {
  const VerifySettings& settings = c.settings;
  const auto point = static_cast<std::uint64_t>(i);
  for (int attempt = 0; attempt < settings.max_attempts && !w.placed; ++attempt) {
    const std::uint64_t key = hash_key({settings.seed, kVerifyTag, point, static_cast<std::uint64_t>(attempt)});
    Rng rng(key);
    const std::size_t vi = c.pick_volume(static_cast<double>(rng.next_float()) * c.total);
    const Vec3 p = draw_candidate(c, vi, rng);
    if (!within_limits(c, vi, p, w)) {
      ++w.outside;
      continue;
    }
    CaptureStats survey =
        survey_probe(c.tracer.tracer(), p, settings.survey_face_size, c.reach[vi], hash_key({key, 1}), w.rays);
    survey_solids(c.tracer.tracer(), c.solids, p, hash_key({key, 2}), survey, w.rays);
    const InvalidReason reason = classify_probe(survey, settings.back_face_threshold);
    if (reason == InvalidReason::inside_geometry || reason == InvalidReason::inside_solid ||
        (settings.reject_outside_world && reason == InvalidReason::outside_world)) {
      ++w.rejected;
      continue;
    }
    w.placed = true;
    w.volume = static_cast<std::uint32_t>(vi);
    w.position = p;
    measure_point(c, i, key, rng, w, s);
  }
}

// The points' samples in point order, with the counts of the report.
Status gather_samples(const std::vector<PointWork>& work, VerifyReport& report) {
  for (const PointWork& w : work) {
    report.candidates_rejected += w.rejected;
    report.candidates_outside += w.outside;
    report.rays += w.rays;
    if (!w.placed) continue;
    ++report.points_used;
    ++report.points_per_volume[w.volume];
    report.samples.insert(report.samples.end(), w.samples.begin(), w.samples.end());
  }
  if (report.samples.empty()) {
    if (report.candidates_outside > 0 && report.candidates_rejected == 0) {
      return Error{"", "verify",
                   "no point was found: every candidate (" + std::to_string(report.candidates_outside) +
                       ") lay outside the region or the height band (do they meet the volumes?)"};
    }
    return Error{"", "verify",
                 "no point in valid space was found: every candidate lay inside geometry (" +
                     std::to_string(report.candidates_rejected) + " tried" +
                     (report.candidates_outside > 0
                          ? ", " + std::to_string(report.candidates_outside) + " more outside the region or band"
                          : std::string()) +
                     ")"};
  }
  return Ok{};
}

// Every sample's errors relative to max(reference, the error floor), and their statistics.
void score_samples(VerifyReport& report, float error_floor_fraction) {
  double sum_y = 0.0;
  for (const VerifySample& s : report.samples) sum_y += static_cast<double>(luminance(s.reference));
  report.mean_reference_luminance = sum_y / static_cast<double>(report.samples.size());
  const double floor_y = static_cast<double>(error_floor_fraction) * report.mean_reference_luminance;
  std::vector<double> world_errors, floor_errors, interp_errors, noise;
  double signed_sum = 0.0;
  for (VerifySample& s : report.samples) {
    const double ref = luminance(s.reference);
    double d = std::max(ref, floor_y);
    if (!(d > 0.0)) d = 1.0;  // an all-black scene: absolute errors
    const double yw = luminance(s.world);
    const double yf = luminance(s.floor);
    s.world_error = static_cast<float>(std::fabs(yw - ref) / d);
    s.floor_error = static_cast<float>(std::fabs(yf - ref) / d);
    s.interpolation_error = static_cast<float>(std::fabs(yw - yf) / d);
    s.world_signed = static_cast<float>((yw - ref) / d);
    world_errors.push_back(s.world_error);
    floor_errors.push_back(s.floor_error);
    interp_errors.push_back(s.interpolation_error);
    noise.push_back(static_cast<double>(s.reference_stderr) / d);
    signed_sum += static_cast<double>(s.world_signed);
  }
  report.world = error_stats(world_errors);
  report.floor = error_stats(floor_errors);
  report.interpolation = error_stats(interp_errors);
  report.median_reference_noise = error_stats(noise).median;
  report.world_bias = signed_sum / static_cast<double>(report.samples.size());
}

bool is_leak(const VerifySample& s, float ratio) { return s.world_error > ratio * s.floor_error; }

double leak_share(const std::vector<const VerifySample*>& samples, float ratio) {
  if (samples.empty()) return 0.0;
  std::size_t leaks = 0;
  for (const VerifySample* s : samples) leaks += is_leak(*s, ratio) ? 1u : 0u;
  return static_cast<double>(leaks) / static_cast<double>(samples.size());
}

// The errors per volume kind, kinds in order of their first volume.
std::vector<VerifyGroup> group_by_kind(const VerifyReport& report) {
  std::vector<VerifyGroup> groups;
  std::vector<std::size_t> group_of(report.volume_names.size());
  for (std::size_t v = 0; v < report.volume_names.size(); ++v) {
    const std::string kind = volume_kind(report.volume_names[v]);
    auto it = std::find_if(groups.begin(), groups.end(), [&](const VerifyGroup& g) { return g.kind == kind; });
    if (it == groups.end()) it = groups.insert(groups.end(), VerifyGroup{kind, {}, 0, {}, {}, 0.0});
    it->volumes.push_back(static_cast<std::uint32_t>(v));
    it->points += report.points_per_volume[v];
    group_of[v] = static_cast<std::size_t>(it - groups.begin());
  }
  std::vector<std::vector<const VerifySample*>> members(groups.size());
  for (const VerifySample& s : report.samples) members[group_of[s.volume]].push_back(&s);
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::vector<double> world, floor;
    for (const VerifySample* s : members[g]) {
      world.push_back(s->world_error);
      floor.push_back(s->floor_error);
    }
    groups[g].world = error_stats(world);
    groups[g].floor = error_stats(floor);
    groups[g].leak_share = leak_share(members[g], report.settings.leak_ratio);
  }
  return groups;
}

VerifyLitBy lit_by(const WorldLookup& lookup, const Vec3& p) {
  const SampleBreakdown breakdown = lookup.explain(p);
  VerifyLitBy out;
  out.global = breakdown.global_weight;
  for (const VolumeContribution& v : breakdown.volumes) {
    if (v.effective > 0.0f) out.volumes.push_back({v.volume, v.effective});
  }
  std::stable_sort(out.volumes.begin(), out.volumes.end(),
                   [](const VerifyLitBy::Share& a, const VerifyLitBy::Share& b) { return a.effective > b.effective; });
  return out;
}

// The indices of the `count` samples with the largest world error, largest first.
std::vector<std::uint32_t> worst_samples(const std::vector<VerifySample>& samples, int count) {
  std::vector<std::uint32_t> order(samples.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return samples[a].world_error > samples[b].world_error; });
  order.resize(std::min(order.size(), static_cast<std::size_t>(count)));
  return order;
}

}  // namespace

Result<VerifyReport> verify_world(const PathTracer& tracer, const ProbeWorld& world, const VerifySettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  if (Status s = validate_verify_settings(settings); !s.ok()) return s.error();
  if (Status s = validate_world(world); !s.ok()) return s.error();
  if (world.volumes.empty()) return Error{"", "volumes", "the world has no volumes to place verification points in"};
  const PointContext context(tracer, world, settings);
  if (settings.region && !(context.total > 0.0))
    return Error{"", "region", "the region meets no volume of the world", ErrorKind::invalid_argument};
  std::vector<PointWork> work(static_cast<std::size_t>(settings.points));
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, work.size(), 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        const detail::FtzGuard ftz;
        Scratch& s = scratch.local();
        for (std::size_t i = range.begin(); i != range.end(); ++i) verify_point(context, i, work[i], s);
      },
      tbb::simple_partitioner());
  // A ray the tracer refused (a point out of its range) leaves a wrong reference: refuse it.
  if (auto error = tracer.tracer().first_error()) return *error;

  VerifyReport report;
  report.settings = settings;
  report.points_requested = static_cast<std::uint32_t>(settings.points);
  report.points_per_volume.assign(world.volumes.size(), 0);
  if (Status s = gather_samples(work, report); !s.ok()) return s.error();
  score_samples(report, settings.error_floor_fraction);
  report.worst = worst_samples(report.samples, settings.worst_samples);
  for (const std::uint32_t i : report.worst)
    report.worst_lit_by.push_back(lit_by(context.lookup, report.samples[i].position));
  for (const ProbeVolume& v : world.volumes) report.volume_names.push_back(v.name);
  std::vector<const VerifySample*> all;
  for (const VerifySample& x : report.samples) all.push_back(&x);
  report.leak_share = leak_share(all, settings.leak_ratio);
  report.kinds = group_by_kind(report);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

namespace {

std::string volume_label(const VerifyReport& r, std::uint32_t v) {
  const std::string name = v < r.volume_names.size() ? r.volume_names[v] : std::string();
  return "volume " + std::to_string(v) + (name.empty() ? "" : " '" + name + "'");
}

// "volume 2 'road 2' 70%, global 30%".
std::string lit_by_text(const VerifyReport& r, const VerifyLitBy& l) {
  std::string out;
  char buf[32];
  for (const VerifyLitBy::Share& s : l.volumes) {
    std::snprintf(buf, sizeof buf, " %.0f%%", 100.0 * static_cast<double>(s.effective));
    out += (out.empty() ? "" : ", ") + volume_label(r, s.volume) + buf;
  }
  if (l.global > 0.0f || out.empty()) {
    std::snprintf(buf, sizeof buf, "global probe %.0f%%", 100.0 * static_cast<double>(l.global));
    out += (out.empty() ? "" : ", ") + std::string(buf);
  }
  return out;
}

std::string kinds_table(const VerifyReport& r) {
  std::string out =
      "\nper volume kind                    volumes points  world median     p95  floor median     p95   leaks\n";
  char buf[256];
  for (const VerifyGroup& g : r.kinds) {
    std::snprintf(buf, sizeof buf, "  %-32.32s %7zu %6u      %s %s      %s %s %s\n", g.kind.c_str(), g.volumes.size(),
                  g.points, percent(g.world.median).c_str(), percent(g.world.p95).c_str(),
                  percent(g.floor.median).c_str(), percent(g.floor.p95).c_str(), percent(g.leak_share).c_str());
    out += buf;
  }
  return out;
}

std::string limits_text(const VerifySettings& s) {
  std::string out;
  char buf[192];
  if (s.region) {
    std::snprintf(buf, sizeof buf, "; region %s to %s", vec_text(s.region->min).c_str(),
                  vec_text(s.region->max).c_str());
    out += buf;
  }
  if (s.height_band) {
    std::snprintf(buf, sizeof buf, "; %g to %g m above the surface below", static_cast<double>((*s.height_band)[0]),
                  static_cast<double>((*s.height_band)[1]));
    out += buf;
  }
  return out;
}

}  // namespace

std::string format_verify_table(const VerifyReport& r) {
  std::string out;
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "%u of %u points placed (%llu candidates inside geometry%s redrawn), %d normals each, %d reference paths per "
      "normal, SH floor from %d x %d x 6 captures at %d paths per texel",
      r.points_used, r.points_requested, static_cast<unsigned long long>(r.candidates_rejected),
      r.settings.reject_outside_world ? " or outside the world" : "", r.settings.normals, r.settings.reference_samples,
      r.settings.floor_face_size, r.settings.floor_face_size, r.settings.floor_samples_per_texel);
  out += buf;
  out += limits_text(r.settings);
  if (r.candidates_outside > 0)
    out += " (" + std::to_string(r.candidates_outside) + " candidates outside them redrawn)";
  out += "\n";
  out += "\nrelative irradiance error (luminance)          median       p95       max      mean\n";
  const auto row = [&](const char* name, const ErrorStats& s) {
    std::snprintf(buf, sizeof buf, "  %-44s%s  %s  %s  %s\n", name, percent(s.median).c_str(), percent(s.p95).c_str(),
                  percent(s.max).c_str(), percent(s.mean).c_str());
    out += buf;
  };
  row("world lookup vs reference", r.world);
  row("exact L2 at the point vs reference (floor)", r.floor);
  row("world lookup vs exact L2 (interp., leaks)", r.interpolation);
  std::snprintf(buf, sizeof buf,
                "\nworld bias (mean signed error): %+.2f%% (negative: darker than the reference)\n"
                "reference noise (median standard error): %.2f%%; mean reference irradiance (Y): %.4g\n"
                "errors are relative to max(reference, %.0f%% of the mean reference)\n",
                100.0 * r.world_bias, 100.0 * r.median_reference_noise, r.mean_reference_luminance,
                100.0 * static_cast<double>(r.settings.error_floor_fraction));
  out += buf;
  std::snprintf(buf, sizeof buf, "leaks (world error above %gx the floor error): %.2f%% of samples\n",
                static_cast<double>(r.settings.leak_ratio), 100.0 * r.leak_share);
  out += buf;
  out += "points per volume:";
  for (std::size_t v = 0; v < r.points_per_volume.size(); ++v) out += " " + std::to_string(r.points_per_volume[v]);
  out += "\n";
  out += kinds_table(r);
  if (!r.worst.empty()) {
    out += "\nworst samples (luminance of irradiance):\n";
    std::snprintf(buf, sizeof buf, "  %5s %6s  %-26s %-26s %10s %10s %10s %8s\n", "point", "volume", "position",
                  "normal", "reference", "world", "floor", "error");
    out += buf;
    for (std::size_t k = 0; k < r.worst.size(); ++k) {
      const VerifySample& s = r.samples[r.worst[k]];
      std::snprintf(buf, sizeof buf, "  %5u %6u  %-26s %-26s %10.4g %10.4g %10.4g %s\n", s.point, s.volume,
                    vec_text(s.position).c_str(), vec_text(s.normal).c_str(),
                    static_cast<double>(luminance(s.reference)), static_cast<double>(luminance(s.world)),
                    static_cast<double>(luminance(s.floor)), percent(s.world_error).c_str());
      out += buf;
      if (k < r.worst_lit_by.size()) out += "                lit by " + lit_by_text(r, r.worst_lit_by[k]) + "\n";
    }
  }
  std::snprintf(buf, sizeof buf, "\n%llu rays in %.2f s\n", static_cast<unsigned long long>(r.rays.total()), r.seconds);
  out += buf;
  return out;
}

std::string verify_report_json(const VerifyReport& r) {
  using ojson = nlohmann::ordered_json;
  const VerifySettings& s = r.settings;
  ojson j;
  j["settings"] = {{"points", s.points},
                   {"normals", s.normals},
                   {"reference_samples", s.reference_samples},
                   {"floor_face_size", s.floor_face_size},
                   {"floor_samples_per_texel", s.floor_samples_per_texel},
                   {"include_direct", s.include_direct},
                   {"back_face_threshold", s.back_face_threshold},
                   {"reject_outside_world", s.reject_outside_world},
                   {"error_floor_fraction", s.error_floor_fraction},
                   {"leak_ratio", s.leak_ratio},
                   {"seed", s.seed}};
  j["settings"]["region"] =
      s.region ? ojson{{"min", vec_json(s.region->min)}, {"max", vec_json(s.region->max)}} : ojson(nullptr);
  j["settings"]["height_band"] =
      s.height_band ? ojson::array({(*s.height_band)[0], (*s.height_band)[1]}) : ojson(nullptr);
  j["points_requested"] = r.points_requested;
  j["points_used"] = r.points_used;
  j["candidates_rejected"] = r.candidates_rejected;
  j["points_per_volume"] = r.points_per_volume;
  j["mean_reference_luminance"] = r.mean_reference_luminance;
  j["median_reference_noise"] = r.median_reference_noise;
  j["error"] = {
      {"world", stats_json(r.world)}, {"floor", stats_json(r.floor)}, {"interpolation", stats_json(r.interpolation)}};
  j["world_bias"] = r.world_bias;
  j["candidates_outside"] = r.candidates_outside;
  j["leak_share"] = r.leak_share;
  ojson kinds = ojson::array();
  for (const VerifyGroup& g : r.kinds) {
    kinds.push_back({{"kind", g.kind},
                     {"volumes", g.volumes},
                     {"points", g.points},
                     {"world", stats_json(g.world)},
                     {"floor", stats_json(g.floor)},
                     {"leak_share", g.leak_share}});
  }
  j["kinds"] = std::move(kinds);
  j["worst"] = r.worst;
  ojson worst_points = ojson::array();
  for (std::size_t k = 0; k < r.worst.size() && k < r.worst_lit_by.size(); ++k) {
    const VerifySample& x = r.samples[r.worst[k]];
    const VerifyLitBy& l = r.worst_lit_by[k];
    ojson lit = ojson::array();
    for (const VerifyLitBy::Share& v : l.volumes) {
      lit.push_back({{"volume", v.volume},
                     {"name", v.volume < r.volume_names.size() ? r.volume_names[v.volume] : std::string()},
                     {"share", v.effective}});
    }
    worst_points.push_back({{"sample", r.worst[k]},
                            {"point", x.point},
                            {"position", vec_json(x.position)},
                            {"normal", vec_json(x.normal)},
                            {"world_error", x.world_error},
                            {"floor_error", x.floor_error},
                            {"lit_by", {{"volumes", lit}, {"global", l.global}}}});
  }
  j["worst_points"] = std::move(worst_points);
  ojson samples = ojson::array();
  for (const VerifySample& x : r.samples) {
    samples.push_back({{"point", x.point},
                       {"volume", x.volume},
                       {"position", vec_json(x.position)},
                       {"normal", vec_json(x.normal)},
                       {"reference", vec_json(x.reference)},
                       {"reference_stderr", x.reference_stderr},
                       {"world", vec_json(x.world)},
                       {"floor", vec_json(x.floor)},
                       {"world_error", x.world_error},
                       {"floor_error", x.floor_error},
                       {"interpolation_error", x.interpolation_error}});
  }
  j["samples"] = std::move(samples);
  j["rays"] = r.rays.total();
  j["seconds"] = r.seconds;
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

namespace {

struct Plot {
  io::ImageRgb8& image;
  void put(int x, int y, detail::Rgb8 c) const {
    if (x < 0 || y < 0 || x >= image.width || y >= image.height) return;
    const std::size_t i =
        (static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) + static_cast<std::size_t>(x)) * 3;
    image.pixels[i] = c.r;
    image.pixels[i + 1] = c.g;
    image.pixels[i + 2] = c.b;
  }
  // A line of the given thickness (DDA, square pen).
  void line(float x0, float y0, float x1, float y1, detail::Rgb8 c, int thickness) const {
    const float dx = x1 - x0, dy = y1 - y0;
    const int steps = std::max(1, static_cast<int>(std::ceil(std::max(std::fabs(dx), std::fabs(dy)))));
    for (int s = 0; s <= steps; ++s) {
      const float t = static_cast<float>(s) / static_cast<float>(steps);
      const int x = static_cast<int>(std::lround(x0 + dx * t));
      const int y = static_cast<int>(std::lround(y0 + dy * t));
      for (int a = 0; a < thickness; ++a) {
        for (int b = 0; b < thickness; ++b) put(x + a - thickness / 2, y + b - thickness / 2, c);
      }
    }
  }
};

std::string percent_label(double v) {
  char buf[32];
  if (v < 0.01) {
    std::snprintf(buf, sizeof buf, "%.1f%%", 100.0 * v);
  } else {
    std::snprintf(buf, sizeof buf, "%.0f%%", 100.0 * v);
  }
  return buf;
}

}  // namespace

namespace {

// The plot area of the verification figure and its two scales: x is log10 of the error from
// 0.1 % to the first decade holding the largest error (at least 100 %), y the share of samples.
struct FigureAxes {
  int left = 0, right = 0, top = 0, bottom = 0;
  double lo = -3.0, hi = 0.0;
  float x_of(double e) const {
    const double l = e > 0.0 ? std::clamp(std::log10(e), lo, hi) : lo;
    return static_cast<float>(left) + static_cast<float>((l - lo) / (hi - lo)) * static_cast<float>(right - left);
  }
  float y_of(double share) const {
    return static_cast<float>(bottom) - static_cast<float>(share) * static_cast<float>(bottom - top);
  }
};

constexpr detail::Rgb8 kFigureInk{40, 40, 40}, kFigureGrid{220, 220, 220}, kFigureFaint{120, 120, 120};

struct FigureSeries {
  const char* name;
  const ErrorStats* stats;
  float VerifySample::*member;
  detail::Rgb8 colour;
};

// Grid lines with their labels, the axes and the titles.
void draw_figure_axes(io::ImageRgb8& image, const Plot& plot, const FigureAxes& a, std::size_t samples, int scale) {
  const int th = detail::text_height(scale);
  for (double d = a.lo; d <= a.hi + 1e-9; d += 1.0) {
    const float x = a.x_of(std::pow(10.0, d));
    plot.line(x, static_cast<float>(a.top), x, static_cast<float>(a.bottom), kFigureGrid, 1);
    const std::string label = percent_label(std::pow(10.0, d));
    detail::draw_text(image, static_cast<int>(x) - detail::text_width(label, scale) / 2, a.bottom + 6 * scale, label,
                      kFigureInk, scale);
  }
  for (int q = 0; q <= 4; ++q) {
    const float y = a.y_of(0.25 * q);
    plot.line(static_cast<float>(a.left), y, static_cast<float>(a.right), y, kFigureGrid, 1);
    const std::string label = std::to_string(25 * q) + "%";
    detail::draw_text(image, a.left - 6 * scale - detail::text_width(label, scale), static_cast<int>(y) - th / 2, label,
                      kFigureInk, scale);
  }
  plot.line(static_cast<float>(a.left), static_cast<float>(a.bottom), static_cast<float>(a.right),
            static_cast<float>(a.bottom), kFigureInk, 1);
  plot.line(static_cast<float>(a.left), static_cast<float>(a.top), static_cast<float>(a.left),
            static_cast<float>(a.bottom), kFigureInk, 1);
  detail::draw_text(image, a.left, 6 * scale, "SHARE OF SAMPLES WITH RELATIVE IRRADIANCE ERROR AT MOST X", kFigureInk,
                    scale);
  const std::string axis = "RELATIVE ERROR (LUMINANCE), " + std::to_string(samples) + " SAMPLES";
  detail::draw_text(image, (a.left + a.right - detail::text_width(axis, 1)) / 2, image.height - th / scale - 6, axis,
                    kFigureFaint, 1);
}

// The cumulative distribution of one error, as steps: along, then up.
void draw_figure_curve(const Plot& plot, const FigureAxes& a, const VerifyReport& r, const FigureSeries& s, int scale) {
  std::vector<double> values;
  values.reserve(r.samples.size());
  for (const VerifySample& x : r.samples) values.push_back(static_cast<double>(x.*(s.member)));
  std::sort(values.begin(), values.end());
  float px = a.x_of(0.0), py = a.y_of(0.0);
  const auto n = static_cast<double>(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const float x = a.x_of(values[i]);
    const float y = a.y_of(static_cast<double>(i + 1) / n);
    plot.line(px, py, x, py, s.colour, 2 * scale);
    plot.line(x, py, x, y, s.colour, 2 * scale);
    px = x;
    py = y;
  }
  plot.line(px, py, static_cast<float>(a.right), py, s.colour, 2 * scale);
}

// The legend in the lower right of the plot, where the curves (rising to the right) leave room;
// drawn after them, so that it stays readable where they cross it.
void draw_figure_legend(io::ImageRgb8& image, const Plot& plot, const FigureAxes& a,
                        std::span<const FigureSeries> series) {
  const int lh = detail::text_height(1) + 8;
  const int legend_w = 22 + detail::text_width("SH FLOOR (EXACT L2) 100.0% / 100.0%", 1) + 8;
  const int legend_x = a.right - legend_w - 8;
  int legend_y = a.bottom - 4 * lh - 8;
  detail::fill_rect(image, legend_x - 6, legend_y - 6, legend_w + 12, 4 * lh + 4, {255, 255, 255});
  detail::draw_text(image, legend_x + 22, legend_y, "MEDIAN / 95TH PERCENTILE", kFigureFaint, 1);
  legend_y += lh;
  for (const FigureSeries& s : series) {
    const std::string label =
        std::string(s.name) + " " + percent_label(s.stats->median) + " / " + percent_label(s.stats->p95);
    plot.line(static_cast<float>(legend_x), static_cast<float>(legend_y + detail::text_height(1) / 2),
              static_cast<float>(legend_x + 16), static_cast<float>(legend_y + detail::text_height(1) / 2), s.colour,
              3);
    detail::draw_text(image, legend_x + 22, legend_y, label, kFigureInk, 1);
    legend_y += lh;
  }
}

}  // namespace

io::ImageRgb8 render_verify_figure(const VerifyReport& r, int width, int height) {
  width = std::clamp(width, 320, 4096);
  height = std::clamp(height, 200, 4096);
  io::ImageRgb8 image(width, height);
  std::fill(image.pixels.begin(), image.pixels.end(), std::uint8_t{255});
  const Plot plot{image};
  const int scale = width >= 640 ? 2 : 1;
  const int th = detail::text_height(scale);
  FigureAxes axes;
  axes.left = 16 * scale + detail::text_width("100%", scale);
  axes.right = width - 8 * scale - detail::text_width("1000%", scale) / 2;
  axes.top = 2 * th + 8 * scale;
  axes.bottom = height - 2 * th - 12 * scale;
  const double largest = std::max({r.world.max, r.floor.max, r.interpolation.max, 1.0});
  axes.hi = std::ceil(std::log10(largest) - 1e-9);
  draw_figure_axes(image, plot, axes, r.samples.size(), scale);
  const FigureSeries series[3] = {
      {"WORLD LOOKUP", &r.world, &VerifySample::world_error, {31, 119, 180}},
      {"SH FLOOR (EXACT L2)", &r.floor, &VerifySample::floor_error, {255, 127, 14}},
      {"WORLD VS FLOOR", &r.interpolation, &VerifySample::interpolation_error, {44, 160, 44}}};
  for (const FigureSeries& s : series) draw_figure_curve(plot, axes, r, s, scale);
  draw_figure_legend(image, plot, axes, series);
  return image;
}

}  // namespace probekit::bake
