// R11G11B10F encoding and decoding: the scalar reference (exact round-to-nearest-even with
// DirectXMath's saturation rules) and the batched entry points. Sources: the D3D11 functional
// specification's float11/float10 definition; DirectXMath XMStoreFloat3PK / XMLoadFloat3PK for
// the clamp rules and the NaN bit patterns.
#include "probekit/hdr/r11g11b10f.h"

#include <bit>

#include "codec_batch.h"
#include "kernels.h"

namespace probekit {
namespace {

// M mantissa bits, 5 exponent bits (bias 15), no sign.
template <int M>
std::uint32_t encode_small_float(float value) {
  constexpr std::uint32_t kAllOnes = (1u << (M + 5)) - 1u;
  constexpr std::uint32_t kInf = 31u << M;
  // Largest finite: e = 30, m all ones.
  constexpr float kMax = M == 6 ? kFloat11Max : kFloat10Max;
  // Adding 2^(9+M) makes the float unit place 2^(-14-M), the denormal step, so the addition
  // itself rounds x to the nearest denormal (ties to even) and the low bits are the code.
  constexpr float kDenormalMagic = M == 6 ? 8.0f : 16.0f;

  const std::uint32_t bits = std::bit_cast<std::uint32_t>(value);
  if ((bits & 0x7fffffffu) > 0x7f800000u) return kAllOnes;  // NaN, either sign
  if ((bits & 0x80000000u) != 0) return 0;                  // negative, -0, -Inf
  if (bits == 0x7f800000u) return kInf;                     // +Inf
  const float x = value < kMax ? value : kMax;              // saturate finite overflow
  if (x < 0x1p-14f) {
    // Codes 0..2^M; 2^M is the smallest normal (e = 1, m = 0), so the seam needs no care.
    return std::bit_cast<std::uint32_t>(x + kDenormalMagic) - std::bit_cast<std::uint32_t>(kDenormalMagic);
  }
  // Normal: rebias the exponent (127 -> 15) and round the 23 - M dropped mantissa bits to
  // nearest even; a carry out of the mantissa correctly bumps the exponent.
  const std::uint32_t xb = std::bit_cast<std::uint32_t>(x);
  constexpr int kDrop = 23 - M;
  const std::uint32_t rounded = xb + ((1u << (kDrop - 1)) - 1u) + ((xb >> kDrop) & 1u);
  return (rounded - (112u << 23)) >> kDrop;
}

template <int M>
float decode_small_float(std::uint32_t code) {
  const std::uint32_t e = code >> M;
  const std::uint32_t m = code & ((1u << M) - 1u);
  if (e == 31) return std::bit_cast<float>(0x7f800000u | (m << 17));  // DirectXMath's NaN/Inf bits
  if (e == 0) return static_cast<float>(m) * (M == 6 ? 0x1p-20f : 0x1p-19f);
  return std::bit_cast<float>(((e + 112u) << 23) | (m << (23 - M)));
}

}  // namespace

std::uint32_t encode_float11(float value) { return encode_small_float<6>(value); }
std::uint32_t encode_float10(float value) { return encode_small_float<5>(value); }
float decode_float11(std::uint32_t code) { return decode_small_float<6>(code & 0x7ffu); }
float decode_float10(std::uint32_t code) { return decode_small_float<5>(code & 0x3ffu); }

std::uint32_t encode_r11g11b10f(const Vec3& rgb) {
  return encode_float11(rgb.x) | (encode_float11(rgb.y) << 11) | (encode_float10(rgb.z) << 22);
}

Vec3 decode_r11g11b10f(std::uint32_t packed) {
  return {decode_float11(packed), decode_float11(packed >> 11), decode_float10(packed >> 22)};
}

void encode_r11g11b10f(std::span<const float> rgb, std::span<std::uint32_t> packed, KernelChoice kernels) {
  detail::encode_batch(
      rgb, packed, PROBEKIT_AVX2_KERNEL(detail::encode_r11g11b10f_avx2),
      [](const Vec3& c) { return encode_r11g11b10f(c); }, kernels);
}

void decode_r11g11b10f(std::span<const std::uint32_t> packed, std::span<float> rgb, KernelChoice kernels) {
  detail::decode_batch(
      packed, rgb, PROBEKIT_AVX2_KERNEL(detail::decode_r11g11b10f_avx2),
      [](std::uint32_t p) { return decode_r11g11b10f(p); }, kernels);
}

}  // namespace probekit
