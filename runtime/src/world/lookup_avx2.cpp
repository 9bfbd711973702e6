// AVX2/FMA kernels of the world lookup: the weighted sum of 8 probes (27 floats each), the inner
// loop of every sample (runtime/src/world/lookup_kernels.h).
#include <bit>
#include <cstring>

#include <immintrin.h>

#include "lookup_kernels.h"
#include "probekit/runtime/core/compiler.h"

namespace probekit::detail {
namespace {

// The four 8-lane sums over the 8 corners: s[0..2] hold floats 0..23, s[3] floats 19..26
// (loaded from inside the probe: its lanes 0..4 repeat floats 19..23 of s[2], bit for bit, as
// they come from the same products in the same order; lanes 5..7 are floats 24..26). Two
// independent sets of sums (corners 0-3 and 4-7) halve the FMA dependency chains.
struct CornerSums {
  __m256 s[4];
};

// w: corner c's weight at w[c * stride] (stride 1: 8 contiguous weights; 8: one column of a
// corner-major 8 x 8 table).
template <int kStride = 1>
PROBEKIT_FORCEINLINE CornerSums corner_sums(const float* base, const std::uint32_t* offsets, const float* w) {
  __m256 a0 = _mm256_setzero_ps(), a1 = _mm256_setzero_ps(), a2 = _mm256_setzero_ps(), a3 = _mm256_setzero_ps();
  __m256 b0 = _mm256_setzero_ps(), b1 = _mm256_setzero_ps(), b2 = _mm256_setzero_ps(), b3 = _mm256_setzero_ps();
#define PROBEKIT_CORNER(c, s0, s1, s2, s3)                  \
  {                                                         \
    const float* p = base + offsets[c];                     \
    const __m256 wc = _mm256_broadcast_ss(w + (c)*kStride); \
    s0 = _mm256_fmadd_ps(wc, _mm256_loadu_ps(p), s0);       \
    s1 = _mm256_fmadd_ps(wc, _mm256_loadu_ps(p + 8), s1);   \
    s2 = _mm256_fmadd_ps(wc, _mm256_loadu_ps(p + 16), s2);  \
    s3 = _mm256_fmadd_ps(wc, _mm256_loadu_ps(p + 19), s3);  \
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

// runtime/src/world/lookup.cpp's locate(), operation for operation: false when p is not strictly inside the
// box (also for NaN) or the fade is 0; else u (lanes x, y, z, 0) and the fade.
inline bool locate_box(const LookupVolume& v, __m128 px, __m128 py, __m128 pz, __m128& u_out, float& fade_out) {
  const __m128 u = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_load_ps(v.col[0]), px), _mm_mul_ps(_mm_load_ps(v.col[1]), py)),
                              _mm_add_ps(_mm_mul_ps(_mm_load_ps(v.col[2]), pz), _mm_load_ps(v.col[3])));
  const __m128 one = _mm_set1_ps(1.0f);
  const __m128 a = _mm_andnot_ps(_mm_set1_ps(-0.0f), u);
  if (_mm_movemask_ps(_mm_cmplt_ps(a, one)) != 0xf) return false;
  const __m128 t =
      _mm_min_ps(_mm_max_ps(_mm_mul_ps(_mm_sub_ps(one, a), _mm_load_ps(v.fade_scale)), _mm_setzero_ps()), one);
  const __m128 s = _mm_mul_ps(_mm_mul_ps(t, t), _mm_sub_ps(_mm_set1_ps(3.0f), _mm_add_ps(t, t)));
  const __m128 s2 = _mm_mul_ps(s, _mm_shuffle_ps(s, s, _MM_SHUFFLE(2, 3, 0, 1)));
  const float f = _mm_cvtss_f32(_mm_mul_ss(s2, _mm_movehl_ps(s2, s2)));
  u_out = u;
  fade_out = f;
  return f > 0.0f;
}

// sums + g_scale g (product, then sum: no FMA, this file is built with -ffp-contract=off, as the
// portable add_scaled does it) to out's 27 floats (any alignment); without g, the sums alone.
PROBEKIT_FORCEINLINE void store_sums(float* out, CornerSums sums, const float* g, float g_scale) {
  if (g != nullptr) {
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

template <int kStride = 1>
PROBEKIT_FORCEINLINE void corners_to(float* out, const float* base, const std::uint32_t* offsets, const float* w,
                                     const float* g, float g_scale) {
  store_sums(out, corner_sums<kStride>(base, offsets, w), g, g_scale);
}

// lookup.cpp's hide_occluded_corners for one point (frac: its fractional cell position, u: its
// unit coordinates, 4 floats each): each corner's weight times its visibility of the point and
// k = weight / their sum, the same operations in the same order; nothing changes where no
// corner sees the point.
void hide_corners(const LookupVolume& v, std::size_t base, const float* frac, const float* u, float weight,
                  float* corner, float& k) {
  alignas(32) float dx[8], dy[8], dz[8], visible[8];
  alignas(32) std::uint32_t words[8];
  for (int c = 0; c < 8; ++c) {
    dx[c] = (frac[0] - static_cast<float>(c & 1)) * v.spacing[0] + u[0] * v.single_h[0];
    dy[c] = (frac[1] - static_cast<float>((c >> 1) & 1)) * v.spacing[1] + u[1] * v.single_h[1];
    dz[c] = (frac[2] - static_cast<float>((c >> 2) & 1)) * v.spacing[2] + u[2] * v.single_h[2];
    int octant = 0;
    for (int a = 0; a < 3; ++a) {
      const bool positive = v.single_h[a] > 0.0f ? u[a] >= 0.0f : ((c >> a) & 1) == 0;
      octant |= positive ? 1 << a : 0;
    }
    const std::size_t probe = base + v.corner_offset[c] / 27u;
    std::memcpy(&words[c], v.visibility + (probe * 8 + static_cast<std::size_t>(octant)) * 4, 4);
  }
  corner_visibility_avx2(words, dx, dy, dz, v.cell_diagonal, visible);
  float hidden[8];
  float sum = 0.0f;
  for (int c = 0; c < 8; ++c) {
    hidden[c] = corner[c] * visible[c];
    sum += hidden[c];
  }
  if (!(sum > 0.0f)) return;
  std::memcpy(corner, hidden, sizeof(hidden));
  k = weight / sum;
}

// runtime/src/world/lookup.cpp's interpolate() for a located point: the corner weights (invalid corners 0),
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
  } else {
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
    if (!(weight > 0.0f)) return false;
  }
  if (v.has_visibility && v.cell_occluded[base] != 0) {
    alignas(16) float frac[4], unit[4];
    _mm_store_ps(frac, fr);
    _mm_store_ps(unit, u);
    hide_corners(v, base, frac, unit, weight_out, corner, k_out);
  }
  return true;
}

}  // namespace

