// Probe-world benchmarks: lookups in one volume and along a 5-mile track of 500 volumes, the
// per-frame assignment of 4 players x 2000 objects, per-vertex lighting, file reading, GPU
// packing, and the bytes and irradiance error of each probe encoding. Figures and targets:
// docs/benchmarks.md, "Probe world".
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <benchmark/benchmark.h>

#include "probekit/runtime/format/probes_file.h"
#include "probekit/runtime/format/probes_view.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/storage.h"
#include "probekit/runtime/world/batch_lighting.h"
#include "probekit/runtime/world/gpu_pack.h"
#include "probekit/runtime/world/lookup.h"
#include "probekit/runtime/world/visibility.h"

namespace {

using namespace probekit;

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  float uniform(float lo, float hi) {
    s_ = s_ * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<float>((s_ >> 40) & 0xffffff) / 16777216.0f;
  }

 private:
  std::uint64_t s_;
};

// A probe a real bake could produce: positive c0, higher bands within 40 % of it.
RadianceSh plausible_probe(Rng& rng) {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) {
    const float c0 = rng.uniform(0.3f, 3.0f);
    sh.at(c, 0) = c0;
    for (int i = 1; i < kShCoeffCount; ++i) sh.at(c, i) = c0 * rng.uniform(-0.4f, 0.4f);
  }
  return sh;
}

ProbeVolume filled(const OrientedBox& box, ProbeGridDims dims, const Vec3& fade, Rng& rng, bool some_invalid) {
  ProbeVolume v = make_probe_volume(box, dims, fade);
  for (auto& p : v.probes) p = plausible_probe(rng);
  if (some_invalid) {
    for (std::size_t k = 0; k < v.validity.size(); k += 13) v.validity[k] = 0;
  }
  return v;
}

// One 80 x 20 x 60 m volume with 16 x 5 x 12 probes.
const ProbeWorld& single_world() {
  static const ProbeWorld w = [] {
    Rng rng(1);
    ProbeWorld world;
    world.global_probe = plausible_probe(rng);
    world.volumes.push_back(
        filled({{0, 10, 0}, quat_from_axis_angle({0, 1, 0}, 0.3f), {40, 10, 30}}, {16, 5, 12}, {4, 2, 4}, rng, false));
    return world;
  }();
  return w;
}

// single_world() with a floor 0.5 m above its bottom layer of probes (occluder planes in the
// probes below and above it, world/visibility.h): a quarter of the cells need the per-corner
// visibility test, the rest keep the fast passes.
const ProbeWorld& floored_world() {
  static const ProbeWorld w = [] {
    ProbeWorld world = single_world();
    ProbeVolume& v = world.volumes[0];
    const float diagonal = cell_diagonal(v);
    const float spacing_y = probe_spacing(v).y;
    v.visibility.assign(v.probe_count() * kOctantsPerProbe, kClearOctant);
    for (std::uint32_t k = 0; k < v.density.z; ++k) {
      for (std::uint32_t i = 0; i < v.density.x; ++i) {
        for (int o = 0; o < kOctantsPerProbe; ++o) {
          const bool up = (o & 2) != 0;
          const std::uint32_t j = up ? 0 : 1;  // the layer below sees the floor above it, and the other way
          const OccluderPlane plane{{0.0f, up ? -1.0f : 1.0f, 0.0f}, up ? 0.5f : spacing_y - 0.5f};
          v.visibility[v.probe_index(i, j, k) * kOctantsPerProbe + static_cast<std::size_t>(o)] =
              encode_occluder_plane(plane, diagonal);
        }
      }
    }
    return world;
  }();
  return w;
}

// A closed track 8047 m (5 miles) long, cut into `count` volumes that follow its curves: each
// aligned with the tangent, 24 m wide, 12 m tall, overlapping the next by 4 m of fade, with
// 8 x 3 x 6 probes, some invalid. Every 10th segment has a higher-priority detail volume.
struct Track {
  ProbeWorld world;
  std::vector<Vec3> centre_line;  // points every metre
};

