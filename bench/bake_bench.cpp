// Baker benchmarks: the ray rate of Embree itself against the baker's effective ray rate,
// probes per second, and the accuracy-vs-time study behind the default capture face size.
//
// Scenes: the Cornell box (../shared/data/scenes/cornell-box, 36 triangles: Embree at its
// fastest, so the baker's own work weighs most) and a larger one, the generated race track
// (scene/track.h, 1 km lap, about 39 000 triangles; its first three road volumes, under the
// analytic sky and sun that `probekit bake --sky analytic` uses).
//
//  - BM_EmbreeRaw/<scene>/<kind>: rtcIntersect1 / rtcOccluded1 (and the coherent stream for
//    camera rays) over rays recorded from the baker's own distribution: camera rays through the
//    texels of 16^2 cubemaps at the bake's probe positions, up to three cosine-weighted
//    bounces from every hit, and a shadow ray from every hit towards the light (a point on the
//    lamp; the sun). Nothing but traversal is timed: the ceiling a CPU baker works against.
//  - BM_Bake/<scene>/<threads>: the whole bake at the default quality (face 16, 4 paths a
//    texel, 3 bounces), setup and repair included. Counters: probes/s, the baker's rays/s
//    (every closest-hit and shadow ray it traced over its wall time), and vs_raw: the time
//    Embree alone needs for the bake's ray counts (camera and survey rays at the stream rate, other
//    closest-hit rays at the bounce rate, shadow rays at the shadow rate, all measured just
//    before on as many threads) over the bake's time, i.e. the share of the time spent inside
//    Embree. The target is at least 0.7.
//  - BM_CaptureQuality/<face>/<samples>: captures at 8 points of the Cornell box against a
//    reference (face 64, 16 paths a texel, 393 216 paths), 4 seeds each; counters: the
//    relative RMS error of the irradiance over 26 normals (err), its 90th percentile over
//    points and seeds (err_p90), and the CPU time per probe (time_per_probe, single thread). docs/baking.md
//    chooses the default face size from these.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "probekit/bake/bake.h"
#include "probekit/bake/capture.h"
#include "probekit/bake/rng.h"
#include "probekit/bake/sampling.h"
#include "probekit/bake/sky.h"
#include "probekit/bake/tracer.h"
#include "probekit/bake/validity.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/scene/track.h"
#include "probekit/scene/volume_placement.h"

