// Probe storage encodings: golden byte layouts, round-trip error within the documented bounds,
// totality on arbitrary bytes.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/runtime/sh/storage.h"
#include "sh/sh_test_util.h"

namespace probekit {
namespace {

RadianceSh golden_probe() {
  // Chosen so the bytes can be checked by hand (see the comments at each golden array).
  RadianceSh sh;
  const float c0[3] = {2.0f, 1.0f, 0.5f};
  const float sqrt3 = 1.7320508075688772f;
  for (int c = 0; c < 3; ++c) {
    sh.at(c, 0) = c0[c];
    sh.at(c, 1) = c0[c] * sqrt3;           // band-1 ratio = sqrt(3): k1 = 255, q = 127
    sh.at(c, 2) = c0[c] * sqrt3 * -0.25f;  // q = round(-31.75) = -32 = 0xe0
    sh.at(c, 3) = 0.0f;
    sh.at(c, 4) = c0[c] * 0.5f;    // band-2 max ratio 0.5: k2 = ceil(57.02) = 58 = 0x3a,
                                   // range2 = 0.508596, q = round(124.85) = 125 = 0x7d
    sh.at(c, 5) = c0[c] * -0.25f;  // q = round(-62.43) = -62 = 0xc2
    sh.at(c, 6) = 0.0f;
    sh.at(c, 7) = c0[c] * 0.1f;   // q = round(24.97) = 25 = 0x19
    sh.at(c, 8) = c0[c] * -0.5f;  // q = -125 = 0x83
  }
  return sh;
}

TEST(ShStorage, SizesAndCodes) {
  EXPECT_EQ(sh_encoded_size(ShEncoding::float32), 108u);
  EXPECT_EQ(sh_encoded_size(ShEncoding::half), 54u);
  EXPECT_EQ(sh_encoded_size(ShEncoding::compact32), 32u);
  EXPECT_EQ(sh_encoding_from_code(0), ShEncoding::float32);
  EXPECT_EQ(sh_encoding_from_code(1), ShEncoding::half);
  EXPECT_EQ(sh_encoding_from_code(2), ShEncoding::compact32);
  EXPECT_FALSE(sh_encoding_from_code(3).has_value());
  EXPECT_FALSE(sh_encoding_from_code(0xffffffffu).has_value());
  EXPECT_STREQ(to_string(ShEncoding::compact32), "compact32");
  for (const ShEncoding e : {ShEncoding::float32, ShEncoding::half, ShEncoding::compact32}) {
    EXPECT_EQ(sh_encoding_from_string(to_string(e)), e);
  }
  EXPECT_FALSE(sh_encoding_from_string("float").has_value());
  EXPECT_FALSE(sh_encoding_from_string("").has_value());
}

TEST(ShStorage, Float32GoldenBytes) {
  RadianceSh sh;
  sh.at(0, 0) = 1.0f;   // 0x3f800000 -> 00 00 80 3f at byte 0
  sh.at(1, 2) = -2.0f;  // 0xc0000000 at byte 4 * (9 + 2) = 44
  sh.at(2, 8) = 0.5f;   // 0x3f000000 at byte 104
  const auto bytes = encode_sh_float32(sh);
  std::array<std::uint8_t, 108> expected{};
  expected[2] = 0x80;
  expected[3] = 0x3f;
  expected[47] = 0xc0;
  expected[107] = 0x3f;
  EXPECT_EQ(bytes, expected);
  EXPECT_EQ(decode_sh_float32(bytes), sh);
}

TEST(ShStorage, HalfGoldenBytes) {
  const auto bytes = encode_sh_half(golden_probe());
  // Channel R: 2.0 = 0x4000, 2 sqrt3 = 3.4641 -> 0x42ee, -0.866 -> 0xbaee, 0, 1.0 = 0x3c00,
  // -0.5 = 0xb800, 0, 0.2 -> 0x3266, -1.0 = 0xbc00; G and B are the same halved (exponent - 1).
  const std::array<std::uint8_t, 54> expected = {
      0x00, 0x40, 0xee, 0x42, 0xee, 0xba, 0x00, 0x00, 0x00, 0x3c, 0x00, 0xb8, 0x00, 0x00, 0x66, 0x32, 0x00, 0xbc,
      0x00, 0x3c, 0xee, 0x3e, 0xee, 0xb6, 0x00, 0x00, 0x00, 0x38, 0x00, 0xb4, 0x00, 0x00, 0x66, 0x2e, 0x00, 0xb8,
      0x00, 0x38, 0xee, 0x3a, 0xee, 0xb2, 0x00, 0x00, 0x00, 0x34, 0x00, 0xb0, 0x00, 0x00, 0x66, 0x2a, 0x00, 0xb4};
  EXPECT_EQ(bytes, expected);
}

TEST(ShStorage, Compact32GoldenBytes) {
  const auto bytes = encode_sh_compact32(golden_probe());
  const std::array<std::uint8_t, 32> expected = {0x00, 0x40, 0x00, 0x3c, 0x00, 0x38,  // c0 R, G, B as half: 2, 1, 0.5
                                                 0xff, 0x3a,                          // k1 = 255, k2 = 58
                                                 0x7f, 0xe0, 0x00, 0x7d, 0xc2, 0x00, 0x19, 0x83,   // R, i = 1..8
                                                 0x7f, 0xe0, 0x00, 0x7d, 0xc2, 0x00, 0x19, 0x83,   // G
                                                 0x7f, 0xe0, 0x00, 0x7d, 0xc2, 0x00, 0x19, 0x83};  // B
  EXPECT_EQ(bytes, expected);
  // The generic entry points write the same bytes.
  std::vector<std::uint8_t> buf(32);
  encode_sh(golden_probe(), ShEncoding::compact32, buf);
  EXPECT_TRUE(std::equal(buf.begin(), buf.end(), expected.begin()));
}

float half_bound(float v) { return std::max(std::fabs(v) * 4.8828125e-4f, 2.9802322e-8f); }

TEST(ShStorage, RoundTripsWithinStatedBounds) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    const RadianceSh sh = sh_test::random_environment(rng, 1 + trial % 6);
    const RadianceSh f = decode_sh_float32(encode_sh_float32(sh));
    EXPECT_EQ(f, sh);
    const RadianceSh h = decode_sh_half(encode_sh_half(sh));
    for (int c = 0; c < 3; ++c) {
      for (int i = 0; i < 9; ++i) ASSERT_LE(std::fabs(h.at(c, i) - sh.at(c, i)), half_bound(sh.at(c, i)));
    }
    const auto bytes = encode_sh_compact32(sh);
    const RadianceSh q = decode_sh_compact32(bytes);
    const float range1 = static_cast<float>(bytes[6]) / 255.0f * 1.7320508f;
    const float range2 = static_cast<float>(bytes[7]) / 255.0f * 2.2360680f;
    for (int c = 0; c < 3; ++c) {
      const float c0 = sh.at(c, 0);
      ASSERT_LE(std::fabs(q.at(c, 0) - c0), half_bound(c0));
      for (int i = 1; i < 9; ++i) {
        const float bound =
            (i < 4 ? range1 : range2) / 254.0f * std::fabs(q.at(c, 0)) * 1.0001f + 1e-6f * std::fabs(c0);
        ASSERT_LE(std::fabs(q.at(c, i) - sh.at(c, i)), bound) << "trial " << trial << " c " << c << " i " << i;
      }
    }
  }
}