const Track& track() {
  static const Track t = [] {
    Track out;
    const int n = 16384;
    std::vector<Vec3> pts;
    for (int k = 0; k <= n; ++k) {
      const float a = 2 * kPi * static_cast<float>(k) / n;
      pts.push_back({std::cos(a) + 0.3f * std::cos(3 * a) + 0.1f * std::sin(7 * a), 0.004f * std::sin(5 * a),
                     std::sin(a) + 0.25f * std::sin(2 * a)});
    }
    std::vector<float> arc(pts.size(), 0.0f);
    for (std::size_t k = 1; k < pts.size(); ++k) arc[k] = arc[k - 1] + length(pts[k] - pts[k - 1]);
    const float length_m = 8047.0f, scale = length_m / arc.back();
    auto at = [&](float s) {
      const float u = std::clamp(s, 0.0f, length_m) / scale;
      const auto k = static_cast<std::size_t>(
          std::max<std::ptrdiff_t>(1, std::lower_bound(arc.begin(), arc.end(), u) - arc.begin()));
      const float f = (u - arc[k - 1]) / std::max(1e-9f, arc[k] - arc[k - 1]);
      return (pts[k - 1] + (pts[k] - pts[k - 1]) * f) * scale;
    };
    for (int m = 0; m < static_cast<int>(length_m); ++m) out.centre_line.push_back(at(static_cast<float>(m)));
    Rng rng(2);
    out.world.global_probe = plausible_probe(rng);
    out.world.environment_maps = {{"env/sky.exr", {0, 50, 0}}, {"env/forest.exr", {0, 5, 0}}};
    out.world.settings.global_environment_map = 0;
    const int count = 500;
    const float seg = length_m / count;
    for (int k = 0; k < count; ++k) {
      const Vec3 a = at(seg * static_cast<float>(k)), b = at(seg * static_cast<float>(k + 1));
      const Vec3 tangent = normalize(b - a);
      const OrientedBox box{(a + b) * 0.5f + Vec3{0, 4, 0},
                            quat_from_axis_angle({0, 1, 0}, std::atan2(-tangent.z, tangent.x)),
                            {0.5f * length(b - a) + 2.0f, 6.0f, 12.0f}};
      ProbeVolume v = filled(box, {8, 3, 6}, {4, 2, 3}, rng, true);
      v.environment_map = (k / 50) % 2;  // forest and open stretches alternate every 800 m
      out.world.volumes.push_back(std::move(v));
      if (k % 10 == 0) {
        const OrientedBox detail{box.centre, box.rotation, {6, 3, 6}};
        ProbeVolume d = filled(detail, {4, 2, 4}, {2, 1, 2}, rng, false);
        d.priority = 1;
        out.world.volumes.push_back(std::move(d));
      }
    }
    return out;
  }();
  return t;
}

std::vector<Vec3> points_in(const ProbeWorld& w, std::size_t count, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3> out;
  const OrientedBox& b = w.volumes[0].box;
  for (std::size_t k = 0; k < count; ++k) {
    out.push_back(local_to_world(b, {rng.uniform(-1, 1) * b.half_extents.x, rng.uniform(-1, 1) * b.half_extents.y,
                                     rng.uniform(-1, 1) * b.half_extents.z}));
  }
  return out;
}

// Objects near the track: along the centre line, up to 10 m to the side, 0.5 to 3 m up.
std::vector<Vec3> track_objects(std::size_t count, float from_m, float span_m, std::uint64_t seed) {
  const Track& t = track();
  Rng rng(seed);
  std::vector<Vec3> out;
  const auto n = static_cast<float>(t.centre_line.size());
  for (std::size_t k = 0; k < count; ++k) {
    float s = std::fmod(from_m + rng.uniform(0, span_m), n);
    const auto i = static_cast<std::size_t>(s);
    const Vec3 p = t.centre_line[i];
    const Vec3 q = t.centre_line[(i + 1) % t.centre_line.size()];
    const Vec3 side = normalize(cross(q - p, Vec3{0, 1, 0}));
    out.push_back(p + side * rng.uniform(-10, 10) + Vec3{0, rng.uniform(0.5f, 3.0f), 0});
  }
  return out;
}

