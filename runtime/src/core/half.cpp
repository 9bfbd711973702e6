// binary32 <-> binary16 conversion by bit manipulation (round to nearest even), and the batched
// entry points that use the F16C kernels in runtime/src/core/half_avx2.cpp when the CPU has them.
#include "probekit/runtime/core/half.h"

#include <bit>

#include "half_kernels.h"
#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/cpu_features.h"

namespace probekit {

std::uint16_t float_to_half(float value) {
  const std::uint32_t f = std::bit_cast<std::uint32_t>(value);
  const auto sign = static_cast<std::uint16_t>((f >> 16) & 0x8000u);
  const std::uint32_t abs = f & 0x7fffffffu;

  if (abs >= 0x7f800000u) {  // Inf or NaN
    if (abs == 0x7f800000u) return static_cast<std::uint16_t>(sign | 0x7c00u);
    std::uint32_t payload = (abs >> 13) & 0x3ffu;
    if (payload == 0) payload = 1;  // keep it a NaN
    return static_cast<std::uint16_t>(sign | 0x7c00u | payload);
  }
  if (abs >= 0x477ff000u) {  // >= 65520: rounds to Inf
    return static_cast<std::uint16_t>(sign | 0x7c00u);
  }
  if (abs < 0x38800000u) {               // below 2^-14: denormal half or zero
    if (abs < 0x33000000u) return sign;  // <= 2^-25 rounds to zero (the tie 2^-25 goes to even 0)
    const std::uint32_t exponent = abs >> 23;
    const std::uint32_t mantissa = (abs & 0x7fffffu) | 0x800000u;
    const std::uint32_t shift = 126u - exponent;  // 14..24
    std::uint32_t bits = mantissa >> shift;
    const std::uint32_t rest = mantissa & ((1u << shift) - 1u);
    const std::uint32_t half_way = 1u << (shift - 1u);
    if (rest > half_way || (rest == half_way && (bits & 1u) != 0)) ++bits;
    return static_cast<std::uint16_t>(sign | bits);
  }
  // Normal range: rebias exponent and round the 13 dropped mantissa bits to nearest even.
  std::uint32_t bits = ((abs - 0x38000000u) >> 13);
  const std::uint32_t rest = abs & 0x1fffu;
  if (rest > 0x1000u || (rest == 0x1000u && (bits & 1u) != 0)) ++bits;  // may carry into exponent
  return static_cast<std::uint16_t>(sign | bits);
}

float half_to_float(std::uint16_t bits) {
  const std::uint32_t sign = static_cast<std::uint32_t>(bits & 0x8000u) << 16;
  const std::uint32_t exponent = (bits >> 10) & 0x1fu;
  std::uint32_t mantissa = bits & 0x3ffu;
  std::uint32_t out = 0;
  if (exponent == 0x1f) {
    out = sign | 0x7f800000u | (mantissa << 13);
  } else if (exponent != 0) {
    out = sign | ((exponent + 112u) << 23) | (mantissa << 13);
  } else if (mantissa != 0) {  // denormal: normalise
    std::uint32_t e = 113;
    while ((mantissa & 0x400u) == 0) {
      mantissa <<= 1;
      --e;
    }
    out = sign | (e << 23) | ((mantissa & 0x3ffu) << 13);
  } else {
    out = sign;
  }
  return std::bit_cast<float>(out);
}

void float_to_half_batch(std::span<const float> in, std::span<std::uint16_t> out,
                         [[maybe_unused]] KernelChoice kernels) {
  PROBEKIT_ASSERT(in.size() == out.size(), "in and out must have the same size");
  std::size_t done = 0;
#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
  if (kernel_features(kernels).f16c)
    done = detail::float_to_half_f16c(in.data(), out.data(), in.size(), &float_to_half);
#endif
  for (std::size_t i = done; i < in.size(); ++i) out[i] = float_to_half(in[i]);
}

void half_to_float_batch(std::span<const std::uint16_t> in, std::span<float> out,
                         [[maybe_unused]] KernelChoice kernels) {
  PROBEKIT_ASSERT(in.size() == out.size(), "in and out must have the same size");
  std::size_t done = 0;
#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
  if (kernel_features(kernels).f16c)
    done = detail::half_to_float_f16c(in.data(), out.data(), in.size(), &half_to_float);
#endif
  for (std::size_t i = done; i < in.size(); ++i) out[i] = half_to_float(in[i]);
}

}  // namespace probekit
