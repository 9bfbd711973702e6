// PS3Luv kernels for AVX2: the scalar reference (hdr/src/ps3luv.cpp) on 8 pixels at a time.
#include "luv_avx2.h"

namespace probekit::detail {

std::size_t encode_ps3luv_avx2(const float* rgb, std::uint32_t* out, std::size_t count) {
  const std::size_t n = count & ~std::size_t{7};
  const LuvConstants& k = luv_constants();
  const __m256i neutral = splat(k.logluv_neutral_chroma);
  for (std::size_t i = 0; i < n; i += 8) {
    __m256 r, g, b;
    load_rgb8(rgb + 3 * i, r, g, b);
    const LuvSums8 s = luv_sums8(k, r, g, b);
    const __m256 root = minf(_mm256_sqrt_ps(s.y), 8.0f);
    const __m256i l = round_clamp(_mm256_mul_ps(root, splatf(8192.0f)), 0, 65535);
    const __m256i black = _mm256_cmpeq_epi32(l, _mm256_setzero_si256());
    const __m256i chroma = _mm256_blendv_epi8(luv_chroma_code8(k, s), neutral, black);
    store_u32x8(out + i,
                _mm256_or_si256(chroma, _mm256_or_si256(_mm256_slli_epi32(_mm256_srli_epi32(l, 8), 16),
                                                        _mm256_slli_epi32(_mm256_and_si256(l, splat(0xff)), 24))));
  }
  return n;
}

std::size_t decode_ps3luv_avx2(const std::uint32_t* in, float* rgb, std::size_t count) {
  const std::size_t n = count & ~std::size_t{7};
  const LuvConstants& k = luv_constants();
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256i p = load_u32x8(in + i);
    const __m256i l =
        _mm256_or_si256(_mm256_and_si256(_mm256_srli_epi32(p, 8), splat(0xff00u)), _mm256_srli_epi32(p, 24));
    const __m256 root = _mm256_mul_ps(_mm256_cvtepi32_ps(l), splatf(1.0f / 8192.0f));
    __m256 r, g, b;
    rgb_from_y_luv_chroma8(k, _mm256_mul_ps(root, root), p, r, g, b);
    const __m256 keep = as_float(_mm256_xor_si256(_mm256_cmpeq_epi32(l, _mm256_setzero_si256()), splat(0xffffffffu)));
    store_rgb8(rgb + 3 * i, _mm256_and_ps(r, keep), _mm256_and_ps(g, keep), _mm256_and_ps(b, keep));
  }
  return n;
}

}  // namespace probekit::detail