namespace {

using namespace probekit;
using namespace probekit::bake;

struct BenchScene {
  std::string name;
  scene::Scene scene;
  std::vector<scene::VolumeDescription> volumes;
  Sky sky;
  // Where the shadow rays of the raw measurement go from a surface point: a point on the
  // lamp, or far along the sun direction.
  std::function<Vec3(const Vec3& from, Rng& rng)> light_point;
};

const BenchScene* cornell() {
  static std::optional<BenchScene> data;
  static bool tried = false;
  if (!tried) {
    tried = true;
    const std::filesystem::path path =
        std::filesystem::path(PROBEKIT_SHARED_DIR) / "data/scenes/cornell-box/CornellBox-Original.gltf";
    auto s = scene::import_gltf(path);
    if (s.ok()) {
      BenchScene c;
      c.name = "cornell";
      c.scene = std::move(*s);
      scene::VolumeDescription v;
      v.name = "room";
      v.source = "bench";
      v.box.centre = {0.0f, 1.0f, 0.0f};
      v.box.half_extents = {0.9f, 0.9f, 0.9f};
      v.density = {5, 5, 5};
      v.fade_distance = {0.3f, 0.3f, 0.3f};
      c.volumes = {v};
      Vec3 lo{}, hi{};
      for (const auto& m : c.scene.meshes) {
        if (c.scene.materials[m.material].emissive()) {
          lo = m.bounds.min;
          hi = m.bounds.max;
        }
      }
      c.light_point = [lo, hi](const Vec3&, Rng& rng) {
        return Vec3{lo.x + rng.next_float() * (hi.x - lo.x), lo.y, lo.z + rng.next_float() * (hi.z - lo.z)};
      };
      data = std::move(c);
    }
  }
  return data ? &*data : nullptr;
}

const BenchScene* track() {
  static std::optional<BenchScene> data;
  static bool tried = false;
  if (!tried) {
    tried = true;
    scene::TrackSettings ts;
    ts.length_m = 1000.0f;
    auto world = scene::generate_track(ts);
    if (world.ok()) {
      auto placement = scene::place_volumes(*world);
      if (placement.ok()) {
        BenchScene t;
        t.name = "track";
        // What `probekit bake track.glb --sky analytic` uses: the Preetham sky and its sun
        // (the default 45 degrees up), which the baker samples with shadow rays.
        const AnalyticSkyParams sky;
        t.sky = Sky::analytic(sky).value();
        const Vec3 sun = sun_direction(sky.sun_elevation_degrees, sky.sun_azimuth_degrees);
        t.scene = std::move(world->scene);
        // The first road volumes: a stretch of about 120 m of road.
        for (std::size_t v = 0; v < placement->volumes.size() && t.volumes.size() < 3; ++v) {
          if (placement->kinds[v] == scene::PlacedVolumeKind::road) t.volumes.push_back(placement->volumes[v]);
        }
        t.light_point = [sun](const Vec3& from, Rng&) { return from + sun * 1000.0f; };
        data = std::move(t);
      }
    }
  }
  return data ? &*data : nullptr;
}

const BenchScene* scene_arg(int index) { return index == 0 ? cornell() : track(); }

RTCRayHit make_ray(const Vec3& o, const Vec3& d) {
  RTCRayHit rh{};
  set_ray_hit(rh, o, d);
  return rh;
}

// Rays of the baker's kinds, recorded by a random walk like the path tracer's.
struct RecordedRays {
  std::vector<RTCRayHit> camera;  // in capture order (coherent per probe and face)
  std::vector<RTCRayHit> bounce;  // incoherent
  std::vector<RTCRay> shadow;
};

RecordedRays record_rays(const Tracer& tracer, const BenchScene& s) {
  RecordedRays out;
  constexpr int kFace = 16;
  Rng rng(hash_key({2024}));
  for (const auto& d : s.volumes) {
    const ProbeVolume vol = scene::to_probe_volume(d);
    for (std::uint32_t k = 0; k < vol.density.z; ++k) {
      for (std::uint32_t j = 0; j < vol.density.y; ++j) {
        for (std::uint32_t i = 0; i < vol.density.x; ++i) {
          const Vec3 p = vol.probe_position(i, j, k);
          for (int f = 0; f < 6; ++f) {
            for (int y = 0; y < kFace; ++y) {
              for (int x = 0; x < kFace; ++x) {
                const Vec3 dir0 = cube_sample_direction(f, static_cast<float>(x) + rng.next_float(),
                                                        static_cast<float>(y) + rng.next_float(), kFace);
                out.camera.push_back(make_ray(p, dir0));
                Vec3 o = p, dir = dir0;
                for (int bounce = 0; bounce < 4; ++bounce) {
                  RTCRayHit rh = make_ray(o, dir);
                  if (bounce > 0) out.bounce.push_back(rh);
                  tracer.intersect(std::span<RTCRayHit>(&rh, 1));
                  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
                  const SurfaceInteraction si =
                      tracer.interaction(dir, rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v);
                  if (si.back_face_black || bounce == 3) break;
                  o = offset_ray_origin(si.position, si.geometric_normal);
                  const Vec3 to = s.light_point(o, rng) - o;
                  RTCRay shadow = make_ray(o, normalize(to)).ray;
                  shadow.tfar = length(to) * 0.999f;
                  out.shadow.push_back(shadow);
                  dir = frame_from_normal(si.shading_normal)
                            .to_world(sample_cosine_hemisphere(rng.next_float(), rng.next_float()));
                }
              }
            }
          }
        }
      }
    }
  }
  return out;
}

// The recorded rays of a scene, made once (recording is single-threaded and slow on the track).
const RecordedRays& recorded_rays(const Tracer& tracer, const BenchScene& s) {
  static std::map<std::string, RecordedRays> cache;
  auto it = cache.find(s.name);
  if (it == cache.end()) it = cache.emplace(s.name, record_rays(tracer, s)).first;
  return it->second;
}

constexpr std::size_t kStreamBatch = 1536;  // one 16^2 capture at 1 path a texel

// Rays per second of the recorded rays on `threads` threads: the median of three replays (the
// machine these figures come from is shared, and one replay can land on a busy moment).
template <class Ray, class Trace>
double replay(const std::vector<Ray>& rays, int threads, Trace trace) {
  const std::size_t chunk = 4 * kStreamBatch;
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  double rates[3];
  for (double& rate : rates) {
    std::vector<Ray> work = rays;
    const auto start = std::chrono::steady_clock::now();
    tbb::parallel_for(std::size_t{0}, (work.size() + chunk - 1) / chunk, [&](std::size_t c) {
      const std::size_t b = c * chunk, e = std::min(work.size(), b + chunk);
      trace(std::span<Ray>(work.data() + b, e - b));
    });
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    rate = static_cast<double>(rays.size()) / seconds;
  }
  std::sort(std::begin(rates), std::end(rates));
  return rates[1];
}

void trace_camera_stream(const Tracer& t, std::span<RTCRayHit> r) {
  for (std::size_t b = 0; b < r.size(); b += kStreamBatch) {
    t.intersect(r.subspan(b, std::min(kStreamBatch, r.size() - b)), RayCoherence::coherent);
  }
}

void BM_EmbreeRaw(benchmark::State& state) {
  const BenchScene* s = scene_arg(static_cast<int>(state.range(0)));
  if (s == nullptr) {
    state.SkipWithError("scene not available (Cornell box: PROBEKIT_SHARED_DIR)");
    return;
  }
  auto tracer = Tracer::create(s->scene);
  const Tracer& t = **tracer;
  const RecordedRays& rays = recorded_rays(t, *s);
  const int kind = static_cast<int>(state.range(1));
  std::size_t count = 0;
  for (auto _ : state) {
    if (kind <= 2) {
      state.PauseTiming();
      std::vector<RTCRayHit> r = kind == 2 ? rays.bounce : rays.camera;
      state.ResumeTiming();
      if (kind == 0) {
        trace_camera_stream(t, r);
      } else {
        t.intersect(r, RayCoherence::incoherent);
      }
      count = r.size();
      benchmark::DoNotOptimize(r.data());
    } else {
      state.PauseTiming();
      std::vector<RTCRay> r = rays.shadow;
      state.ResumeTiming();
      t.occluded(r, RayCoherence::incoherent);
      count = r.size();
      benchmark::DoNotOptimize(r.data());
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * count));
  const char* kinds[] = {"camera rays, coherent stream", "camera rays, rtcIntersect1", "bounce rays, rtcIntersect1",
                         "shadow rays, rtcOccluded1"};
  state.SetLabel(s->name + ": " + kinds[kind] + ", " + std::to_string(s->scene.triangle_count()) + " triangles");
}
BENCHMARK(BM_EmbreeRaw)->ArgsProduct({{0, 1}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond);

void BM_Bake(benchmark::State& state) {
  const BenchScene* s = scene_arg(static_cast<int>(state.range(0)));
  if (s == nullptr) {
    state.SkipWithError("scene not available (Cornell box: PROBEKIT_SHARED_DIR)");
    return;
  }
  const int threads = static_cast<int>(state.range(1));
  BakeInputs in;
  in.scene = &s->scene;
  in.volumes = s->volumes;
  in.sky = s->sky;
  BakeSettings settings;  // the defaults
  settings.threads = static_cast<unsigned>(threads);

  // Embree's own rates for these kinds of rays, on the same number of threads.
  auto tracer = Tracer::create(s->scene);
  const Tracer& t = **tracer;
  const RecordedRays& rays = recorded_rays(t, *s);
  const double raw_camera = replay(rays.camera, threads, [&](std::span<RTCRayHit> r) { trace_camera_stream(t, r); });
  const double raw_bounce =
      replay(rays.bounce, threads, [&](std::span<RTCRayHit> r) { t.intersect(r, RayCoherence::incoherent); });
  const double raw_shadow =
      replay(rays.shadow, threads, [&](std::span<RTCRay> r) { t.occluded(r, RayCoherence::incoherent); });

  BakeReport last;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    auto r = probekit::bake::bake(in, settings);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!r.ok()) {
      state.SkipWithError(r.error().to_string().c_str());
      return;
    }
    last = r->report;
    benchmark::DoNotOptimize(r->world.global_probe);
  }
  const double per_bake = seconds / static_cast<double>(state.iterations());
  // Coherent rays from one point: the captures' camera rays and the relocation surveys'.
  const double camera =
      static_cast<double>(last.captures) * 6.0 * settings.capture.face_size * settings.capture.face_size *
          settings.capture.samples_per_texel +
      static_cast<double>(last.surveys) * 6.0 * settings.validity.survey_face_size * settings.validity.survey_face_size;
  const double other = std::max(0.0, static_cast<double>(last.rays.intersect) - camera);
  const double embree_seconds =
      camera / raw_camera + other / raw_bounce + static_cast<double>(last.rays.occlusion) / raw_shadow;
  state.counters["probes"] = static_cast<double>(last.probes);
  state.counters["probes_per_s"] = static_cast<double>(last.probes) / per_bake;
  state.counters["rays_per_s"] = static_cast<double>(last.rays.total()) / per_bake;
  state.counters["raw_camera_per_s"] = raw_camera;
  state.counters["raw_bounce_per_s"] = raw_bounce;
  state.counters["raw_shadow_per_s"] = raw_shadow;
  state.counters["vs_raw"] = embree_seconds / per_bake;
  state.SetLabel(s->name + ", " + std::to_string(s->scene.triangle_count()) + " triangles");
}
BENCHMARK(BM_Bake)->ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

