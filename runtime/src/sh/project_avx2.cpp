// AVX2/FMA/F16C kernels for SH projection: the per-row moments of runtime/src/sh/project.cpp, eight texels
// per iteration, float lanes folded into double at the end of each (at most 256-texel) run.
// Compiled with -mavx2 -mfma -mf16c; called only after cpu_features() says so. No inline
// function from a shared header is used here (see runtime/src/sh/kernels.h).
#include <cstring>

#include <immintrin.h>

#include "kernels.h"
#include "probekit/runtime/core/compiler.h"

namespace probekit::detail {
namespace {

// Zero where the value is NaN or +-Inf: that channel of that texel is skipped.
inline __m256 finite_or_zero(__m256 v) {
  const __m256 abs = _mm256_and_ps(v, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff)));
  const __m256 ok = _mm256_cmp_ps(abs, _mm256_castsi256_ps(_mm256_set1_epi32(0x7f800000)), _CMP_LT_OQ);
  return _mm256_and_ps(v, ok);
}

inline bool finite_scalar(float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, sizeof(bits));
  return (bits & 0x7f800000u) != 0x7f800000u;
}

// Three 8-float registers holding 8 consecutive RGB triples (AoS) -> R, G, B planes in texel
// order. p03 = texels 0 and 4 halves etc. as produced by the loaders below.
inline void transpose_aos8(__m256 m03, __m256 m14, __m256 m25, __m256& r, __m256& g, __m256& b) {
  const __m256 xy = _mm256_shuffle_ps(m14, m25, _MM_SHUFFLE(2, 1, 3, 2));
  const __m256 yz = _mm256_shuffle_ps(m03, m14, _MM_SHUFFLE(1, 0, 2, 1));
  r = _mm256_shuffle_ps(m03, xy, _MM_SHUFFLE(2, 0, 3, 0));
  g = _mm256_shuffle_ps(yz, xy, _MM_SHUFFLE(3, 1, 2, 0));
  b = _mm256_shuffle_ps(yz, m25, _MM_SHUFFLE(3, 0, 3, 1));
}

struct LoadF32 {
  using Elem = float;
  static void load8(const float* p, __m256& r, __m256& g, __m256& b) {
    __m256 m03 = _mm256_castps128_ps256(_mm_loadu_ps(p + 0));
    __m256 m14 = _mm256_castps128_ps256(_mm_loadu_ps(p + 4));
    __m256 m25 = _mm256_castps128_ps256(_mm_loadu_ps(p + 8));
    m03 = _mm256_insertf128_ps(m03, _mm_loadu_ps(p + 12), 1);
    m14 = _mm256_insertf128_ps(m14, _mm_loadu_ps(p + 16), 1);
    m25 = _mm256_insertf128_ps(m25, _mm_loadu_ps(p + 20), 1);
    transpose_aos8(m03, m14, m25, r, g, b);
  }
  static float scalar(const float* p) { return *p; }
};

struct LoadF16 {
  using Elem = std::uint16_t;
  static void load8(const std::uint16_t* p, __m256& r, __m256& g, __m256& b) {
    const __m256 a = _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
    const __m256 bb = _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 8)));
    const __m256 c = _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16)));
    const __m256 m03 = _mm256_permute2f128_ps(a, bb, 0x30);  // floats 0-3 | 12-15
    const __m256 m14 = _mm256_permute2f128_ps(a, c, 0x21);   // floats 4-7 | 16-19
    const __m256 m25 = _mm256_permute2f128_ps(bb, c, 0x30);  // floats 8-11 | 20-23
    transpose_aos8(m03, m14, m25, r, g, b);
  }
  static float scalar(const std::uint16_t* p) { return _cvtsh_ss(*p); }
};

