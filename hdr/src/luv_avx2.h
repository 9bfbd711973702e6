// Private: AVX2 twins of the steps in hdr/src/luv.h (same operations in the same order), for the
// LogLuv, Ward LogLuv32 and PS3Luv kernels. Internal linkage only (see hdr/src/avx2_util.h).
#pragma once

#include "avx2_util.h"
#include "kernels.h"

namespace probekit::detail {
namespace {

struct LuvSums8 {
  __m256 y, u, v, d;
};

inline __m256 dot3_8(const float* k, __m256 r, __m256 g, __m256 b) {
  return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(splatf(k[0]), r), _mm256_mul_ps(splatf(k[1]), g)),
                       _mm256_mul_ps(splatf(k[2]), b));
}

inline LuvSums8 luv_sums8(const LuvConstants& k, __m256 r, __m256 g, __m256 b) {
  r = minf(max0(r), kLuvMaxInput);
  g = minf(max0(g), kLuvMaxInput);
  b = minf(max0(b), kLuvMaxInput);
  return {dot3_8(k.y, r, g, b), dot3_8(k.u, r, g, b), dot3_8(k.v, r, g, b), dot3_8(k.d, r, g, b)};
}

inline __m256 log2_split8(__m256 y, __m256i& e) {
  const __m256i bits = as_int(y);
  e = _mm256_sub_epi32(_mm256_srli_epi32(bits, 23), splat(127));
  __m256 m = as_float(_mm256_or_si256(_mm256_and_si256(bits, splat(0x7fffffu)), splat(0x3f800000u)));
  const __m256 big = _mm256_cmp_ps(m, splatf(kSqrt2), _CMP_GT_OQ);
  m = _mm256_blendv_ps(m, _mm256_mul_ps(m, splatf(0.5f)), big);
  e = _mm256_sub_epi32(e, as_int(big));
  const __m256 t = _mm256_div_ps(_mm256_sub_ps(m, splatf(1.0f)), _mm256_add_ps(m, splatf(1.0f)));
  const __m256 t2 = _mm256_mul_ps(t, t);
  __m256 p = _mm256_add_ps(splatf(kLog2C7), _mm256_mul_ps(t2, splatf(kLog2C9)));
  p = _mm256_add_ps(splatf(kLog2C5), _mm256_mul_ps(t2, p));
  p = _mm256_add_ps(splatf(kLog2C3), _mm256_mul_ps(t2, p));
  p = _mm256_add_ps(splatf(kLog2C1), _mm256_mul_ps(t2, p));
  return _mm256_mul_ps(t, p);
}

inline __m256i luv_chroma_code8(const LuvConstants& k, const LuvSums8& s) {
  const __m256 u = _mm256_div_ps(s.u, s.d);
  const __m256 v = _mm256_div_ps(s.v, s.d);
  const __m256i uc = round_clamp(_mm256_mul_ps(_mm256_sub_ps(u, splatf(k.u0)), splatf(kLuvUScale)), 0, 255);
  const __m256i vc = round_clamp(_mm256_mul_ps(_mm256_sub_ps(v, splatf(k.v0)), splatf(kLuvVScale)), 0, 255);
  return _mm256_or_si256(uc, _mm256_slli_epi32(vc, 8));
}

inline void rgb_from_y_uv8(const LuvConstants& k, __m256 y, __m256 u, __m256 v, __m256& r, __m256& g, __m256& b) {
  const __m256 a = _mm256_div_ps(y, _mm256_mul_ps(splatf(4.0f), v));
  const __m256 x = _mm256_mul_ps(_mm256_mul_ps(splatf(9.0f), u), a);
  const __m256 z = _mm256_mul_ps(
      _mm256_sub_ps(_mm256_sub_ps(splatf(12.0f), _mm256_mul_ps(splatf(3.0f), u)), _mm256_mul_ps(splatf(20.0f), v)), a);
  const float* m = k.rgb_from_xyz;
  r = max0(dot3_8(m, x, y, z));
  g = max0(dot3_8(m + 3, x, y, z));
  b = max0(dot3_8(m + 6, x, y, z));
}

inline void rgb_from_y_luv_chroma8(const LuvConstants& k, __m256 y, __m256i p, __m256& r, __m256& g, __m256& b) {
  const __m256 u = _mm256_add_ps(_mm256_mul_ps(_mm256_cvtepi32_ps(byte_at(p, 0)), splatf(kLuvUStep)), splatf(k.u0));
  const __m256 v = _mm256_add_ps(_mm256_mul_ps(_mm256_cvtepi32_ps(byte_at(p, 8)), splatf(kLuvVStep)), splatf(k.v0));
  rgb_from_y_uv8(k, y, u, v, r, g, b);
}

}  // namespace
}  // namespace probekit::detail