// --- The face-size study.

const std::vector<Vec3>& study_points() {
  // In the open space of the Cornell box, clear of both blocks: near walls, corners, the lamp.
  static const std::vector<Vec3> points = {{0.0f, 1.0f, 0.5f},  {0.6f, 1.4f, 0.5f},   {-0.6f, 0.4f, 0.5f},
                                           {0.5f, 0.9f, -0.5f}, {-0.3f, 1.6f, -0.3f}, {0.7f, 0.3f, -0.7f},
                                           {0.0f, 1.85f, 0.0f}, {-0.8f, 1.0f, 0.8f}};
  return points;
}

std::vector<Vec3> study_normals() {
  std::vector<Vec3> out;
  for (int z = -1; z <= 1; ++z) {
    for (int y = -1; y <= 1; ++y) {
      for (int x = -1; x <= 1; ++x) {
        if (x != 0 || y != 0 || z != 0)
          out.push_back(normalize(Vec3{static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)}));
      }
    }
  }
  return out;
}

// Relative RMS difference of the irradiance (luminance) over the normals, over the mean.
double irradiance_error(const RadianceSh& sh, const RadianceSh& ref, const std::vector<Vec3>& normals) {
  const IrradianceSh a = convolve_cosine(sh), b = convolve_cosine(ref);
  double sq = 0.0, mean = 0.0;
  for (const Vec3& n : normals) {
    const double ea = luminance(eval_irradiance(a, n)), eb = luminance(eval_irradiance(b, n));
    sq += (ea - eb) * (ea - eb);
    mean += eb;
  }
  mean /= static_cast<double>(normals.size());
  return std::sqrt(sq / static_cast<double>(normals.size())) / mean;
}