bool find_layer_avx2(const LookupVolume* volumes, const std::uint32_t* candidates, std::size_t count, float x, float y,
                     float z, bool need_map, float inv_validity_fade, const std::uint8_t* cell_valid,
                     const float* global, LayerHit* hit) {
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
    PROBEKIT_UNROLL(8)
    for (int j = 0; j < 4; ++j) acc.s[j] = _mm256_add_ps(acc.s[j], next.s[j]);
  }
  store_sums(out, acc, hit.global, hit.global_scale);
}

void accumulate_corners_avx2(float* acc, const float* base, const std::uint32_t* offsets, const float* w, bool init) {
  const CornerSums sums = corner_sums(base, offsets, w);
  // Floats 24..26 with a zero on top: lanes 5, 6, 7 of s[3], then 0.
  const __m128 hi = _mm256_extractf128_ps(sums.s[3], 1);                          // floats 23..26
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

namespace {

// Rows r[0..7] (lane j of row c: corner c of point j) to columns: r[j] then holds point j's 8
// corner weights. Only moves bits.
inline void transpose8(__m256 r[8]) {
  const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
  const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
  const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
  const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
  const __m256 s0 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0)),
               s1 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
  const __m256 s2 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0)),
               s3 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
  const __m256 s4 = _mm256_shuffle_ps(t4, t6, _MM_SHUFFLE(1, 0, 1, 0)),
               s5 = _mm256_shuffle_ps(t4, t6, _MM_SHUFFLE(3, 2, 3, 2));
  const __m256 s6 = _mm256_shuffle_ps(t5, t7, _MM_SHUFFLE(1, 0, 1, 0)),
               s7 = _mm256_shuffle_ps(t5, t7, _MM_SHUFFLE(3, 2, 3, 2));
  r[0] = _mm256_permute2f128_ps(s0, s4, 0x20);
  r[1] = _mm256_permute2f128_ps(s1, s5, 0x20);
  r[2] = _mm256_permute2f128_ps(s2, s6, 0x20);
  r[3] = _mm256_permute2f128_ps(s3, s7, 0x20);
  r[4] = _mm256_permute2f128_ps(s0, s4, 0x31);
  r[5] = _mm256_permute2f128_ps(s1, s5, 0x31);
  r[6] = _mm256_permute2f128_ps(s2, s6, 0x31);
  r[7] = _mm256_permute2f128_ps(s3, s7, 0x31);
}

// locate_box() for 8 points at once (lane j: point j), per axis a (its lane a, here a register
// of 8 points): the unit coordinates u, the fade f, and the lanes strictly inside the box with
// a fade above 0. The pad lane locate_box also computes is 0 for a finite point, giving a fade
// factor of exactly 1; for a point with an infinite or NaN coordinate every axis is infinite or
// NaN as well, so the inside test already fails without it.
PROBEKIT_FORCEINLINE unsigned locate8(const LookupVolume& v, __m256 px, __m256 py, __m256 pz, __m256* u, __m256& f) {
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  const __m256 sign = _mm256_set1_ps(-0.0f), three = _mm256_set1_ps(3.0f);
  __m256 s[3];
  __m256 inside = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
  PROBEKIT_UNROLL(8)
  for (int a = 0; a < 3; ++a) {
    u[a] = _mm256_add_ps(
        _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(v.col[0][a]), px), _mm256_mul_ps(_mm256_set1_ps(v.col[1][a]), py)),
        _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(v.col[2][a]), pz), _mm256_set1_ps(v.col[3][a])));
    const __m256 abs_u = _mm256_andnot_ps(sign, u[a]);
    inside = _mm256_and_ps(inside, _mm256_cmp_ps(abs_u, one, _CMP_LT_OQ));
    const __m256 t = _mm256_min_ps(
        _mm256_max_ps(_mm256_mul_ps(_mm256_sub_ps(one, abs_u), _mm256_set1_ps(v.fade_scale[a])), zero), one);
    s[a] = _mm256_mul_ps(_mm256_mul_ps(t, t), _mm256_sub_ps(three, _mm256_add_ps(t, t)));
  }
  // locate_box's (s0 s1) (s2 s3) with s3 = 1: s2 s3 is s2 exactly.
  f = _mm256_mul_ps(_mm256_mul_ps(s[0], s[1]), s[2]);
  return static_cast<unsigned>(_mm256_movemask_ps(_mm256_and_ps(inside, _mm256_cmp_ps(f, zero, _CMP_GT_OQ))));
}

}  // namespace

