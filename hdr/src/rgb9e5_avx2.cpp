// RGB9E5 kernels for AVX2: the scalar reference (hdr/src/rgb9e5.cpp) on 8 pixels at a time.
#include "avx2_util.h"
#include "kernels.h"

namespace probekit::detail {

std::size_t encode_rgb9e5_avx2(const float* rgb, std::uint32_t* out, std::size_t count) {
  const std::size_t n = count & ~std::size_t{7};
  for (std::size_t i = 0; i < n; i += 8) {
    __m256 r, g, b;
    load_rgb8(rgb + 3 * i, r, g, b);
    r = minf(max0(r), 65408.0f);
    g = minf(max0(g), 65408.0f);
    b = minf(max0(b), 65408.0f);
    const __m256 max_c = _mm256_max_ps(r, _mm256_max_ps(g, b));
    const __m256i exp_floor =
        _mm256_max_epi32(_mm256_sub_epi32(_mm256_srli_epi32(as_int(max_c), 23), splat(127)), _mm256_set1_epi32(-16));
    __m256i exp_shared = _mm256_add_epi32(exp_floor, splat(16));
    __m256 scale = pow2i(_mm256_sub_epi32(splat(24), exp_shared));
    // cmpeq gives -1 where the max rounds to 512: subtracting it bumps the exponent, and
    // adding it shifted into the exponent field halves the scale.
    const __m256i bump = _mm256_cmpeq_epi32(_mm256_cvtps_epi32(_mm256_mul_ps(max_c, scale)), splat(512));
    exp_shared = _mm256_sub_epi32(exp_shared, bump);
    scale = as_float(_mm256_add_epi32(as_int(scale), _mm256_slli_epi32(bump, 23)));
    const __m256i rm = _mm256_cvtps_epi32(_mm256_mul_ps(r, scale));
    const __m256i gm = _mm256_cvtps_epi32(_mm256_mul_ps(g, scale));
    const __m256i bm = _mm256_cvtps_epi32(_mm256_mul_ps(b, scale));
    const __m256i packed =
        _mm256_or_si256(_mm256_or_si256(rm, _mm256_slli_epi32(gm, 9)),
                        _mm256_or_si256(_mm256_slli_epi32(bm, 18), _mm256_slli_epi32(exp_shared, 27)));
    store_u32x8(out + i, packed);
  }
  return n;
}

std::size_t decode_rgb9e5_avx2(const std::uint32_t* in, float* rgb, std::size_t count) {
  const std::size_t n = count & ~std::size_t{7};
  const __m256i mask = splat(0x1ffu);
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256i p = load_u32x8(in + i);
    const __m256 quantum = pow2i(_mm256_sub_epi32(_mm256_srli_epi32(p, 27), splat(24)));
    const __m256 r = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(p, mask)), quantum);
    const __m256 g = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(p, 9), mask)), quantum);
    const __m256 b = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(p, 18), mask)), quantum);
    store_rgb8(rgb + 3 * i, r, g, b);
  }
  return n;
}

}  // namespace probekit::detail
