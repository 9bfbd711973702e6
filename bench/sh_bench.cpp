// Spherical-harmonics benchmarks: projection (cube float/half, lat-long), irradiance
// evaluation (batched and scalar), rotation. Results: docs/benchmarks.md, "## Spherical harmonics".
// Per-item figures are reported as the counter "ns_per_item" (texel, normal or rotation).
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/half.h"
#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/project.h"
#include "probekit/runtime/sh/rotate.h"
#include "probekit/runtime/sh/window.h"

namespace {

using namespace probekit;

std::vector<float> random_pixels(std::size_t count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 4.0f);
  std::vector<float> p(count);
  for (auto& v : p) v = u(rng);
  return p;
}

// items_per_second, and ns_per_item (kIsRate | kInvert gives seconds per item, printed in ns).
void report(benchmark::State& state, double items_per_iteration) {
  const double items = items_per_iteration * static_cast<double>(state.iterations());
  state.SetItemsProcessed(static_cast<std::int64_t>(items));
  state.counters["ns_per_item"] = benchmark::Counter(items, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The benchmark's "simd" argument: 1 lets the kernels use AVX2 where this CPU has it, 0 forces
// the portable loops.
KernelChoice simd_arg(const benchmark::State& state) {
  return state.range(0) == 0 ? KernelChoice::portable : KernelChoice::automatic;
}

void BM_ProjectCube128Float(benchmark::State& state) {
  const KernelChoice kernels = simd_arg(state);
  const int n = 128;
  const std::vector<float> px = random_pixels(static_cast<std::size_t>(6 * n * n * 3), 1);
  const CubeMapView cube = cube_from_vertical_strip(EnvImageView::rgb_f32(px.data(), n, 6 * n), CubeLayout::gl);
  for (auto _ : state) benchmark::DoNotOptimize(project_cubemap(cube, kernels));
  report(state, 6.0 * n * n);
}
BENCHMARK(BM_ProjectCube128Float)->Arg(1)->Arg(0)->ArgName("simd");

void BM_ProjectCube128Half(benchmark::State& state) {
  const KernelChoice kernels = simd_arg(state);
  const int n = 128;
  const std::vector<float> px = random_pixels(static_cast<std::size_t>(6 * n * n * 3), 2);
  std::vector<std::uint16_t> h(px.size());
  for (std::size_t k = 0; k < px.size(); ++k) h[k] = float_to_half(px[k]);
  const CubeMapView cube = cube_from_vertical_strip(EnvImageView::rgb_f16(h.data(), n, 6 * n), CubeLayout::gl);
  for (auto _ : state) benchmark::DoNotOptimize(project_cubemap(cube, kernels));
  report(state, 6.0 * n * n);
}
BENCHMARK(BM_ProjectCube128Half)->Arg(1)->Arg(0)->ArgName("simd");

void BM_ProjectLatLong1024Float(benchmark::State& state) {
  const KernelChoice kernels = simd_arg(state);
  const int w = 1024, h = 512;
  const std::vector<float> px = random_pixels(static_cast<std::size_t>(w * h * 3), 3);
  const EnvImageView view = EnvImageView::rgb_f32(px.data(), w, h);
  for (auto _ : state) benchmark::DoNotOptimize(project_latlong(view, kernels));
  report(state, static_cast<double>(w) * h);
}
BENCHMARK(BM_ProjectLatLong1024Float)->Arg(1)->Arg(0)->ArgName("simd");

std::vector<Vec3> random_normals(std::size_t count) {
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<Vec3> n(count);
  for (auto& v : n) v = normalize(Vec3{g(rng), g(rng), g(rng)});
  return n;
}

IrradianceSh some_irradiance() {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < 9; ++i) sh.at(c, i) = 0.1f * static_cast<float>(i + 1) + 0.3f * static_cast<float>(c);
  }
  return convolve_cosine(sh);
}

