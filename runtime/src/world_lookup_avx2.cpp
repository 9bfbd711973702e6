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

[[gnu::always_inline]] inline CornerSums corner_sums(const float* base, const std::uint32_t* offsets, const float* w) {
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

// world_lookup.cpp's locate(), operation for operation: false when p is not strictly inside the
// box (also for NaN) or the fade is 0; else u (lanes x, y, z, 0) and the fade.
inline bool locate_box(const LookupVolume& v, __m128 px, __m128 py, __m128 pz, __m128& u_out, float& fade_out) {
  const __m128 u = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_load_ps(v.col[0]), px), _mm_mul_ps(_mm_load_ps(v.col[1]), py)),
                              _mm_add_ps(_mm_mul_ps(_mm_load_ps(v.col[2]), pz), _mm_load_ps(v.col[3])));
  const __m128 one = _mm_set1_ps(1.0f);
  const __m128 a = _mm_andnot_ps(_mm_set1_ps(-0.0f), u);
  if (_mm_movemask_ps(_mm_cmplt_ps(a, one)) != 0xf) return false;
  const __m128 t = _mm_min_ps(_mm_max_ps(_mm_mul_ps(_mm_sub_ps(one, a), _mm_load_ps(v.fade_scale)), _mm_setzero_ps()), one);
  const __m128 s = _mm_mul_ps(_mm_mul_ps(t, t), _mm_sub_ps(_mm_set1_ps(3.0f), _mm_add_ps(t, t)));
  const __m128 s2 = _mm_mul_ps(s, _mm_shuffle_ps(s, s, _MM_SHUFFLE(2, 3, 0, 1)));
  const float f = _mm_cvtss_f32(_mm_mul_ss(s2, _mm_movehl_ps(s2, s2)));
  u_out = u;
  fade_out = f;
  return f > 0.0f;
}

[[gnu::always_inline]] inline void corners_to(float* out, const float* base, const std::uint32_t* offsets, const float* w,
                                              const float* g, float g_scale) {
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

// world_lookup.cpp's interpolate() for a located point: the corner weights (invalid corners 0),
// the cell's first probe, the volume's weight w and k = w / V. False where w is 0 (all 8
// invalid, or underflow).
inline bool interpolate_box(const LookupVolume& v, __m128 u, float f, float inv_validity_fade,
                            const std::uint8_t* cell_valid, float* corner, const float*& base_out, float& weight_out,
                            float& k_out) {
  const __m128 one = _mm_set1_ps(1.0f);
  const __m128 g = _mm_min_ps(_mm_max_ps(_mm_mul_ps(_mm_add_ps(u, one), _mm_load_ps(v.grid_scale)), _mm_setzero_ps()),
                              _mm_load_ps(v.grid_top));
  const __m128 cell = _mm_min_ps(_mm_cvtepi32_ps(_mm_cvttps_epi32(g)), _mm_load_ps(v.max_cell));
  const __m128 fr = _mm_sub_ps(g, cell);
  const __m128i ci = _mm_cvttps_epi32(cell);
  const auto cx = static_cast<std::uint32_t>(_mm_cvtsi128_si32(ci));
  const auto cy = static_cast<std::uint32_t>(_mm_extract_epi32(ci, 1));
  const auto cz = static_cast<std::uint32_t>(_mm_extract_epi32(ci, 2));
  const __m128 q = _mm_unpacklo_ps(_mm_sub_ps(one, fr), fr);
  const __m128 r = _mm_unpackhi_ps(_mm_sub_ps(one, fr), fr);
  const __m128 wxy = _mm_mul_ps(_mm_movelh_ps(q, q), _mm_shuffle_ps(q, q, _MM_SHUFFLE(3, 3, 2, 2)));
  _mm_store_ps(corner, _mm_mul_ps(wxy, _mm_shuffle_ps(r, r, _MM_SHUFFLE(0, 0, 0, 0))));
  _mm_store_ps(corner + 4, _mm_mul_ps(wxy, _mm_shuffle_ps(r, r, _MM_SHUFFLE(1, 1, 1, 1))));
  const std::size_t base = cx + std::size_t{cy} * v.step[1] + std::size_t{cz} * v.step[2];
  base_out = v.probes + base * 27;
  // All 8 valid: V = 1, w = k = f. Otherwise invalid corners weigh 0 and the rest are
  // renormalised.
  const unsigned mask = v.all_valid ? 0xffu : cell_valid[v.cell_valid_offset + base];
  if (mask == 0xffu) {
    weight_out = f;
    k_out = f;
    return true;
  }
  float sum = 0.0f;
  for (int c = 0; c < 8; ++c) {
    corner[c] = (mask >> c) & 1u ? corner[c] : 0.0f;
    sum += corner[c];
  }
  if (!(sum > 0.0f)) return false;
  const float vs = sum * inv_validity_fade;
  const float weight = f * (vs < 1.0f ? vs : 1.0f);
  weight_out = weight;
  k_out = weight / sum;
  return weight > 0.0f;
}

}  // namespace