namespace {

// 8 consecutive Vec3s (24 floats at p) to x, y, z by lane: three loads of two 128-bit halves
// and five shuffles (no gathers, which are slow on the AMD cores measured).
PROBEKIT_FORCEINLINE void load_points8(const float* p, __m256& x, __m256& y, __m256& z) {
  const __m256 m03 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p)), _mm_loadu_ps(p + 12), 1);
  const __m256 m14 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 4)), _mm_loadu_ps(p + 16), 1);
  const __m256 m25 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 8)), _mm_loadu_ps(p + 20), 1);
  const __m256 xy = _mm256_shuffle_ps(m14, m25, _MM_SHUFFLE(2, 1, 3, 2));  // x2 y2 x3 y3 (x6 y6 x7 y7)
  const __m256 yz = _mm256_shuffle_ps(m03, m14, _MM_SHUFFLE(1, 0, 2, 1));  // y0 z0 y1 z1 (y4 z4 y5 z5)
  x = _mm256_shuffle_ps(m03, xy, _MM_SHUFFLE(2, 0, 3, 0));
  y = _mm256_shuffle_ps(yz, xy, _MM_SHUFFLE(3, 1, 2, 0));
  z = _mm256_shuffle_ps(yz, m25, _MM_SHUFFLE(3, 0, 3, 1));
}

// The points idx[0, m) (m <= 8; Vec3s at positions + 3 idx[j]) by lane, their indices stored to
// at[0..7]; lanes past m repeat the last point. Consecutive indices (a chunk in the caller's
// order) load 24 floats at once; others go one by one (gathers were slower on the AMD cores
// measured). A full group's indices are loaded from idx directly: 8 scalar stores read back as
// one vector cannot be forwarded from the store buffer and stall what follows.
PROBEKIT_FORCEINLINE void load_points_at(const float* positions, const std::uint16_t* idx, std::size_t m,
                                         std::uint16_t* at, __m256& px, __m256& py, __m256& pz) {
  __m128i a;
  if (m == 8) {
    a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(idx));
  } else {
    alignas(16) std::uint16_t tail[8];
    for (std::size_t j = 0; j < 8; ++j) tail[j] = idx[j < m ? j : m - 1];
    a = _mm_load_si128(reinterpret_cast<const __m128i*>(tail));
  }
  _mm_storeu_si128(reinterpret_cast<__m128i*>(at), a);
  const __m128i run = _mm_add_epi16(_mm_set1_epi16(static_cast<short>(at[0])), _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7));
  if (_mm_movemask_epi8(_mm_cmpeq_epi16(a, run)) == 0xffff) {
    load_points8(positions + 3 * std::size_t{at[0]}, px, py, pz);
  } else {
    const float* q[8];
    for (int j = 0; j < 8; ++j) q[j] = positions + 3 * std::size_t{at[j]};
    px = _mm256_setr_ps(q[0][0], q[1][0], q[2][0], q[3][0], q[4][0], q[5][0], q[6][0], q[7][0]);
    py = _mm256_setr_ps(q[0][1], q[1][1], q[2][1], q[3][1], q[4][1], q[5][1], q[6][1], q[7][1]);
    pz = _mm256_setr_ps(q[0][2], q[1][2], q[2][2], q[3][2], q[4][2], q[5][2], q[6][2], q[7][2]);
  }
}

}  // namespace

namespace {

// Lane j set (all ones) where bit j of `bits` is: a movemask undone.
PROBEKIT_FORCEINLINE __m256i lane_mask(unsigned bits) {
  const __m256i bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  return _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(static_cast<int>(bits)), bit), bit);
}

// The 8 lanes' low bytes (each lane 0..255) to out[0, m): two packs, no per-lane loop.
PROBEKIT_FORCEINLINE void store_lane_bytes(__m256i v, std::uint8_t* out, std::size_t m) {
  const __m128i w16 = _mm_packus_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  const __m128i b8 = _mm_packus_epi16(w16, w16);
  if (m == 8) {
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out), b8);
  } else {
    alignas(16) std::uint8_t tmp[16];
    _mm_store_si128(reinterpret_cast<__m128i*>(tmp), b8);
    for (std::size_t j = 0; j < m; ++j) out[j] = tmp[j];
  }
}

}  // namespace