struct StudyReference {
  std::unique_ptr<Tracer> tracer;
  std::unique_ptr<LightSet> lights;
  Sky sky;
  std::unique_ptr<PathTracer> paths;
  std::vector<RadianceSh> reference;
};

const StudyReference* study_reference() {
  static std::unique_ptr<StudyReference> data;
  static bool tried = false;
  if (!tried) {
    tried = true;
    const BenchScene* c = cornell();
    if (c == nullptr) return nullptr;
    auto r = std::make_unique<StudyReference>();
    r->tracer = std::move(Tracer::create(c->scene).value());
    r->lights = std::make_unique<LightSet>(*r->tracer);
    r->paths = std::make_unique<PathTracer>(*r->tracer, *r->lights, r->sky, PathSettings{});
    CaptureSettings ref;
    ref.face_size = 64;
    ref.samples_per_texel = 16;
    std::vector<RadianceSh> out(study_points().size());
    std::vector<InvalidReason> reasons(out.size());
    tbb::parallel_for(std::size_t{0}, out.size(), [&](std::size_t i) {
      CaptureWorkspace ws;
      const ProbeCapture capture = capture_probe(*r->paths, study_points()[i], ref, hash_key({777, i}), ws);
      out[i] = capture.sh;
      reasons[i] = classify_probe(capture.stats, kDefaultBackFaceThreshold);
    });
    // A point inside a block would measure the invalid-probe rules, not the capture.
    for (const InvalidReason reason : reasons) {
      if (reason != InvalidReason::none) return nullptr;
    }
    r->reference = std::move(out);
    data = std::move(r);
  }
  return data.get();
}

