// RGBM kernels for AVX2: the scalar reference (hdr/src/rgbm.cpp) on 8 pixels at a time. Division,
// square root and ceil are correctly rounded in both, so the results are identical.
#include "avx2_util.h"
#include "kernels.h"

namespace probekit::detail {

std::size_t encode_rgbm_avx2(const float* rgb, std::uint32_t* out, std::size_t count, const RgbmConstants& k,
                             bool gamma) {
  const std::size_t n = count & ~std::size_t{7};
  const __m256 inv_step = splatf(k.inv_mult_step);
  const __m256 decode_scale = splatf(k.decode_scale);
  for (std::size_t i = 0; i < n; i += 8) {
    __m256 r, g, b;
    load_rgb8(rgb + 3 * i, r, g, b);
    r = minf(max0(r), k.max_input);
    g = minf(max0(g), k.max_input);
    b = minf(max0(b), k.max_input);
    if (gamma) {
      r = _mm256_sqrt_ps(r);
      g = _mm256_sqrt_ps(g);
      b = _mm256_sqrt_ps(b);
    }
    const __m256 max_c = _mm256_max_ps(r, _mm256_max_ps(g, b));
    __m256 m = minf(_mm256_max_ps(_mm256_ceil_ps(_mm256_mul_ps(max_c, inv_step)), splatf(1.0f)), 255.0f);
    const __m256 lower = _mm256_sub_ps(m, splatf(1.0f));
    const __m256 use_lower = _mm256_and_ps(
        _mm256_cmp_ps(lower, splatf(1.0f), _CMP_GE_OQ),
        _mm256_cmp_ps(_mm256_mul_ps(splatf(255.0f), _mm256_mul_ps(lower, decode_scale)), max_c, _CMP_GE_OQ));
    m = _mm256_blendv_ps(m, lower, use_lower);
    const __m256 mult = _mm256_mul_ps(m, decode_scale);
    const __m256 previous_top =
        _mm256_mul_ps(splatf(255.0f), _mm256_mul_ps(_mm256_sub_ps(m, splatf(1.0f)), decode_scale));
    const auto code = [&](__m256 c) {
      const __m256i q = round_clamp(_mm256_div_ps(c, mult), 0, 255);
      const __m256 low =
          _mm256_and_ps(_mm256_cmp_ps(c, max_c, _CMP_EQ_OQ),
                        _mm256_cmp_ps(_mm256_mul_ps(_mm256_cvtepi32_ps(q), mult), previous_top, _CMP_LT_OQ));
      return _mm256_sub_epi32(q, as_int(low));
    };
    store_u32x8(out + i, pack_rgba8(code(r), code(g), code(b), _mm256_cvtps_epi32(m)));
  }
  return n;
}

std::size_t decode_rgbm_avx2(const std::uint32_t* in, float* rgb, std::size_t count, const RgbmConstants& k,
                             bool gamma) {
  const std::size_t n = count & ~std::size_t{7};
  const __m256 decode_scale = splatf(k.decode_scale);
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256i p = load_u32x8(in + i);
    const __m256 mult = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(p, 24)), decode_scale);
    __m256 r = _mm256_mul_ps(_mm256_cvtepi32_ps(byte_at(p, 0)), mult);
    __m256 g = _mm256_mul_ps(_mm256_cvtepi32_ps(byte_at(p, 8)), mult);
    __m256 b = _mm256_mul_ps(_mm256_cvtepi32_ps(byte_at(p, 16)), mult);
    if (gamma) {
      r = _mm256_mul_ps(r, r);
      g = _mm256_mul_ps(g, g);
      b = _mm256_mul_ps(b, b);
    }
    store_rgb8(rgb + 3 * i, r, g, b);
  }
  return n;
}

}  // namespace probekit::detail