namespace {

// interpolate_box() for 8 lanes (lane j: point j) of a volume: the corner weights (invalid
// corners 0), each lane's cell's first probe, the volume's weight w and k = w / V, its fade;
// ok: the lanes for which interpolate_box returns true, located: the lanes inside the box (the
// others read no memory).
struct Interp8 {
  __m256 corner[8];
  __m256 weight, k, fade;
  std::uint32_t* base_at;  // 8 entries, 32-byte aligned: the caller's
  unsigned ok;
  unsigned located;
};

// interpolate8's lanes whose cell holds an occluder plane: hide_corners lane by lane, with the
// lane's own fraction, unit coordinates, weight and corners.
void hide_occluded_lanes(const LookupVolume& v, const __m256* u, const __m256* frac, Interp8& r) {
  unsigned occluded = 0;
  for (int j = 0; j < 8; ++j) {
    if ((r.ok >> j) & 1u && v.cell_occluded[r.base_at[j]] != 0) occluded |= 1u << j;
  }
  if (occluded == 0) return;
  alignas(32) float uu[3][8], ff[3][8], corner[8][8], k[8], weight[8];
  for (int a = 0; a < 3; ++a) {
    _mm256_store_ps(uu[a], u[a]);
    _mm256_store_ps(ff[a], frac[a]);
  }
  for (int c = 0; c < 8; ++c) _mm256_store_ps(corner[c], r.corner[c]);
  _mm256_store_ps(k, r.k);
  _mm256_store_ps(weight, r.weight);
  for (int j = 0; j < 8; ++j) {
    if (((occluded >> j) & 1u) == 0) continue;
    const float lane_frac[4] = {ff[0][j], ff[1][j], ff[2][j], 0.0f};
    const float lane_u[4] = {uu[0][j], uu[1][j], uu[2][j], 0.0f};
    float lane_corner[8];
    for (int c = 0; c < 8; ++c) lane_corner[c] = corner[c][j];
    hide_corners(v, r.base_at[j], lane_frac, lane_u, weight[j], lane_corner, k[j]);
    for (int c = 0; c < 8; ++c) corner[c][j] = lane_corner[c];
  }
  for (int c = 0; c < 8; ++c) r.corner[c] = _mm256_load_ps(corner[c]);
  r.k = _mm256_load_ps(k);
}

PROBEKIT_FORCEINLINE void interpolate8(const LookupVolume& v, __m256 px, __m256 py, __m256 pz, float inv_validity_fade,
                                       const std::uint8_t* cell_valid, Interp8& r) {
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps();
  __m256 u[3];
  __m256 f;
  const unsigned located = locate8(v, px, py, pz, u, f);
  r.located = located;
  r.ok = 0;
  r.fade = f;
  if (located == 0) {
    // Nothing inside: zero weights, which the caller ignores (no lane is ok).
    r.weight = r.k = zero;
    for (__m256& c : r.corner) c = zero;
    return;
  }

  // Grid coordinate, cell, fraction; corner c's weight is (X_{c&1} Y_{c>>1&1}) Z_{c>>2&1} with
  // X_0 = 1 - fx, X_1 = fx and so on. (The clamps keep every lane's cell inside the grid.)
  __m256 lo[3], hi[3];
  __m256i ci[3];
  PROBEKIT_UNROLL(8)
  for (int a = 0; a < 3; ++a) {
    const __m256 g =
        _mm256_min_ps(_mm256_max_ps(_mm256_mul_ps(_mm256_add_ps(u[a], one), _mm256_set1_ps(v.grid_scale[a])), zero),
                      _mm256_set1_ps(v.grid_top[a]));
    const __m256 cell = _mm256_min_ps(_mm256_cvtepi32_ps(_mm256_cvttps_epi32(g)), _mm256_set1_ps(v.max_cell[a]));
    hi[a] = _mm256_sub_ps(g, cell);
    lo[a] = _mm256_sub_ps(one, hi[a]);
    ci[a] = _mm256_cvttps_epi32(cell);
  }
  __m256* corner = r.corner;
  {
    const __m256 xy0 = _mm256_mul_ps(lo[0], lo[1]), xy1 = _mm256_mul_ps(hi[0], lo[1]);
    const __m256 xy2 = _mm256_mul_ps(lo[0], hi[1]), xy3 = _mm256_mul_ps(hi[0], hi[1]);
    corner[0] = _mm256_mul_ps(xy0, lo[2]);
    corner[1] = _mm256_mul_ps(xy1, lo[2]);
    corner[2] = _mm256_mul_ps(xy2, lo[2]);
    corner[3] = _mm256_mul_ps(xy3, lo[2]);
    corner[4] = _mm256_mul_ps(xy0, hi[2]);
    corner[5] = _mm256_mul_ps(xy1, hi[2]);
    corner[6] = _mm256_mul_ps(xy2, hi[2]);
    corner[7] = _mm256_mul_ps(xy3, hi[2]);
  }
  // The cell's first probe (below 2^32: the volume holds fewer probes than that).
  const __m256i base = _mm256_add_epi32(
      ci[0], _mm256_add_epi32(_mm256_mullo_epi32(ci[1], _mm256_set1_epi32(static_cast<int>(v.step[1]))),
                              _mm256_mullo_epi32(ci[2], _mm256_set1_epi32(static_cast<int>(v.step[2])))));
  _mm256_store_si256(reinterpret_cast<__m256i*>(r.base_at), base);

  r.weight = f;
  r.k = f;
  r.ok = located;
  if (!v.all_valid) {
    // The cell masks of the located lanes (the others read nothing and count as all valid).
    alignas(32) std::int32_t mask_at[8];
    for (int j = 0; j < 8; ++j)
      mask_at[j] = (located >> j) & 1u ? cell_valid[v.cell_valid_offset + r.base_at[j]] : 0xff;
    const __m256i mask = _mm256_load_si256(reinterpret_cast<const __m256i*>(mask_at));
    // Invalid corners weigh 0; the sum in corner order, as interpolate_box adds them.
    __m256 sum = zero;
    PROBEKIT_UNROLL(8)
    for (int c = 0; c < 8; ++c) {
      const __m256i bit = _mm256_and_si256(mask, _mm256_set1_epi32(1 << c));
      corner[c] = _mm256_andnot_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(bit, _mm256_setzero_si256())), corner[c]);
      sum = _mm256_add_ps(sum, corner[c]);
    }
    const __m256 vs = _mm256_mul_ps(sum, _mm256_set1_ps(inv_validity_fade));
    const __m256 w_part = _mm256_mul_ps(f, _mm256_blendv_ps(one, vs, _mm256_cmp_ps(vs, one, _CMP_LT_OQ)));
    const __m256 k_part = _mm256_div_ps(w_part, sum);
    // All 8 valid: w = k = f (the corners are unchanged by the full mask).
    const __m256 full = _mm256_castsi256_ps(_mm256_cmpeq_epi32(mask, _mm256_set1_epi32(0xff)));
    r.weight = _mm256_blendv_ps(w_part, f, full);
    r.k = _mm256_blendv_ps(k_part, f, full);
    const __m256 live = _mm256_and_ps(_mm256_cmp_ps(sum, zero, _CMP_GT_OQ), _mm256_cmp_ps(r.weight, zero, _CMP_GT_OQ));
    r.ok &= static_cast<unsigned>(_mm256_movemask_ps(_mm256_or_ps(full, live)));
  }
  if (v.has_visibility) hide_occluded_lanes(v, u, hi, r);
}

