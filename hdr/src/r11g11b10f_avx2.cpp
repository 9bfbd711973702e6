// R11G11B10F kernels for AVX2: 8 pixels per step, the scalar reference's algorithm lane by lane
// (see hdr/src/r11g11b10f.cpp for why each step is exact).
#include "avx2_util.h"
#include "kernels.h"

namespace probekit::detail {
namespace {

template <int M>
__m256i encode_channel(__m256 x) {
  constexpr std::uint32_t kAllOnes = (1u << (M + 5)) - 1u;
  constexpr std::uint32_t kInf = 31u << M;
  constexpr float kMax = M == 6 ? 65024.0f : 64512.0f;
  constexpr float kMagic = M == 6 ? 8.0f : 16.0f;
  constexpr int kDrop = 23 - M;

  const __m256i bits = as_int(x);
  const __m256i is_nan = _mm256_cmpgt_epi32(_mm256_and_si256(bits, splat(0x7fffffffu)), splat(0x7f800000u));
  const __m256i is_inf = _mm256_cmpeq_epi32(bits, splat(0x7f800000u));
  // Negatives (and -0, -Inf) become +0 here; NaN lanes are replaced below.
  const __m256 c = max0(minf(x, kMax));

  const __m256i denormal = _mm256_sub_epi32(as_int(_mm256_add_ps(c, splatf(kMagic))), as_int(splatf(kMagic)));
  const __m256i cb = as_int(c);
  const __m256i odd = _mm256_and_si256(_mm256_srli_epi32(cb, kDrop), splat(1));
  const __m256i rounded = _mm256_add_epi32(_mm256_add_epi32(cb, splat((1u << (kDrop - 1)) - 1u)), odd);
  const __m256i normal = _mm256_srli_epi32(_mm256_sub_epi32(rounded, splat(112u << 23)), kDrop);

  const __m256 small = _mm256_cmp_ps(c, splatf(0x1p-14f), _CMP_LT_OQ);
  __m256i code = _mm256_castps_si256(_mm256_blendv_ps(as_float(normal), as_float(denormal), small));
  code = _mm256_blendv_epi8(code, splat(kInf), is_inf);
  code = _mm256_blendv_epi8(code, splat(kAllOnes), is_nan);
  return code;
}

template <int M>
__m256 decode_channel(__m256i code) {
  const __m256i e = _mm256_srli_epi32(code, M);
  const __m256i m = _mm256_and_si256(code, splat((1u << M) - 1u));
  const __m256i normal = _mm256_add_epi32(_mm256_slli_epi32(code, 23 - M), splat(112u << 23));
  const __m256 denormal = _mm256_mul_ps(_mm256_cvtepi32_ps(m), splatf(M == 6 ? 0x1p-20f : 0x1p-19f));
  const __m256i special = _mm256_or_si256(splat(0x7f800000u), _mm256_slli_epi32(m, 17));
  __m256 out = as_float(normal);
  out = _mm256_blendv_ps(out, denormal, as_float(_mm256_cmpeq_epi32(e, _mm256_setzero_si256())));
  out = _mm256_blendv_ps(out, as_float(special), as_float(_mm256_cmpeq_epi32(e, splat(31))));
  return out;
}

}  // namespace

std::size_t encode_r11g11b10f_avx2(const float* rgb, std::uint32_t* out, std::size_t count) {
  const std::size_t n = count & ~std::size_t{7};
  for (std::size_t i = 0; i < n; i += 8) {
    __m256 r, g, b;
    load_rgb8(rgb + 3 * i, r, g, b);
    const __m256i packed =
        _mm256_or_si256(_mm256_or_si256(encode_channel<6>(r), _mm256_slli_epi32(encode_channel<6>(g), 11)),
                        _mm256_slli_epi32(encode_channel<5>(b), 22));
    store_u32x8(out + i, packed);
  }
  return n;
}

std::size_t decode_r11g11b10f_avx2(const std::uint32_t* in, float* rgb, std::size_t count) {
  const std::size_t n = count & ~std::size_t{7};
  const __m256i mask11 = splat(0x7ffu);
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256i p = load_u32x8(in + i);
    const __m256 r = decode_channel<6>(_mm256_and_si256(p, mask11));
    const __m256 g = decode_channel<6>(_mm256_and_si256(_mm256_srli_epi32(p, 11), mask11));
    const __m256 b = decode_channel<5>(_mm256_srli_epi32(p, 22));
    store_rgb8(rgb + 3 * i, r, g, b);
  }
  return n;
}

}  // namespace probekit::detail
