// 7e3 kernels for AVX2: the scalar reference's steps (hdr/src/7e3.cpp) on 8 pixels at a time.
#include "avx2_util.h"
#include "kernels.h"

namespace probekit::detail {
namespace {

__m256i encode_channel(__m256 x) {
  const __m256i bits = as_int(x);
  const __m256i negative = _mm256_srai_epi32(bits, 31);
  // !(x <= max) catches above-range, +Inf and NaN; the sign test runs last and wins.
  const __m256 saturate = _mm256_cmp_ps(x, splatf(31.875f), _CMP_NLE_UQ);
  const __m256i denormal = _mm256_sub_epi32(as_int(_mm256_add_ps(x, splatf(16384.0f))), as_int(splatf(16384.0f)));
  const __m256i odd = _mm256_and_si256(_mm256_srli_epi32(bits, 16), splat(1));
  const __m256i normal = _mm256_srli_epi32(
      _mm256_sub_epi32(_mm256_add_epi32(_mm256_add_epi32(bits, splat(0x7fffu)), odd), splat(124u << 23)), 16);
  const __m256 small = _mm256_cmp_ps(x, splatf(0.25f), _CMP_LT_OQ);
  __m256i code = as_int(_mm256_blendv_ps(as_float(normal), as_float(denormal), small));
  code = _mm256_blendv_epi8(code, splat(0x3ffu), as_int(saturate));
  return _mm256_andnot_si256(negative, code);
}

__m256 decode_channel(__m256i code) {
  const __m256 denormal = _mm256_mul_ps(_mm256_cvtepi32_ps(code), splatf(0x1p-9f));
  const __m256i normal = _mm256_add_epi32(_mm256_slli_epi32(code, 16), splat(124u << 23));
  const __m256i is_denormal = _mm256_cmpgt_epi32(splat(128), code);
  return _mm256_blendv_ps(as_float(normal), denormal, as_float(is_denormal));
}

}  // namespace

std::size_t encode_7e3_avx2(const float* rgb, std::uint32_t* out, std::size_t count) {
  const std::size_t n = count & ~std::size_t{7};
  const __m256i alpha = splat(3u << 30);
  for (std::size_t i = 0; i < n; i += 8) {
    __m256 r, g, b;
    load_rgb8(rgb + 3 * i, r, g, b);
    const __m256i packed = _mm256_or_si256(_mm256_or_si256(encode_channel(r), _mm256_slli_epi32(encode_channel(g), 10)),
                                           _mm256_or_si256(_mm256_slli_epi32(encode_channel(b), 20), alpha));
    store_u32x8(out + i, packed);
  }
  return n;
}

std::size_t decode_7e3_avx2(const std::uint32_t* in, float* rgb, std::size_t count) {
  const std::size_t n = count & ~std::size_t{7};
  const __m256i mask = splat(0x3ffu);
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256i p = load_u32x8(in + i);
    store_rgb8(rgb + 3 * i, decode_channel(_mm256_and_si256(p, mask)),
               decode_channel(_mm256_and_si256(_mm256_srli_epi32(p, 10), mask)),
               decode_channel(_mm256_and_si256(_mm256_srli_epi32(p, 20), mask)));
  }
  return n;
}

}  // namespace probekit::detail