// Six weights per texel.
struct CubeW {
  static void load8(const CubeRowWeights& w, std::size_t k, __m256 wt[6]) {
    const __m256 u = _mm256_loadu_ps(w.u + k);
    wt[0] = _mm256_loadu_ps(w.w0 + k);
    wt[1] = _mm256_loadu_ps(w.w1 + k);
    wt[2] = _mm256_mul_ps(wt[1], u);
    wt[3] = _mm256_loadu_ps(w.w2 + k);
    wt[4] = _mm256_mul_ps(wt[3], u);
    wt[5] = _mm256_mul_ps(wt[4], u);
  }
  static void scalar(const CubeRowWeights& w, std::size_t k, double wt[6]) {
    const double w1 = static_cast<double>(w.w1[k]), w2 = static_cast<double>(w.w2[k]), u = static_cast<double>(w.u[k]);
    wt[0] = static_cast<double>(w.w0[k]);
    wt[1] = w1;
    wt[2] = w1 * u;
    wt[3] = w2;
    wt[4] = w2 * u;
    wt[5] = w2 * u * u;
  }
};

struct LatLongW {
  static void load8(const LatLongRowWeights& w, std::size_t k, __m256 wt[6]) {
    wt[0] = _mm256_set1_ps(1.0f);
    wt[1] = _mm256_loadu_ps(w.c + k);
    wt[2] = _mm256_loadu_ps(w.s + k);
    wt[3] = _mm256_loadu_ps(w.cc + k);
    wt[4] = _mm256_loadu_ps(w.ss + k);
    wt[5] = _mm256_loadu_ps(w.sc + k);
  }
  static void scalar(const LatLongRowWeights& w, std::size_t k, double wt[6]) {
    wt[0] = 1.0;
    wt[1] = static_cast<double>(w.c[k]);
    wt[2] = static_cast<double>(w.s[k]);
    wt[3] = static_cast<double>(w.cc[k]);
    wt[4] = static_cast<double>(w.ss[k]);
    wt[5] = static_cast<double>(w.sc[k]);
  }
};

inline double hsum_double(__m256 v) {
  const __m256d s =
      _mm256_add_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(v)), _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1)));
  const __m128d t = _mm_add_pd(_mm256_castpd256_pd128(s), _mm256_extractf128_pd(s, 1));
  return _mm_cvtsd_f64(_mm_add_sd(t, _mm_unpackhi_pd(t, t)));
}

template <class Load, class W, class Weights>
void moments(const typename Load::Elem* rgb, std::size_t n, const Weights& w, double m[3][6]) {
  __m256 a[3][6];
  for (auto& ch : a) {
    for (auto& v : ch) v = _mm256_setzero_ps();
  }
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    __m256 l[3];
    Load::load8(rgb + 3 * k, l[0], l[1], l[2]);
    __m256 wt[6];
    W::load8(w, k, wt);
    PROBEKIT_UNROLL(3)
    for (int ch = 0; ch < 3; ++ch) {
      const __m256 v = finite_or_zero(l[ch]);
      PROBEKIT_UNROLL(6)
      for (int j = 0; j < 6; ++j) a[ch][j] = _mm256_fmadd_ps(wt[j], v, a[ch][j]);
    }
  }
  for (int ch = 0; ch < 3; ++ch) {
    for (int j = 0; j < 6; ++j) m[ch][j] += hsum_double(a[ch][j]);
  }
  for (; k < n; ++k) {
    double wt[6];
    W::scalar(w, k, wt);
    for (int ch = 0; ch < 3; ++ch) {
      const float v = Load::scalar(rgb + 3 * k + ch);
      if (!finite_scalar(v)) continue;
      for (int j = 0; j < 6; ++j) m[ch][j] += wt[j] * static_cast<double>(v);
    }
  }
}

}  // namespace

void cube_moments_f32_avx2(const float* rgb, std::size_t n, const CubeRowWeights& w, double m[3][6]) {
  moments<LoadF32, CubeW>(rgb, n, w, m);
}
void cube_moments_f16_avx2(const std::uint16_t* rgb, std::size_t n, const CubeRowWeights& w, double m[3][6]) {
  moments<LoadF16, CubeW>(rgb, n, w, m);
}
void latlong_moments_f32_avx2(const float* rgb, std::size_t n, const LatLongRowWeights& w, double m[3][6]) {
  moments<LoadF32, LatLongW>(rgb, n, w, m);
}
void latlong_moments_f16_avx2(const std::uint16_t* rgb, std::size_t n, const LatLongRowWeights& w, double m[3][6]) {
  moments<LoadF16, LatLongW>(rgb, n, w, m);
}

}  // namespace probekit::detail