// 4096 points of a one-volume world, one sample_sh each.
void sample_points_one_by_one(benchmark::State& state, const ProbeWorld& world) {
  const WorldLookup lk(world);
  const std::vector<Vec3> pts = points_in(world, 4096, 3);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(lk.sample_sh(pts[k++ & 4095]));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["ns_per_sample"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The same 4096 points through WorldLookup::sample_batch (grouped), SH only.
void sample_points_in_a_batch(benchmark::State& state, const ProbeWorld& world) {
  const WorldLookup lk(world);
  const std::vector<Vec3> pts = points_in(world, 4096, 3);
  std::vector<RadianceSh> out(pts.size());
  for (auto _ : state) {
    lk.sample_batch(pts, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_sample"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(pts.size()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_SampleSingleVolume(benchmark::State& state) { sample_points_one_by_one(state, single_world()); }
BENCHMARK(BM_SampleSingleVolume);

// The same points through sample_sh_to (the result written in place, as the batch calls do).
void BM_SampleSingleVolumeInPlace(benchmark::State& state) {
  const WorldLookup lk(single_world());
  const std::vector<Vec3> pts = points_in(single_world(), 4096, 3);
  RadianceSh out;
  std::size_t k = 0;
  for (auto _ : state) {
    lk.sample_sh_to(pts[k++ & 4095], out);
    benchmark::DoNotOptimize(out);
  }
  state.counters["ns_per_sample"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SampleSingleVolumeInPlace);

// 16 points cycled over and over: their probes stay in L1, so this is the lookup's arithmetic
// and latency chain without cache misses.
void BM_SampleSingleVolumeHot(benchmark::State& state) {
  const WorldLookup lk(single_world());
  const std::vector<Vec3> pts = points_in(single_world(), 16, 3);
  std::size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(lk.sample_sh(pts[k++ & 15]));
  state.counters["ns_per_sample"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SampleSingleVolumeHot);

void BM_SampleSingleVolumeBatch(benchmark::State& state) { sample_points_in_a_batch(state, single_world()); }
BENCHMARK(BM_SampleSingleVolumeBatch)->Unit(benchmark::kMicrosecond);

// BM_SampleSingleVolume and BM_SampleSingleVolumeBatch on floored_world(): what probe
// visibility costs where a quarter of the cells hold a plane.
void BM_SampleSingleVolumeFloored(benchmark::State& state) { sample_points_one_by_one(state, floored_world()); }
BENCHMARK(BM_SampleSingleVolumeFloored);

void BM_SampleSingleVolumeFlooredBatch(benchmark::State& state) { sample_points_in_a_batch(state, floored_world()); }
BENCHMARK(BM_SampleSingleVolumeFlooredBatch)->Unit(benchmark::kMicrosecond);

void BM_SampleSingleVolumeWithEnv(benchmark::State& state) {
  const WorldLookup lk(single_world());
  const std::vector<Vec3> pts = points_in(single_world(), 4096, 3);
  std::size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(lk.sample(pts[k++ & 4095]));
  state.counters["ns_per_sample"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SampleSingleVolumeWithEnv);

// Random points anywhere along the 5-mile track (cold caches: every sample a different place).
void BM_SampleTrack500Scattered(benchmark::State& state) {
  const WorldLookup lk(track().world);
  const std::vector<Vec3> pts = track_objects(1 << 16, 0, 8047, 4);
  std::size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(lk.sample(pts[k++ & 0xffff]));
  state.counters["ns_per_sample"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["volumes"] = static_cast<double>(track().world.volumes.size());
}
BENCHMARK(BM_SampleTrack500Scattered);

// The same scattered points through sample_batch (SH and environment), 4096 per call.
void BM_SampleTrack500ScatteredBatch(benchmark::State& state) {
  const WorldLookup lk(track().world);
  const std::vector<Vec3> pts = track_objects(1 << 16, 0, 8047, 4);
  std::vector<RadianceSh> sh(4096);
  std::vector<EnvBlend> env(4096);
  std::size_t k = 0;
  for (auto _ : state) {
    lk.sample_batch(std::span<const Vec3>(pts).subspan((k++ & 15) * 4096, 4096), sh, env);
    benchmark::DoNotOptimize(sh.data());
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_sample"] = benchmark::Counter(static_cast<double>(state.iterations()) * 4096.0,
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SampleTrack500ScatteredBatch)->Unit(benchmark::kMicrosecond);

// 4 players spread around the track, 2000 objects within 200 m of each: one frame's assignment
// (SH and environment blend per object), as a game would do it. Arg 1: with caller scratch for
// the batch's chunks (1024 points a chunk instead of 128 on the stack), which groups scattered
// objects of one cell over more of them.
void BM_Assign4Players2000Objects(benchmark::State& state) {
  const WorldLookup lk(track().world);
  std::vector<Vec3> pos;
  for (int p = 0; p < 4; ++p) {
    const std::vector<Vec3> near =
        track_objects(2000, 2000.0f * static_cast<float>(p) + 150.0f, 200.0f, 10u + static_cast<std::uint64_t>(p));
    pos.insert(pos.end(), near.begin(), near.end());
  }
  std::vector<RadianceSh> sh(pos.size());
  std::vector<EnvBlend> env(pos.size());
  std::vector<std::byte> scratch(state.range(0) != 0 ? WorldLookup::kSampleBatchScratchBytes : 0);
  for (auto _ : state) {
    sample_lighting_batch(lk, pos, sh, env, scratch);
    benchmark::DoNotOptimize(sh.data());
    benchmark::ClobberMemory();
  }
  // The benchmark's time is the time of one frame (all 8000 objects).
  state.counters["ns_per_object"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(pos.size()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(state.range(0) != 0 ? "scratch" : "stack");
}
BENCHMARK(BM_Assign4Players2000Objects)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The same frame with the objects in spatial order (as an engine that keeps its objects sorted
// by track position would pass them): consecutive lookups reuse the same probes in cache.
void BM_Assign4Players2000ObjectsSpatialOrder(benchmark::State& state) {
  const WorldLookup lk(track().world);
  std::vector<Vec3> pos;
  for (int p = 0; p < 4; ++p) {
    std::vector<Vec3> near =
        track_objects(2000, 2000.0f * static_cast<float>(p) + 150.0f, 200.0f, 10u + static_cast<std::uint64_t>(p));
    std::sort(near.begin(), near.end(),
              [](const Vec3& a, const Vec3& b) { return a.x + 0.7f * a.z < b.x + 0.7f * b.z; });
    pos.insert(pos.end(), near.begin(), near.end());
  }
  std::vector<RadianceSh> sh(pos.size());
  std::vector<EnvBlend> env(pos.size());
  for (auto _ : state) {
    sample_lighting_batch(lk, pos, sh, env);
    benchmark::DoNotOptimize(sh.data());
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_object"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(pos.size()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Assign4Players2000ObjectsSpatialOrder)->Unit(benchmark::kMicrosecond);

// A 10,000-vertex mesh (a trailer 16 m long) lit per vertex.
void BM_LightVertices10k(benchmark::State& state) {
  const WorldLookup lk(track().world);
  const std::vector<Vec3> pos = track_objects(10000, 3000.0f, 16.0f, 20);
  std::vector<Vec3> nrm(pos.size());
  Rng rng(21);
  for (auto& n : nrm) n = normalize(Vec3{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
  std::vector<Vec3> out(pos.size());
  for (auto _ : state) {
    light_vertices(lk, pos, nrm, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["ns_per_vertex"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(pos.size()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_LightVertices10k)->Unit(benchmark::kMicrosecond);

void BM_BuildLookupTrack(benchmark::State& state) {
  for (auto _ : state) {
    const WorldLookup lk(track().world);
    benchmark::DoNotOptimize(lk.index().cell_count());
  }
}
BENCHMARK(BM_BuildLookupTrack)->Unit(benchmark::kMillisecond);

void BM_ReadProbesFile(benchmark::State& state) {
  ProbesWriteOptions opt;
  opt.encoding = static_cast<ShEncoding>(state.range(0));
  const std::vector<std::uint8_t> bytes = *write_probes(track().world, opt);
  for (auto _ : state) {
    Result<ProbeWorld> w = read_probes(bytes);
    benchmark::DoNotOptimize(w.ok());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(bytes.size()));
  state.counters["file_bytes"] = static_cast<double>(bytes.size());
  state.SetLabel(to_string(opt.encoding));
}
BENCHMARK(BM_ReadProbesFile)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// The same bytes opened where they lie (every check of read_probes, nothing copied), and a
// lookup built on the view (float32 volumes read in place, the others decoded into it).
void BM_OpenProbesViewAndLookup(benchmark::State& state) {
  ProbesWriteOptions opt;
  opt.encoding = static_cast<ShEncoding>(state.range(0));
  const std::vector<std::uint8_t> bytes = *write_probes(track().world, opt);
  for (auto _ : state) {
    Result<ProbesView> view = ProbesView::open(bytes);
    const WorldLookup lookup(view->world());
    benchmark::DoNotOptimize(lookup.memory_bytes());
    state.counters["lookup_bytes"] = static_cast<double>(lookup.memory_bytes());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(bytes.size()));
  state.SetLabel(to_string(opt.encoding));
}
BENCHMARK(BM_OpenProbesViewAndLookup)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// read_probes and a lookup on the copy, for comparison.
void BM_ReadProbesAndLookup(benchmark::State& state) {
  ProbesWriteOptions opt;
  opt.encoding = static_cast<ShEncoding>(state.range(0));
  const std::vector<std::uint8_t> bytes = *write_probes(track().world, opt);
  for (auto _ : state) {
    Result<ProbeWorld> w = read_probes(bytes);
    const WorldLookup lookup(*w);
    benchmark::DoNotOptimize(lookup.memory_bytes());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(bytes.size()));
  state.SetLabel(to_string(opt.encoding));
}
BENCHMARK(BM_ReadProbesAndLookup)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_PackForGpu(benchmark::State& state) {
  for (auto _ : state) {
    auto atlas = pack_volumes_for_gpu(track().world);
    benchmark::DoNotOptimize(atlas.ok());
    state.counters["atlas_bytes"] = static_cast<double>(atlas->texels.size());
  }
}
BENCHMARK(BM_PackForGpu)->Unit(benchmark::kMillisecond);

// Bytes per probe and irradiance error of each encoding over the track's probes, at 64 normals:
// the largest error relative to the probe's mean irradiance, and the mean.
void BM_EncodingIrradianceError(benchmark::State& state) {
  const ShEncoding enc = static_cast<ShEncoding>(state.range(0));
  std::vector<Vec3> normals;
  for (int k = 0; k < 64; ++k) {
    const float z = 1 - 2 * (static_cast<float>(k) + 0.5f) / 64, r = std::sqrt(1 - z * z),
                a = 2.39996323f * static_cast<float>(k);
    normals.push_back({r * std::cos(a), r * std::sin(a), z});
  }
  double worst = 0, sum = 0;
  std::size_t n = 0;
  for (auto _ : state) {
    worst = sum = 0;
    n = 0;
    std::vector<std::uint8_t> buf(sh_encoded_size(enc));
    for (const ProbeVolume& v : track().world.volumes) {
      for (const RadianceSh& p : v.probes) {
        encode_sh(p, enc, buf);
        const IrradianceSh a = convolve_cosine(p), b = convolve_cosine(decode_sh(enc, buf));
        const double mean =
            static_cast<double>(a.at(0, 0) + a.at(1, 0) + a.at(2, 0)) / 3.0 * 0.28209479;  // E averaged over normals
        for (const Vec3& nn : normals) {
          const Vec3 ea = eval_irradiance(a, nn), eb = eval_irradiance(b, nn);
          const double e = std::max({std::fabs(ea.x - eb.x), std::fabs(ea.y - eb.y), std::fabs(ea.z - eb.z)}) / mean;
          worst = std::max(worst, e);
          sum += e;
          ++n;
        }
      }
    }
  }
  state.counters["bytes_per_probe"] = static_cast<double>(sh_encoded_size(enc));
  state.counters["max_rel_error"] = worst;
  state.counters["mean_rel_error"] = sum / static_cast<double>(n);
  state.SetLabel(to_string(enc));
}
BENCHMARK(BM_EncodingIrradianceError)->Arg(0)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