// A volume's corner weights times sk (lane-wise), transposed: w[j] gets lane j's 8 weights.
PROBEKIT_FORCEINLINE void store_weights(const Interp8& r, __m256 sk, float (*w)[8]) {
  __m256 t[8];
  PROBEKIT_UNROLL(8)
  for (int c = 0; c < 8; ++c) t[c] = _mm256_mul_ps(r.corner[c], sk);
  transpose8(t);
  PROBEKIT_UNROLL(8)
  for (int j = 0; j < 8; ++j) _mm256_store_ps(w[j], t[j]);
}

// find_one_volume8_avx2's decision for 8 lanes (lane j: point j): lane j's corner weights (times
// its k) in w[j], its cell's first probe index in base_at[j], its fade and global-probe scale;
// ok: the lanes decided, located: the lanes inside the box (the others read no memory).
struct Decision8 {
  alignas(32) float w[8][8];  // w[j][c] (kByLane) or w[c][j]
  alignas(32) float fade_at[8];
  alignas(32) float global_at[8];
  alignas(32) std::uint32_t base_at[8];
  unsigned ok;
  unsigned located;
};

template <bool kByLane>
PROBEKIT_FORCEINLINE void decide8(const LookupVolume& v, __m256 px, __m256 py, __m256 pz, float inv_validity_fade,
                                  const std::uint8_t* cell_valid, Decision8& d) {
  const __m256 one = _mm256_set1_ps(1.0f);
  Interp8 r;
  r.base_at = d.base_at;
  interpolate8(v, px, py, pz, inv_validity_fade, cell_valid, r);
  d.located = r.located;
  d.ok = r.ok;
  if (r.located == 0) return;
  // find_layer_avx2's flush of a one-volume layer: scale 1, cover = min(1, w), weights corner *
  // (scale k), the global probe with 1 (1 - cover).
  const __m256 cover = _mm256_blendv_ps(one, r.weight, _mm256_cmp_ps(r.weight, one, _CMP_LT_OQ));
  const __m256 global_scale = _mm256_mul_ps(one, _mm256_sub_ps(one, cover));
  if constexpr (kByLane) {
    store_weights(r, _mm256_mul_ps(one, r.k), d.w);
  } else {
    // Corner-major, for sums that read a lane's weights with a stride of 8 (no transpose).
    const __m256 sk = _mm256_mul_ps(one, r.k);
    PROBEKIT_UNROLL(8)
    for (int c = 0; c < 8; ++c) _mm256_store_ps(d.w[c], _mm256_mul_ps(r.corner[c], sk));
  }
  _mm256_store_ps(d.fade_at, r.fade);
  _mm256_store_ps(d.global_at, global_scale);
}

}  // namespace

unsigned find_one_volume8_avx2(const LookupVolume& v, std::uint32_t volume, const float* x, const float* y,
                               const float* z, float inv_validity_fade, const std::uint8_t* cell_valid,
                               const float* global, LayerHit* hits, unsigned* outside) {
  Decision8 d;
  decide8<true>(v, _mm256_loadu_ps(x), _mm256_loadu_ps(y), _mm256_loadu_ps(z), inv_validity_fade, cell_valid, d);
  *outside = ~d.located & 0xffu;
  for (unsigned j = 0; j < 8; ++j) {
    if (!((d.ok >> j) & 1u)) continue;
    LayerHit& h = hits[j];
    _mm256_storeu_ps(h.w[0], _mm256_load_ps(d.w[j]));
    h.base[0] = v.probes + std::size_t{d.base_at[j]} * 27;
    h.offsets[0] = v.corner_offset;
    h.volume[0] = volume;
    h.fade[0] = d.fade_at[j];
    h.count = 1;
    h.global = global;
    h.global_scale = d.global_at[j];
  }
  return d.ok;
}

