// HDR codec throughput: batched encode and decode of every format (the paths a renderer or the
// report tool uses), the scalar references for comparison, and half conversion per value.
// Figures go to docs/benchmarks.md ("## HDR codecs"). The *_portable cases run the same calls
// with KernelChoice::portable.
//
// Inputs: 16384 pixels (192 KiB of float RGB, L2-resident like a tile of a frame) of
// log-uniform luminance over 2^-10 .. 2^8 with random chroma, deterministic.
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "probekit/hdr/7e3.h"
#include "probekit/hdr/exposure.h"
#include "probekit/hdr/formats.h"
#include "probekit/hdr/luminance.h"
#include "probekit/hdr/r11g11b10f.h"
#include "probekit/hdr/rgb9e5.h"
#include "probekit/hdr/srgb.h"
#include "probekit/hdr/tonemap.h"
#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/half.h"

namespace {

using namespace probekit;

constexpr std::size_t kPixels = 16384;

const std::vector<float>& pixels() {
  static const std::vector<float> rgb = [] {
    std::vector<float> out;
    out.reserve(kPixels * 3);
    std::mt19937 rng(2024);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (std::size_t i = 0; i < kPixels; ++i) {
      const float y = std::exp2(-10.0f + 18.0f * unit(rng));
      out.push_back(y * (0.2f + 0.8f * unit(rng)));
      out.push_back(y * (0.2f + 0.8f * unit(rng)));
      out.push_back(y * (0.2f + 0.8f * unit(rng)));
    }
    return out;
  }();
  return rgb;
}

void encode_batch(benchmark::State& state, HdrFormat f, KernelChoice kernels) {
  const auto& rgb = pixels();
  std::vector<std::uint32_t> words(kPixels * words_per_pixel(f));
  for (auto _ : state) {
    hdr_encode(f, rgb, words, kernels);
    benchmark::DoNotOptimize(words.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kPixels));
}

void decode_batch(benchmark::State& state, HdrFormat f, KernelChoice kernels) {
  const auto& rgb = pixels();
  std::vector<std::uint32_t> words(kPixels * words_per_pixel(f));
  hdr_encode(f, rgb, words);
  std::vector<float> out(rgb.size());
  for (auto _ : state) {
    hdr_decode(f, words, out, kernels);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kPixels));
}

const bool kRegistered = [] {
  for (const HdrFormatInfo& info : hdr_format_table()) {
    const std::string name(info.name);
    for (const KernelChoice kernels : {KernelChoice::automatic, KernelChoice::portable}) {
      const std::string suffix = kernels == KernelChoice::portable ? "_portable/" : "/";
      benchmark::RegisterBenchmark(("encode_batch" + suffix + name).c_str(), encode_batch, info.format, kernels);
      benchmark::RegisterBenchmark(("decode_batch" + suffix + name).c_str(), decode_batch, info.format, kernels);
    }
  }
  return true;
}();

// Scalar references, one pixel per call: what the batched paths are compared with.
template <class Encode>
void encode_scalar(benchmark::State& state, Encode encode) {
  const auto& rgb = pixels();
  std::vector<std::uint32_t> words(kPixels);
  for (auto _ : state) {
    for (std::size_t i = 0; i < kPixels; ++i) words[i] = encode(Vec3{rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]});
    benchmark::DoNotOptimize(words.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kPixels));
}

void BM_EncodeScalarR11G11B10F(benchmark::State& state) {
  encode_scalar(state, [](const Vec3& c) { return encode_r11g11b10f(c); });
}
void BM_EncodeScalarRgb9e5(benchmark::State& state) {
  encode_scalar(state, [](const Vec3& c) { return encode_rgb9e5(c); });
}
void BM_EncodeScalar7e3(benchmark::State& state) {
  encode_scalar(state, [](const Vec3& c) { return encode_7e3(c); });
}
void BM_EncodeScalarSrgb8(benchmark::State& state) {
  encode_scalar(state, [](const Vec3& c) { return encode_srgb8(c); });
}
BENCHMARK(BM_EncodeScalarR11G11B10F);
BENCHMARK(BM_EncodeScalarRgb9e5);
BENCHMARK(BM_EncodeScalar7e3);
BENCHMARK(BM_EncodeScalarSrgb8);

// binary16, per value (DirectXMath's figures are per value for half).
void BM_HalfEncodeBatch(benchmark::State& state) {
  const auto& in = pixels();
  std::vector<std::uint16_t> out(in.size());
  for (auto _ : state) {
    float_to_half_batch(in, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in.size()));
}
void BM_HalfDecodeBatch(benchmark::State& state) {
  const auto& in = pixels();
  std::vector<std::uint16_t> h(in.size());
  float_to_half_batch(in, h);
  std::vector<float> out(in.size());
  for (auto _ : state) {
    half_to_float_batch(h, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in.size()));
}
void BM_HalfEncodeScalar(benchmark::State& state) {
  const auto& in = pixels();
  std::vector<std::uint16_t> out(in.size());
  for (auto _ : state) {
    for (std::size_t i = 0; i < in.size(); ++i) out[i] = float_to_half(in[i]);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in.size()));
}
BENCHMARK(BM_HalfEncodeBatch);
BENCHMARK(BM_HalfDecodeBatch);
BENCHMARK(BM_HalfEncodeScalar);

// The display pipeline per pixel: exposure, tone mapping, sRGB8 (what the report runs).
void BM_TonemapToSrgb8(benchmark::State& state) {
  const auto& rgb = pixels();
  std::vector<std::uint32_t> out(kPixels);
  TonemapSettings settings;
  settings.op = static_cast<ToneOperator>(state.range(0));
  for (auto _ : state) {
    tonemap_to_srgb8(rgb, 0.5f, settings, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::string(to_string(settings.op)));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kPixels));
}
BENCHMARK(BM_TonemapToSrgb8)->DenseRange(0, kToneOperatorCount - 1);

void BM_LogAverageLuminance(benchmark::State& state) {
  const auto& rgb = pixels();
  for (auto _ : state) benchmark::DoNotOptimize(log_average_luminance(rgb));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kPixels));
}
BENCHMARK(BM_LogAverageLuminance);

}  // namespace
