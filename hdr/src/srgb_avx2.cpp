// sRGB 8-bit kernels for AVX2: the bucket/threshold encoder with two gathers per 8 values, and a
// gathered table decode (hdr/src/srgb.cpp has the scalar reference).
#include "avx2_util.h"
#include "kernels.h"

namespace probekit::detail {
namespace {

__m256i encode_channel(__m256 x, const std::int32_t* base, const float* threshold) {
  const __m256 c = minf(max0(x), 1.0f);
  const __m256i offset = _mm256_sub_epi32(as_int(c), splat(kSrgbBucketFirstBits));
  const __m256i bucket = _mm256_srli_epi32(_mm256_max_epi32(offset, _mm256_setzero_si256()), kSrgbBucketShift);
  const __m256i b = _mm256_i32gather_epi32(base, bucket, 4);
  const __m256 t = _mm256_i32gather_ps(threshold, bucket, 4);
  return _mm256_sub_epi32(b, as_int(_mm256_cmp_ps(c, t, _CMP_GE_OQ)));
}

}  // namespace

std::size_t encode_srgb8_avx2(const float* rgb, std::uint32_t* out, std::size_t count, const std::int32_t* base,
                              const float* threshold) {
  const std::size_t n = count & ~std::size_t{7};
  for (std::size_t i = 0; i < n; i += 8) {
    __m256 r, g, b;
    load_rgb8(rgb + 3 * i, r, g, b);
    store_u32x8(out + i, pack_rgba8(encode_channel(r, base, threshold), encode_channel(g, base, threshold),
                                    encode_channel(b, base, threshold), splat(255)));
  }
  return n;
}

std::size_t decode_srgb8_avx2(const std::uint32_t* in, float* rgb, std::size_t count, const float* table256) {
  const std::size_t n = count & ~std::size_t{7};
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256i p = load_u32x8(in + i);
    store_rgb8(rgb + 3 * i, _mm256_i32gather_ps(table256, byte_at(p, 0), 4),
               _mm256_i32gather_ps(table256, byte_at(p, 8), 4), _mm256_i32gather_ps(table256, byte_at(p, 16), 4));
  }
  return n;
}

}  // namespace probekit::detail
