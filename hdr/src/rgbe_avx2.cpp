// RGBE kernels for AVX2: the scalar reference (hdr/src/rgbe.cpp) on 8 pixels at a time.
#include "avx2_util.h"
#include "kernels.h"

namespace probekit::detail {

std::size_t encode_rgbe_avx2(const float* rgb, std::uint32_t* out, std::size_t count) {
  const std::size_t n = count & ~std::size_t{7};
  constexpr float kMaxInput = 0x1.fffffep126f;
  for (std::size_t i = 0; i < n; i += 8) {
    __m256 r, g, b;
    load_rgb8(rgb + 3 * i, r, g, b);
    r = minf(max0(r), kMaxInput);
    g = minf(max0(g), kMaxInput);
    b = minf(max0(b), kMaxInput);
    const __m256 m = _mm256_max_ps(r, _mm256_max_ps(g, b));
    const __m256i e = _mm256_sub_epi32(_mm256_srli_epi32(as_int(m), 23), splat(126));
    const __m256 scale = as_float(_mm256_slli_epi32(_mm256_sub_epi32(splat(135), e), 23));
    const __m256i rc = _mm256_cvttps_epi32(_mm256_floor_ps(_mm256_mul_ps(r, scale)));
    const __m256i gc = _mm256_cvttps_epi32(_mm256_floor_ps(_mm256_mul_ps(g, scale)));
    const __m256i bc = _mm256_cvttps_epi32(_mm256_floor_ps(_mm256_mul_ps(b, scale)));
    const __m256i word = pack_rgba8(rc, gc, bc, _mm256_add_epi32(e, splat(128)));
    const __m256 black = _mm256_cmp_ps(m, splatf(1e-32f), _CMP_NGE_UQ);
    store_u32x8(out + i, _mm256_andnot_si256(as_int(black), word));
  }
  return n;
}

std::size_t decode_rgbe_avx2(const std::uint32_t* in, float* rgb, std::size_t count) {
  const std::size_t n = count & ~std::size_t{7};
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256i p = load_u32x8(in + i);
    const __m256i big_e = _mm256_srli_epi32(p, 24);
    const __m256i half_e = _mm256_srli_epi32(big_e, 1);
    const __m256 s1 = as_float(_mm256_slli_epi32(_mm256_add_epi32(half_e, splat(127 - 68)), 23));
    const __m256 s2 =
        as_float(_mm256_slli_epi32(_mm256_add_epi32(_mm256_sub_epi32(big_e, half_e), splat(127 - 69)), 23));
    const __m256 keep =
        as_float(_mm256_xor_si256(_mm256_cmpeq_epi32(big_e, _mm256_setzero_si256()), splat(0xffffffffu)));
    __m256 c[3];
    for (int k = 0; k < 3; ++k) {
      const __m256i code = byte_at(p, 8 * k);
      const __m256 odd = _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_add_epi32(code, code), splat(1)));
      c[k] = _mm256_and_ps(_mm256_mul_ps(_mm256_mul_ps(odd, s1), s2), keep);
    }
    store_rgb8(rgb + 3 * i, c[0], c[1], c[2]);
  }
  return n;
}

}  // namespace probekit::detail