std::size_t sample_one_volume_run_avx2(const LookupVolume& v, const float* positions, const std::uint16_t* idx,
                                       std::size_t n, float inv_validity_fade, const std::uint8_t* cell_valid,
                                       const float* global, float* out, float* fade, std::uint8_t* status) {
  // Software-pipelined: group g + 1 is decided before group g is summed. The decision is a long
  // dependency chain of few instructions (gathers, box transform, smoothstep, grid, weights) and
  // the sums many independent ones; in this order the out-of-order core overlaps the two, where
  // decide-then-sum left it waiting on each decision (docs/benchmarks.md, "Probe world").
  struct Group {
    Decision8 d;
    alignas(16) std::uint16_t at[8];
    unsigned done;
  };
  Group group[2];
  std::size_t written = 0;
  const auto decide_group = [&](std::size_t start, Group& g) {
    const std::size_t m = n - start < 8 ? n - start : 8;
    __m256 px, py, pz;
    load_points_at(positions, idx + start, m, g.at, px, py, pz);
    decide8<false>(v, px, py, pz, inv_validity_fade, cell_valid, g.d);
    const unsigned lanes = (1u << m) - 1u;
    g.done = g.d.ok & lanes;
    written += static_cast<std::size_t>(std::popcount(g.done));
    // Without branches (the lanes' fates come in no predictable order): inside 0, outside 1,
    // declined 2.
    static_assert(kRunInside == 0 && kRunOutside == 1 && kRunDeclined == 2);
    const __m256i one = _mm256_set1_epi32(1);
    const __m256i not_done = _mm256_andnot_si256(lane_mask(g.done), one);
    store_lane_bytes(_mm256_add_epi32(not_done, _mm256_and_si256(not_done, lane_mask(g.d.located))), status + start, m);
    if (g.done != 0) _mm256_storeu_ps(fade + start, _mm256_load_ps(g.d.fade_at));
  };
  const auto sum_group = [&](const Group& g) {
    for (unsigned j = 0; j < 8; ++j) {
      if (!((g.done >> j) & 1u)) continue;
      // finish_layer_avx2 for a layer of one volume.
      corners_to<8>(out + std::size_t{g.at[j]} * 27, v.probes + std::size_t{g.d.base_at[j]} * 27, v.corner_offset,
                    &g.d.w[0][j], global, g.d.global_at[j]);
    }
  };
  if (n == 0) return 0;
  decide_group(0, group[0]);
  std::size_t cur = 0;
  for (std::size_t start = 0; start < n; start += 8) {
    if (start + 8 < n) decide_group(start + 8, group[cur ^ 1]);
    sum_group(group[cur]);
    cur ^= 1;
  }
  return n - written;
}

void index_lists_avx2(const float* positions, std::size_t n, const float* origin, float inv_cell_size,
                      const float* extent, std::uint32_t cells_x, std::uint32_t cells_y,
                      const std::uint32_t* cell_lists, std::uint32_t* begin, std::uint32_t* count) {
  const __m256 inv = _mm256_set1_ps(inv_cell_size), zero = _mm256_setzero_ps();
  for (std::size_t start = 0; start < n; start += 8) {
    const std::size_t m = n - start < 8 ? n - start : 8;
    __m256 pa[3];
    if (m == 8) {
      load_points8(positions + 3 * start, pa[0], pa[1], pa[2]);
    } else {
      // A tail repeats its last point (computed, never stored).
      float tail[24];
      for (std::size_t j = 0; j < 8; ++j) {
        const float* q = positions + 3 * (start + (j < m ? j : m - 1));
        tail[3 * j] = q[0];
        tail[3 * j + 1] = q[1];
        tail[3 * j + 2] = q[2];
      }
      load_points8(tail, pa[0], pa[1], pa[2]);
    }
    __m256 inside = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
    __m256i c[3];
    PROBEKIT_UNROLL(3)
    for (int a = 0; a < 3; ++a) {
      // candidates(): f = (p - origin) * inv, inside when 0 <= f < extent (NaN fails both).
      const __m256 f = _mm256_mul_ps(_mm256_sub_ps(pa[a], _mm256_set1_ps(origin[a])), inv);
      inside = _mm256_and_ps(inside, _mm256_and_ps(_mm256_cmp_ps(f, zero, _CMP_GE_OQ),
                                                   _mm256_cmp_ps(f, _mm256_set1_ps(extent[a]), _CMP_LT_OQ)));
      c[a] = _mm256_cvttps_epi32(f);
    }
    // cx + cells_x (cy + cells_y cz): below 2^24 (the index's cell limit), exact in 32 bits.
    const __m256i cell = _mm256_add_epi32(
        c[0], _mm256_mullo_epi32(
                  _mm256_set1_epi32(static_cast<int>(cells_x)),
                  _mm256_add_epi32(c[1], _mm256_mullo_epi32(_mm256_set1_epi32(static_cast<int>(cells_y)), c[2]))));
    // Lanes outside the grid read cell 0 and keep none of it (no branch: which points fall
    // outside is not predictable).
    alignas(32) std::uint32_t cell_at[8], keep[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(cell_at), _mm256_and_si256(cell, _mm256_castps_si256(inside)));
    _mm256_store_si256(reinterpret_cast<__m256i*>(keep), _mm256_castps_si256(inside));
    for (std::size_t j = 0; j < m; ++j) {
      const std::uint32_t* list = cell_lists + 2 * std::size_t{cell_at[j]};
      begin[start + j] = list[0] & keep[j];
      count[start + j] = list[1] & keep[j];
    }
  }
}

