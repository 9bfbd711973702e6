// Private: float rounding for the scalar codec references, without libm calls (baseline x86-64
// has no SSE4.1 round instruction, so std::nearbyint and std::floor are function calls there).
// Portable translation units only (inline functions with external linkage).
#pragma once

namespace probekit::detail {

// Round to integer in the current rounding mode (round-to-nearest-even by default), exactly as
// std::nearbyint, for |x| < 2^22: adding and subtracting 1.5 * 2^23 leaves no fraction bits, so
// the addition itself rounds. (The codecs round values of at most 2^17.)
inline float round_small(float x) {
  constexpr float kMagic = 12582912.0f;  // 1.5 * 2^23
  return (x + kMagic) - kMagic;
}

// floor(x) for |x| < 2^31, exactly: truncation toward zero, then one down for negative
// non-integers.
inline float floor_small(float x) {
  const float t = static_cast<float>(static_cast<int>(x));
  return t > x ? t - 1.0f : t;
}

// ceil(x) for |x| < 2^31, exactly: truncation toward zero, then one up for positive
// non-integers.
inline float ceil_small(float x) {
  const float t = static_cast<float>(static_cast<int>(x));
  return t < x ? t + 1.0f : t;
}

}  // namespace probekit::detail