void BM_CaptureQuality(benchmark::State& state) {
  const StudyReference* ref = study_reference();
  if (ref == nullptr) {
    state.SkipWithError("Cornell box not found under PROBEKIT_SHARED_DIR, or a study point is not a valid probe");
    return;
  }
  CaptureSettings cs;
  cs.face_size = static_cast<int>(state.range(0));
  cs.samples_per_texel = static_cast<int>(state.range(1));
  const std::vector<Vec3> normals = study_normals();
  constexpr int kSeeds = 4;
  std::vector<double> errors;
  CaptureWorkspace ws;
  std::size_t captures = 0;
  for (auto _ : state) {
    errors.clear();
    for (std::size_t p = 0; p < study_points().size(); ++p) {
      for (int seed = 0; seed < kSeeds; ++seed) {
        const ProbeCapture c =
            capture_probe(*ref->paths, study_points()[p], cs, hash_key({static_cast<std::uint64_t>(seed), p}), ws);
        errors.push_back(irradiance_error(c.sh, ref->reference[p], normals));
        ++captures;
      }
    }
  }
  double mean = 0.0;
  for (const double e : errors) mean += e;
  mean /= static_cast<double>(errors.size());
  std::sort(errors.begin(), errors.end());
  state.counters["err"] = mean;
  state.counters["err_p90"] = errors[static_cast<std::size_t>(0.9 * static_cast<double>(errors.size() - 1))];
  // CPU seconds per capture (printed with a time unit).
  state.counters["time_per_probe"] =
      benchmark::Counter(static_cast<double>(captures), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["paths"] = 6.0 * cs.face_size * cs.face_size * cs.samples_per_texel;
}
BENCHMARK(BM_CaptureQuality)
    ->ArgsProduct({{4, 8, 12, 16, 24, 32}, {1, 4}})
    ->Args({8, 16})
    ->Args({16, 16})
    ->Unit(benchmark::kMillisecond);

}  // namespace
