// AVX2/FMA kernels of the world lookup: the weighted sum of 8 probes (27 floats each), the inner
// loop of every sample (world_lookup_kernels.h).
#include <immintrin.h>

#include "world_lookup_kernels.h"

namespace probekit::detail {
namespace {

// The four 8-lane sums over the 8 corners: s[0..2] hold floats 0..23, s[3] floats 19..26
// (loaded from inside the probe: its lanes 0..4 repeat floats 19..23 of s[2], bit for bit, as
// they come from the same products in the same order; lanes 5..7 are floats 24..26). Two
// independent sets of sums (corners 0-3 and 4-7) halve the FMA dependency chains.
struct CornerSums {
  __m256 s[4];
};

inline CornerSums corner_sums(const float* base, const std::uint32_t* offsets, const float* w) {
  __m256 a0 = _mm256_setzero_ps(), a1 = _mm256_setzero_ps(), a2 = _mm256_setzero_ps(), a3 = _mm256_setzero_ps();
  __m256 b0 = _mm256_setzero_ps(), b1 = _mm256_setzero_ps(), b2 = _mm256_setzero_ps(), b3 = _mm256_setzero_ps();
#define PROBEKIT_CORNER(c, s0, s1, s2, s3)                          \
  {                                                                  \
    const float* p = base + offsets[c];                              \
    const __m256 wc = _mm256_broadcast_ss(w + (c));                  \
    s0 = _mm256_fmadd_ps(wc, _mm256_loadu_ps(p), s0);                \
    s1 = _mm256_fmadd_ps(wc, _mm256_loadu_ps(p + 8), s1);            \
    s2 = _mm256_fmadd_ps(wc, _mm256_loadu_ps(p + 16), s2);           \
    s3 = _mm256_fmadd_ps(wc, _mm256_loadu_ps(p + 19), s3);           \
  }
  PROBEKIT_CORNER(0, a0, a1, a2, a3)
  PROBEKIT_CORNER(4, b0, b1, b2, b3)
  PROBEKIT_CORNER(1, a0, a1, a2, a3)
  PROBEKIT_CORNER(5, b0, b1, b2, b3)
  PROBEKIT_CORNER(2, a0, a1, a2, a3)
  PROBEKIT_CORNER(6, b0, b1, b2, b3)
  PROBEKIT_CORNER(3, a0, a1, a2, a3)
  PROBEKIT_CORNER(7, b0, b1, b2, b3)
#undef PROBEKIT_CORNER
  return {{_mm256_add_ps(a0, b0), _mm256_add_ps(a1, b1), _mm256_add_ps(a2, b2), _mm256_add_ps(a3, b3)}};
}

}  // namespace

void accumulate_corners_avx2(float* acc, const float* base, const std::uint32_t* offsets, const float* w, bool init) {
  const CornerSums sums = corner_sums(base, offsets, w);
  // Floats 24..26 with a zero on top: lanes 5, 6, 7 of s[3], then 0.
  const __m128 hi = _mm256_extractf128_ps(sums.s[3], 1);                         // floats 23..26
  const __m128 tail = _mm_castsi128_ps(_mm_srli_si128(_mm_castps_si128(hi), 4));  // 24, 25, 26, 0
  if (init) {
    _mm256_store_ps(acc, sums.s[0]);
    _mm256_store_ps(acc + 8, sums.s[1]);
    _mm256_store_ps(acc + 16, sums.s[2]);
    _mm_store_ps(acc + 24, tail);
    _mm_store_ps(acc + 28, _mm_setzero_ps());
  } else {
    _mm256_store_ps(acc, _mm256_add_ps(_mm256_load_ps(acc), sums.s[0]));
    _mm256_store_ps(acc + 8, _mm256_add_ps(_mm256_load_ps(acc + 8), sums.s[1]));
    _mm256_store_ps(acc + 16, _mm256_add_ps(_mm256_load_ps(acc + 16), sums.s[2]));
    _mm_store_ps(acc + 24, _mm_add_ps(_mm_load_ps(acc + 24), tail));
  }
}

void sample_corners_avx2(float* out, const float* base, const std::uint32_t* offsets, const float* w, const float* g,
                         float g_scale) {
  CornerSums sums = corner_sums(base, offsets, w);
  if (g != nullptr) {
    // Product, then sum (no FMA: this file is built with -ffp-contract=off), as the portable
    // add_scaled does it.
    const __m256 s = _mm256_set1_ps(g_scale);
    sums.s[0] = _mm256_add_ps(sums.s[0], _mm256_mul_ps(s, _mm256_loadu_ps(g)));
    sums.s[1] = _mm256_add_ps(sums.s[1], _mm256_mul_ps(s, _mm256_loadu_ps(g + 8)));
    sums.s[2] = _mm256_add_ps(sums.s[2], _mm256_mul_ps(s, _mm256_loadu_ps(g + 16)));
    sums.s[3] = _mm256_add_ps(sums.s[3], _mm256_mul_ps(s, _mm256_loadu_ps(g + 19)));
  }
  // The last store overlaps the third by floats 19..23 with the same values, so exactly the 27
  // floats are written without a masked store.
  _mm256_storeu_ps(out, sums.s[0]);
  _mm256_storeu_ps(out + 8, sums.s[1]);
  _mm256_storeu_ps(out + 16, sums.s[2]);
  _mm256_storeu_ps(out + 19, sums.s[3]);
}

}  // namespace probekit::detail