void classify_run_avx2(const LookupVolume* volumes, const std::uint32_t* list, std::size_t count,
                       const float* positions, const std::uint16_t* idx, std::size_t n, std::uint8_t* slot) {
  for (std::size_t start = 0; start < n; start += 8) {
    const std::size_t m = n - start < 8 ? n - start : 8;
    alignas(16) std::uint16_t at[8];
    __m256 px, py, pz;
    load_points_at(positions, idx + start, m, at, px, py, pz);
    // Per lane, without branches: how many candidates contain the point, and the last that does.
    // Per lane, without branches: how many candidates contain the point, the first and the last
    // that do.
    __m256i hits = _mm256_setzero_si256(), first = _mm256_setzero_si256(), last = _mm256_setzero_si256();
    for (std::size_t q = 0; q < count; ++q) {
      __m256 u[3];
      __m256 f;
      const unsigned in = locate8(volumes[list[q]], px, py, pz, u, f);
      // The lane bits as a lane mask.
      const __m256i bits =
          _mm256_and_si256(_mm256_set1_epi32(static_cast<int>(in)), _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128));
      const __m256i lane = _mm256_cmpgt_epi32(bits, _mm256_setzero_si256());
      const __m256i qv = _mm256_set1_epi32(static_cast<int>(q));
      first = _mm256_blendv_epi8(first, qv, _mm256_and_si256(lane, _mm256_cmpeq_epi32(hits, _mm256_setzero_si256())));
      last = _mm256_blendv_epi8(last, qv, lane);
      hits = _mm256_sub_epi32(hits, lane);
    }
    const __m256i none = _mm256_cmpeq_epi32(hits, _mm256_setzero_si256());
    const __m256i two = _mm256_cmpeq_epi32(hits, _mm256_set1_epi32(2));
    const __m256i several = _mm256_cmpgt_epi32(hits, _mm256_set1_epi32(2));
    const __m256i pair =
        _mm256_or_si256(_mm256_set1_epi32(kSlotPair), _mm256_or_si256(_mm256_slli_epi32(first, 3), last));
    __m256i sv = _mm256_blendv_epi8(last, _mm256_set1_epi32(kSlotOutside), none);
    sv = _mm256_blendv_epi8(sv, pair, two);
    sv = _mm256_blendv_epi8(sv, _mm256_set1_epi32(kSlotMulti), several);
    store_lane_bytes(sv, slot + start, m);
  }
}

