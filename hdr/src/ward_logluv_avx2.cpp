// Ward LogLuv32 kernels for AVX2: the scalar reference (hdr/src/ward_logluv.cpp), 8 pixels at a time.
#include "luv_avx2.h"

namespace probekit::detail {
namespace {

__m256i floor_clamp(__m256 x, int hi) { return round_clamp(_mm256_floor_ps(x), 0, hi); }

}  // namespace

std::size_t encode_ward_logluv_avx2(const float* rgb, std::uint32_t* out, std::size_t count) {
  const std::size_t n = count & ~std::size_t{7};
  const LuvConstants& k = luv_constants();
  const __m256i neutral = splat(k.ward_neutral_chroma);
  for (std::size_t i = 0; i < n; i += 8) {
    __m256 r, g, b;
    load_rgb8(rgb + 3 * i, r, g, b);
    const LuvSums8 s = luv_sums8(k, r, g, b);
    __m256i e;
    const __m256 p = log2_split8(s.y, e);
    __m256i le = _mm256_add_epi32(_mm256_slli_epi32(_mm256_add_epi32(e, splat(64)), 8),
                                  _mm256_cvtps_epi32(_mm256_floor_ps(_mm256_mul_ps(p, splatf(256.0f)))));
    le = _mm256_min_epi32(_mm256_max_epi32(le, _mm256_setzero_si256()), splat(32767));
    const __m256 u = _mm256_div_ps(s.u, s.d);
    const __m256 v = _mm256_div_ps(s.v, s.d);
    const __m256i chroma =
        _mm256_or_si256(_mm256_slli_epi32(floor_clamp(_mm256_mul_ps(u, splatf(kWardUvScale)), 255), 8),
                        floor_clamp(_mm256_mul_ps(v, splatf(kWardUvScale)), 255));
    const __m256i black = _mm256_cmpeq_epi32(le, _mm256_setzero_si256());
    store_u32x8(out + i, _mm256_or_si256(_mm256_slli_epi32(le, 16), _mm256_blendv_epi8(chroma, neutral, black)));
  }
  return n;
}

std::size_t decode_ward_logluv_avx2(const std::uint32_t* in, float* rgb, std::size_t count,
                                    const float* exp2_table256) {
  const std::size_t n = count & ~std::size_t{7};
  const LuvConstants& k = luv_constants();
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256i p = load_u32x8(in + i);
    const __m256i le = _mm256_and_si256(_mm256_srli_epi32(p, 16), splat(0x7fffu));
    const __m256i t =
        _mm256_i32gather_epi32(reinterpret_cast<const int*>(exp2_table256), _mm256_and_si256(le, splat(255)), 4);
    const __m256 y = as_float(
        _mm256_sub_epi32(_mm256_add_epi32(t, _mm256_slli_epi32(_mm256_srli_epi32(le, 8), 23)), splat(64u << 23)));
    const __m256 u = _mm256_mul_ps(_mm256_add_ps(_mm256_cvtepi32_ps(byte_at(p, 8)), splatf(0.5f)), splatf(kWardUvStep));
    const __m256 v = _mm256_mul_ps(_mm256_add_ps(_mm256_cvtepi32_ps(byte_at(p, 0)), splatf(0.5f)), splatf(kWardUvStep));
    __m256 r, g, b;
    rgb_from_y_uv8(k, y, u, v, r, g, b);
    // Black (+0) where Le = 0; otherwise the word's sign bit flips the sign of every channel.
    const __m256 keep = as_float(_mm256_xor_si256(_mm256_cmpeq_epi32(le, _mm256_setzero_si256()), splat(0xffffffffu)));
    const __m256 sign = _mm256_and_ps(as_float(_mm256_and_si256(p, splat(0x80000000u))), keep);
    store_rgb8(rgb + 3 * i, _mm256_xor_ps(_mm256_and_ps(r, keep), sign), _mm256_xor_ps(_mm256_and_ps(g, keep), sign),
               _mm256_xor_ps(_mm256_and_ps(b, keep), sign));
  }
  return n;
}

}  // namespace probekit::detail