bool find_layer_avx2(const LookupVolume* volumes, const std::uint32_t* candidates, std::size_t count, float x, float y,
                     float z, bool need_map, float inv_validity_fade, const std::uint8_t* cell_valid, const float* global,
                     LayerHit* hit) {
  const __m128 px = _mm_set1_ps(x), py = _mm_set1_ps(y), pz = _mm_set1_ps(z);
  std::size_t i = 0;
  __m128 u = _mm_setzero_ps();
  float f = 0.0f;
  for (; i < count; ++i) {
    if (locate_box(volumes[candidates[i]], px, py, pz, u, f)) break;
  }
  if (i == count) return false;
  const std::int32_t priority = volumes[candidates[i]].priority;
  // The layer: every candidate of this priority containing p (run(): its light weights summed
  // in lookup order, and the fades of those with a map for the environment).
  alignas(16) float corner[kMaxLayerHit][8];
  float k[kMaxLayerHit];
  float layer_sum = 0.0f;
  float env_sum = 0.0f;
  std::uint32_t n = 0;
  for (;;) {
    if (n == kMaxLayerHit) return false;
    const LookupVolume& v = volumes[candidates[i]];
    float weight = 0.0f;
    if (!interpolate_box(v, u, f, inv_validity_fade, cell_valid, corner[n], hit->base[n], weight, k[n])) return false;
    hit->offsets[n] = v.corner_offset;
    hit->volume[n] = candidates[i];
    hit->fade[n] = f;
    layer_sum += weight;
    if (v.environment_map >= 0) env_sum += f;
    ++n;
    // The next candidate of this priority that contains p, if any.
    for (++i; i < count && volumes[candidates[i]].priority == priority; ++i) {
      if (locate_box(volumes[candidates[i]], px, py, pz, u, f)) break;
    }
    if (i == count || volumes[candidates[i]].priority != priority) break;
  }
  // run()'s flush of the layer with transmit 1: cover = min(1, S), scale = 1 for one volume,
  // else cover / S; what lies beneath gets 1 - cover. Where the layer covers fully (for the
  // environment: its mapped fades too) nothing beneath matters; otherwise anything beneath that
  // contains p needs the general rule.
  const float cover = layer_sum < 1.0f ? layer_sum : 1.0f;
  // (Tested only where candidates remain: a branch on the fade itself would be unpredictable.)
  if (i < count && !(cover == 1.0f && (!need_map || env_sum >= 1.0f))) {
    for (; i < count; ++i) {
      __m128 uo;
      float fo;
      if (locate_box(volumes[candidates[i]], px, py, pz, uo, fo)) return false;
    }
  }
  const float scale = n == 1 ? 1.0f : 1.0f * cover / layer_sum;
  for (std::uint32_t h = 0; h < n; ++h) {
    // accumulate(): weights corner * (scale k).
    const __m128 sk = _mm_set1_ps(scale * k[h]);
    _mm_store_ps(hit->w[h], _mm_mul_ps(_mm_load_ps(corner[h]), sk));
    _mm_store_ps(hit->w[h] + 4, _mm_mul_ps(_mm_load_ps(corner[h] + 4), sk));
  }
  const float global_scale = 1.0f * (1.0f - cover);
  hit->count = n;
  hit->global = global;
  hit->global_scale = global_scale;
  return true;
}

void finish_layer_avx2(const LayerHit& hit, float* out) {
  if (hit.count == 1) {
    corners_to(out, hit.base[0], hit.offsets[0], hit.w[0], hit.global, hit.global_scale);
    return;
  }
  // accumulate() volume by volume: the first sum, then each next added to it, then the global
  // probe's product added last.
  CornerSums acc = corner_sums(hit.base[0], hit.offsets[0], hit.w[0]);
  for (std::uint32_t h = 1; h < hit.count; ++h) {
    const CornerSums next = corner_sums(hit.base[h], hit.offsets[h], hit.w[h]);
    for (int j = 0; j < 4; ++j) acc.s[j] = _mm256_add_ps(acc.s[j], next.s[j]);
  }
  {
    const __m256 s = _mm256_set1_ps(hit.global_scale);
    acc.s[0] = _mm256_add_ps(acc.s[0], _mm256_mul_ps(s, _mm256_loadu_ps(hit.global)));
    acc.s[1] = _mm256_add_ps(acc.s[1], _mm256_mul_ps(s, _mm256_loadu_ps(hit.global + 8)));
    acc.s[2] = _mm256_add_ps(acc.s[2], _mm256_mul_ps(s, _mm256_loadu_ps(hit.global + 16)));
    acc.s[3] = _mm256_add_ps(acc.s[3], _mm256_mul_ps(s, _mm256_loadu_ps(hit.global + 19)));
  }
  _mm256_storeu_ps(out, acc.s[0]);
  _mm256_storeu_ps(out + 8, acc.s[1]);
  _mm256_storeu_ps(out + 16, acc.s[2]);
  _mm256_storeu_ps(out + 19, acc.s[3]);
}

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
  corners_to(out, base, offsets, w, g, g_scale);
}

}  // namespace probekit::detail