void sample_two_volumes_run_avx2(const LookupVolume& a, const LookupVolume& b, bool same_priority, bool need_map,
                                 const float* positions, const std::uint16_t* idx, std::size_t n,
                                 float inv_validity_fade, const std::uint8_t* cell_valid, const float* global,
                                 float* out, float* fade_a, float* fade_b, std::uint8_t* status) {
  const __m256 one = _mm256_set1_ps(1.0f);
  for (std::size_t start = 0; start < n; start += 8) {
    const std::size_t m = n - start < 8 ? n - start : 8;
    alignas(16) std::uint16_t at[8];
    __m256 px, py, pz;
    load_points_at(positions, idx + start, m, at, px, py, pz);
    alignas(32) std::uint32_t base_a[8], base_b[8];
    alignas(32) float wa[8][8], wb[8][8], global_at[8];
    Interp8 ra;
    ra.base_at = base_a;
    interpolate8(a, px, py, pz, inv_validity_fade, cell_valid, ra);
    unsigned done = 0;
    if (same_priority) {
      Interp8 rb;
      rb.base_at = base_b;
      interpolate8(b, px, py, pz, inv_validity_fade, cell_valid, rb);
      done = ra.ok & rb.ok;
      // find_layer_avx2's flush of a layer of two: S = w_a + w_b (summed from 0 in lookup
      // order), cover = min(1, S), scale = 1 cover / S, weights corner * (scale k), the global
      // probe with 1 (1 - cover).
      const __m256 layer_sum = _mm256_add_ps(_mm256_add_ps(_mm256_setzero_ps(), ra.weight), rb.weight);
      const __m256 cover = _mm256_blendv_ps(one, layer_sum, _mm256_cmp_ps(layer_sum, one, _CMP_LT_OQ));
      const __m256 scale = _mm256_div_ps(_mm256_mul_ps(one, cover), layer_sum);
      _mm256_store_ps(global_at, _mm256_mul_ps(one, _mm256_sub_ps(one, cover)));
      store_weights(ra, _mm256_mul_ps(scale, ra.k), wa);
      store_weights(rb, _mm256_mul_ps(scale, rb.k), wb);
      _mm256_storeu_ps(fade_b + start, rb.fade);
    } else {
      // a over b: the general rule's first layer, a alone, kept where its light covers the point
      // fully (cover 1: no light of b or of the global probe shows through); elsewhere declined.
      // The environment may still come partly from b (the caller layers it from both fades).
      const __m256 cover = _mm256_blendv_ps(one, ra.weight, _mm256_cmp_ps(ra.weight, one, _CMP_LT_OQ));
      done = ra.ok & static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(cover, one, _CMP_EQ_OQ)));
      _mm256_store_ps(global_at, _mm256_mul_ps(one, _mm256_sub_ps(one, cover)));
      store_weights(ra, _mm256_mul_ps(one, ra.k), wa);
      if (need_map) {
        __m256 ub[3];
        __m256 fb;
        locate8(b, px, py, pz, ub, fb);
        _mm256_storeu_ps(fade_b + start, fb);
      }
    }
    done &= (1u << m) - 1u;
    _mm256_storeu_ps(fade_a + start, ra.fade);
    // Every point here is inside both boxes: kRunInside where decided, else kRunDeclined.
    store_lane_bytes(_mm256_andnot_si256(lane_mask(done), _mm256_set1_epi32(kRunDeclined)), status + start, m);
    for (unsigned j = 0; j < 8; ++j) {
      if (!((done >> j) & 1u)) continue;
      float* o = out + std::size_t{at[j]} * 27;
      const float* pa = a.probes + std::size_t{base_a[j]} * 27;
      if (!same_priority) {
        corners_to(o, pa, a.corner_offset, wa[j], global, global_at[j]);
        continue;
      }
      // finish_layer_avx2 for a layer of two: the sums added, then the global probe's product.
      CornerSums acc = corner_sums(pa, a.corner_offset, wa[j]);
      const CornerSums next = corner_sums(b.probes + std::size_t{base_b[j]} * 27, b.corner_offset, wb[j]);
      PROBEKIT_UNROLL(4)
      for (int k = 0; k < 4; ++k) acc.s[k] = _mm256_add_ps(acc.s[k], next.s[k]);
      store_sums(o, acc, global, global_at[j]);
    }
  }
}

// visibility.cpp's decode_occluder_plane and occluder_visibility, 8 words at once.
void corner_visibility_avx2(const std::uint32_t* words, const float* dx, const float* dy, const float* dz,
                            float diagonal, float* visible) {
  const __m256i w = _mm256_load_si256(reinterpret_cast<const __m256i*>(words));
  const __m256 one = _mm256_set1_ps(1.0f), zero = _mm256_setzero_ps(), minus_one = _mm256_set1_ps(-1.0f);
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  const __m256i ten = _mm256_set1_epi32(0x3ff);
  const __m256 normal_step = _mm256_set1_ps(2.0f / 1023.0f);
  const __m256 x = _mm256_sub_ps(_mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(w, ten)), normal_step), one);
  const __m256 y = _mm256_sub_ps(
      _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(w, 10), ten)), normal_step), one);
  const __m256 z = _mm256_sub_ps(_mm256_sub_ps(one, _mm256_and_ps(x, abs_mask)), _mm256_and_ps(y, abs_mask));
  const __m256 t = _mm256_max_ps(_mm256_sub_ps(zero, z), zero);
  const __m256 sx = _mm256_blendv_ps(one, minus_one, _mm256_cmp_ps(x, zero, _CMP_LT_OQ));
  const __m256 sy = _mm256_blendv_ps(one, minus_one, _mm256_cmp_ps(y, zero, _CMP_LT_OQ));
  const __m256 nx = _mm256_sub_ps(x, _mm256_mul_ps(t, sx));
  const __m256 ny = _mm256_sub_ps(y, _mm256_mul_ps(t, sy));
  const __m256 len =
      _mm256_sqrt_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(nx, nx), _mm256_mul_ps(ny, ny)), _mm256_mul_ps(z, z)));
  const __m256 inv = _mm256_div_ps(one, len);
  const __m256 ux = _mm256_mul_ps(nx, inv), uy = _mm256_mul_ps(ny, inv), uz = _mm256_mul_ps(z, inv);
  const __m256 q = _mm256_cvtepi32_ps(_mm256_srli_epi32(w, 20));
  const __m256 offset =
      _mm256_mul_ps(_mm256_set1_ps(diagonal),
                    _mm256_sub_ps(_mm256_mul_ps(_mm256_sub_ps(q, one), _mm256_set1_ps(2.0f / 4094.0f)), one));
  const __m256 s = _mm256_add_ps(
      _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(ux, _mm256_load_ps(dx)), _mm256_mul_ps(uy, _mm256_load_ps(dy))),
                    _mm256_mul_ps(uz, _mm256_load_ps(dz))),
      offset);
  const __m256 band = _mm256_set1_ps(kVisibilityBandForKernels * diagonal);
  const __m256 v = _mm256_min_ps(_mm256_max_ps(_mm256_add_ps(one, _mm256_div_ps(s, band)), zero), one);
  const __m256 clear = _mm256_castsi256_ps(_mm256_cmpeq_epi32(w, _mm256_setzero_si256()));
  _mm256_store_ps(visible, _mm256_blendv_ps(v, one, clear));
}

}  // namespace probekit::detail
