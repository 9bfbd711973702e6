// binary16 batch conversion with F16C (vcvtps2ph / vcvtph2ps), 8 values per step.
// F16C rounds to nearest even, overflows to Inf and keeps denormals exactly like the scalar
// reference; only NaNs differ (the instruction sets the quiet bit), so a block that contains a
// NaN is redone by the scalar reference. NaNs are rare in real frames, so this costs one
// compare and one branch per 8 values.
#include <immintrin.h>

#include "half_kernels.h"

namespace probekit::detail {

std::size_t float_to_half_f16c(const float* in, std::uint16_t* out, std::size_t count, std::uint16_t (*scalar)(float)) {
  const std::size_t n = count & ~std::size_t{7};
  for (std::size_t i = 0; i < n; i += 8) {
    const __m256 x = _mm256_loadu_ps(in + i);
    const __m128i h = _mm256_cvtps_ph(x, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), h);
    if (_mm256_movemask_ps(_mm256_cmp_ps(x, x, _CMP_UNORD_Q)) != 0) {
      for (std::size_t j = i; j < i + 8; ++j) out[j] = scalar(in[j]);
    }
  }
  return n;
}

std::size_t half_to_float_f16c(const std::uint16_t* in, float* out, std::size_t count, float (*scalar)(std::uint16_t)) {
  const std::size_t n = count & ~std::size_t{7};
  for (std::size_t i = 0; i < n; i += 8) {
    const __m128i h = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i));
    _mm256_storeu_ps(out + i, _mm256_cvtph_ps(h));
    // A half NaN has |h| > 0x7C00; the signed 16-bit compare is safe because |h| <= 0x7FFF.
    const __m128i magnitude = _mm_and_si128(h, _mm_set1_epi16(0x7fff));
    if (_mm_movemask_epi8(_mm_cmpgt_epi16(magnitude, _mm_set1_epi16(0x7c00))) != 0) {
      for (std::size_t j = i; j < i + 8; ++j) out[j] = scalar(in[j]);
    }
  }
  return n;
}

}  // namespace probekit::detail
