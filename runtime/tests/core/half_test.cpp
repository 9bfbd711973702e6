// binary16 conversion: exhaustive round trip of every half code, and rounding at the edges.
#include "probekit/runtime/core/half.h"

#include <bit>
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

namespace probekit {
namespace {

TEST(Half, EveryCodeRoundTrips) {
  for (std::uint32_t code = 0; code < 0x10000; ++code) {
    const auto h = static_cast<std::uint16_t>(code);
    const float f = half_to_float(h);
    if (std::isnan(f)) {
      EXPECT_EQ(float_to_half(f), h) << "NaN payload must survive, code " << code;
    } else {
      EXPECT_EQ(float_to_half(f), h) << "code " << code;
    }
  }
}

TEST(Half, RoundsToNearestEvenAtTheEdges) {
  EXPECT_EQ(float_to_half(65504.0f), 0x7bff);
  EXPECT_EQ(float_to_half(65519.996f), 0x7bff);
  EXPECT_EQ(float_to_half(65520.0f), 0x7c00);               // the tie above max goes to Inf
  EXPECT_EQ(float_to_half(std::ldexp(1.0f, -25)), 0x0000);  // tie between 0 and min denormal
  EXPECT_EQ(float_to_half(std::nextafter(std::ldexp(1.0f, -25), 1.0f)), 0x0001);
  EXPECT_EQ(float_to_half(-0.0f), 0x8000);
  EXPECT_EQ(float_to_half(1.0f + std::ldexp(1.0f, -11)), 0x3c00);       // tie, down to even
  EXPECT_EQ(float_to_half(1.0f + 3 * std::ldexp(1.0f, -11)), 0x3c02);   // tie, up to even
  EXPECT_EQ(float_to_half(std::bit_cast<float>(0x7f800001u)), 0x7c01);  // Imath keeps a NaN a NaN
}

}  // namespace
}  // namespace probekit
