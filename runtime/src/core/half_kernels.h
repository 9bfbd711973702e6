// Private: the F16C binary16 kernels (half_avx2.cpp) behind the batched conversions in half.cpp.
//
// Each kernel converts the largest multiple of 8 values not above count and returns how many it
// did; the caller finishes the tail with the scalar reference. Call them only when
// cpu_features().f16c is true.
#pragma once

#include <cstddef>
#include <cstdint>

namespace probekit::detail {

// binary16 with F16C (per value, not per pixel). NaN lanes are redone by the scalar reference
// (F16C quiets NaNs, the Imath-compatible reference keeps the payload), so the kernels take it.
std::size_t float_to_half_f16c(const float* in, std::uint16_t* out, std::size_t count, std::uint16_t (*scalar)(float));
std::size_t half_to_float_f16c(const std::uint16_t* in, float* out, std::size_t count, float (*scalar)(std::uint16_t));

}  // namespace probekit::detail