TEST(ShStorage, SaturatesAndSanitisesRatherThanStoringInf) {
  RadianceSh sh;
  sh.at(0, 0) = 1e6f;
  sh.at(1, 0) = std::nanf("");
  sh.at(2, 3) = -std::numeric_limits<float>::infinity();
  const RadianceSh h = decode_sh_half(encode_sh_half(sh));
  EXPECT_EQ(h.at(0, 0), 65504.0f);
  EXPECT_EQ(h.at(1, 0), 0.0f);
  EXPECT_EQ(h.at(2, 3), -65504.0f);
  const RadianceSh q = decode_sh_compact32(encode_sh_compact32(sh));
  EXPECT_TRUE(sh_all_finite(q));
  EXPECT_EQ(q.at(0, 0), 65504.0f);
  EXPECT_EQ(q.at(2, 3), 0.0f);  // black channel: L1/L2 dropped
}

TEST(ShStorage, BlackProbeStaysBlack) {
  const RadianceSh zero;
  EXPECT_EQ(decode_sh_compact32(encode_sh_compact32(zero)), zero);
  EXPECT_EQ(decode_sh_half(encode_sh_half(zero)), zero);
}

TEST(ShStorage, EveryByteStringDecodes) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int trial = 0; trial < 5000; ++trial) {
    std::array<std::uint8_t, 32> c{};
    for (auto& b : c) b = static_cast<std::uint8_t>(byte(rng));
    const RadianceSh q = decode_sh_compact32(c);
    // Fractions are bounded by the range: |c_lm| <= sqrt(5) |c0|.
    for (int ch = 0; ch < 3; ++ch) {
      for (int i = 1; i < 9; ++i) {
        if (!std::isfinite(q.at(ch, 0))) continue;
        ASSERT_LE(std::fabs(q.at(ch, i)), 2.2360680f * std::fabs(q.at(ch, 0)) * 1.0001f);
      }
    }
  }
  std::array<std::uint8_t, 108> nan_bytes{};
  nan_bytes.fill(0xff);
  EXPECT_FALSE(sh_all_finite(decode_sh_float32(nan_bytes)));
}

TEST(ShStorage, ArraysMatchSingleProbes) {
  std::mt19937 rng(11);
  std::vector<RadianceSh> probes(17);
  for (auto& p : probes) p = sh_test::random_environment(rng);
  for (auto e : {ShEncoding::float32, ShEncoding::half, ShEncoding::compact32}) {
    const std::size_t n = sh_encoded_size(e);
    std::vector<std::uint8_t> bytes(probes.size() * n);
    encode_sh_array(probes, e, bytes);
    std::vector<RadianceSh> back(probes.size());
    decode_sh_array(e, bytes, back);
    for (std::size_t k = 0; k < probes.size(); ++k) {
      std::vector<std::uint8_t> one(n);
      encode_sh(probes[k], e, one);
      EXPECT_TRUE(std::equal(one.begin(), one.end(), bytes.begin() + static_cast<std::ptrdiff_t>(k * n)));
      EXPECT_EQ(back[k], decode_sh(e, one));
    }
  }
}

}  // namespace
}  // namespace probekit