void BM_IrradianceBatch(benchmark::State& state) {
  const KernelChoice kernels = simd_arg(state);
  const std::size_t count = 4096;
  const std::vector<Vec3> normals = random_normals(count);
  std::vector<Vec3> out(count);
  const IrradianceSh sh = some_irradiance();
  for (auto _ : state) {
    eval_irradiance_batch(sh, normals, out, kernels);
    benchmark::ClobberMemory();
  }
  report(state, static_cast<double>(count));
}
BENCHMARK(BM_IrradianceBatch)->Arg(1)->Arg(0)->ArgName("simd");

void BM_IrradianceBatchSoa(benchmark::State& state) {
  const KernelChoice kernels = simd_arg(state);
  const std::size_t count = 4096;
  const std::vector<Vec3> normals = random_normals(count);
  std::vector<float> x(count), y(count), z(count), r(count), g(count), b(count);
  for (std::size_t k = 0; k < count; ++k) {
    x[k] = normals[k].x;
    y[k] = normals[k].y;
    z[k] = normals[k].z;
  }
  const IrradianceSh sh = some_irradiance();
  for (auto _ : state) {
    eval_irradiance_batch_soa(sh, x.data(), y.data(), z.data(), count, r.data(), g.data(), b.data(), kernels);
    benchmark::ClobberMemory();
  }
  report(state, static_cast<double>(count));
}
BENCHMARK(BM_IrradianceBatchSoa)->Arg(1)->Arg(0)->ArgName("simd");

void BM_IrradianceScalar(benchmark::State& state) {
  const std::size_t count = 4096;
  const std::vector<Vec3> normals = random_normals(count);
  const IrradianceSh sh = some_irradiance();
  for (auto _ : state) {
    for (const Vec3& n : normals) benchmark::DoNotOptimize(eval_irradiance(sh, n));
  }
  report(state, static_cast<double>(count));
}
BENCHMARK(BM_IrradianceScalar);

void BM_RotateRgb(benchmark::State& state) {
  const std::size_t count = 256;
  std::vector<Mat3> rotations(count);
  std::mt19937 rng(6);
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (auto& m : rotations) m = to_mat3(normalize(Quat{g(rng), g(rng), g(rng), g(rng)}));
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < 9; ++i) sh.at(c, i) = 0.1f * static_cast<float>(i + 1) + 0.3f * static_cast<float>(c);
  }
  for (auto _ : state) {
    for (const Mat3& m : rotations) benchmark::DoNotOptimize(rotate_sh(sh, m));
  }
  report(state, static_cast<double>(count));
}
BENCHMARK(BM_RotateRgb);

void BM_RotatePreparedRgb(benchmark::State& state) {
  const std::size_t count = 256;
  std::mt19937 rng(6);
  std::normal_distribution<float> g(0.0f, 1.0f);
  const ShRotation rot = ShRotation::from_matrix(to_mat3(normalize(Quat{g(rng), g(rng), g(rng), g(rng)})));
  std::vector<RadianceSh> probes(count);
  for (std::size_t k = 0; k < count; ++k) {
    for (int c = 0; c < 3; ++c) {
      for (int i = 0; i < 9; ++i) probes[k].at(c, i) = g(rng);
    }
  }
  for (auto _ : state) {
    for (const RadianceSh& p : probes) benchmark::DoNotOptimize(rot.apply(p));
  }
  report(state, static_cast<double>(count));
}
BENCHMARK(BM_RotatePreparedRgb);

void BM_DeringRgb(benchmark::State& state) {
  const std::size_t count = 64;
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<RadianceSh> probes(count);
  for (std::size_t k = 0; k < count; ++k) {
    for (int c = 0; c < 3; ++c) {
      probes[k].at(c, 0) = 3.0f;
      for (int i = 1; i < 9; ++i) probes[k].at(c, i) = g(rng);
    }
  }
  for (auto _ : state) {
    for (const RadianceSh& p : probes) benchmark::DoNotOptimize(dering_sh(p));
  }
  report(state, static_cast<double>(count));
}
BENCHMARK(BM_DeringRgb);

}  // namespace
