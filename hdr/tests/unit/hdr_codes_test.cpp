// Every representable code decodes and re-encodes to itself, for every codec (over all codes
// where that is cheap, over the canonical ones where a format has several words per value),
// and the codec-specific exact facts stated in the headers: sRGB rounding is exact against a
// double-precision reference, the small floats round ties to even at their limits, RGB9E5
// follows the shared-exponent algorithm, RGBE decodes at bin centres.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "hdr_test_util.h"

namespace probekit {
namespace {

using namespace hdr_test;

TEST(HdrCodes, EverySmallFloatCodeReencodesToItself) {
  for (std::uint32_t code = 0; code < 2048; ++code) {
    const float f = decode_float11(code);
    const std::uint32_t expected = (code >> 6) == 31 && (code & 63) != 0 ? 0x7ffu : code;  // NaNs -> all ones
    ASSERT_EQ(encode_float11(f), expected) << code;
  }
  for (std::uint32_t code = 0; code < 1024; ++code) {
    const float f = decode_float10(code);
    const std::uint32_t expected = (code >> 5) == 31 && (code & 31) != 0 ? 0x3ffu : code;
    ASSERT_EQ(encode_float10(f), expected) << code;
    ASSERT_EQ(encode_7e3_channel(decode_7e3_channel(code)), code) << code;
  }
  // Whole words too (the packing must not mix channels); NaN channels come back as all ones.
  const auto canon11 = [](std::uint32_t c) { return (c >> 6) == 31 && (c & 63) != 0 ? 0x7ffu : c; };
  const auto canon10 = [](std::uint32_t c) { return (c >> 5) == 31 && (c & 31) != 0 ? 0x3ffu : c; };
  std::mt19937 rng(7);
  for (int i = 0; i < 100000; ++i) {
    const auto w = static_cast<std::uint32_t>(rng());
    const std::uint32_t expected = canon11(w & 0x7ff) | canon11((w >> 11) & 0x7ff) << 11 | canon10(w >> 22) << 22;
    ASSERT_EQ(encode_r11g11b10f(decode_r11g11b10f(w)), expected) << std::hex << w;
    ASSERT_EQ(encode_7e3(decode_7e3(w), decode_7e3_alpha(w)), w) << std::hex << w;
  }
}

TEST(HdrCodes, SmallFloatLimitsAndTies) {
  // Saturation, never Inf, for finite overflow.
  EXPECT_EQ(encode_float11(65024.0f), 0x7bfu);
  EXPECT_EQ(encode_float11(65535.0f), 0x7bfu);
  EXPECT_EQ(encode_float11(1e30f), 0x7bfu);
  EXPECT_EQ(encode_float10(64512.0f), 0x3dfu);
  EXPECT_EQ(encode_float10(65024.0f), 0x3dfu);
  EXPECT_EQ(encode_float11(std::numeric_limits<float>::infinity()), 0x7c0u);
  // The denormal tie 2^-21 goes to even (0); one ulp above goes up: DirectXMath flushes this
  // whole interval, we round it exactly.
  EXPECT_EQ(encode_float11(0x1p-21f), 0u);
  EXPECT_EQ(encode_float11(std::nextafter(0x1p-21f, 1.0f)), 1u);
  EXPECT_EQ(encode_float10(0x1p-20f), 0u);
  EXPECT_EQ(encode_float10(std::nextafter(0x1p-20f, 1.0f)), 1u);
  // Tiny blue (DirectXMath's undefined shift) is exactly 0.
  EXPECT_EQ(encode_float10(1e-14f), 0u);
  EXPECT_EQ(encode_float10(std::numeric_limits<float>::denorm_min()), 0u);
  // Ties between normals: 1 + 2^-7 lies between 1 and 1 + 2^-6: even (1).
  EXPECT_EQ(decode_float11(encode_float11(1.0f + 0x1p-7f)), 1.0f);
  EXPECT_EQ(decode_float11(encode_float11(1.0f + 3 * 0x1p-7f)), 1.0f + 0x1p-5f);
  // The largest denormal rounds up into the smallest normal.
  EXPECT_EQ(encode_float11(0x1p-14f - 0x1p-22f), 0x40u);
  // 7e3: saturation and ties.
  EXPECT_EQ(encode_7e3_channel(31.875f), 0x3ffu);
  EXPECT_EQ(encode_7e3_channel(31.9375f), 0x3ffu);
  EXPECT_EQ(encode_7e3_channel(1000.0f), 0x3ffu);
  EXPECT_EQ(encode_7e3_channel(std::numeric_limits<float>::quiet_NaN()), 0x3ffu);
  EXPECT_EQ(encode_7e3_channel(-std::numeric_limits<float>::quiet_NaN()), 0u);
  EXPECT_EQ(encode_7e3_channel(0x1p-10f), 0u);                           // tie between 0 and 2^-9
  EXPECT_EQ(encode_7e3_channel(std::bit_cast<float>(0x3a800001u)), 1u);  // DirectXTex gives 0
  EXPECT_EQ(decode_7e3_alpha(encode_7e3(Vec3{}, 0.4f)), 1.0f / 3);
  EXPECT_EQ(decode_7e3_alpha(encode_7e3(Vec3{}, std::numeric_limits<float>::quiet_NaN())), 0.0f);
}

TEST(HdrCodes, Srgb8RoundsExactlyLikeTheDoublePrecisionDefinition) {
  const auto exact = [](float x) {
    const double c = std::clamp(static_cast<double>(x), 0.0, 1.0);
    const double v = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
    return static_cast<int>(std::floor(255 * v + 0.5));
  };
  // Around every threshold, +-64 ulps, and a stride through all floats of [0, 1].
  for (int code = 1; code <= 255; ++code) {
    const float t = srgb8_threshold(code);
    EXPECT_EQ(exact(t), code);
    EXPECT_EQ(exact(std::nextafter(t, 0.0f)), code - 1);
    float x = t;
    for (int i = 0; i < 64; ++i) x = std::nextafter(x, 0.0f);
    for (int i = 0; i < 128; ++i, x = std::nextafter(x, 2.0f)) ASSERT_EQ(linear_to_srgb8(x), exact(x)) << x;
  }
  for (std::uint32_t b = 0; b <= 0x3f800000u; b += 4099) {
    const float x = std::bit_cast<float>(b);
    ASSERT_EQ(linear_to_srgb8(x), exact(x)) << x;
  }
  for (int c = 0; c < 256; ++c) {
    const auto code = static_cast<std::uint8_t>(c);
    EXPECT_EQ(linear_to_srgb8(srgb8_to_linear(code)), code);
    const std::uint32_t word =
        encode_srgb8(Vec3{srgb8_to_linear(code), srgb8_to_linear(static_cast<std::uint8_t>(255 - c)),
                          srgb8_to_linear(static_cast<std::uint8_t>(c / 2))},
                     static_cast<float>(c) / 255);
    EXPECT_EQ(word, static_cast<std::uint32_t>(c | (255 - c) << 8 | (c / 2) << 16 | c << 24));
    EXPECT_EQ(decode_srgb8_alpha(word), static_cast<float>(c) / 255);
  }
  EXPECT_NEAR(srgb_to_linear(linear_to_srgb(0.18f)), 0.18f, 1e-6f);
  EXPECT_NEAR(linear_to_srgb(0.0031308f), 0.04045f, 1e-6f);
}

TEST(HdrCodes, Rgb9e5CanonicalWordsReencodeToThemselves) {
  // A word is canonical when its exponent is the one the encoder picks: the largest mantissa
  // uses the 9th bit (>= 256), or the exponent is 0.
  for (std::uint32_t e = 0; e < 32; ++e) {
    for (std::uint32_t m = 0; m < 512; ++m) {
      if (e != 0 && m < 256) continue;
      const std::uint32_t others[3][2] = {{m / 3, m / 7}, {m, m / 2}, {0, m}};
      for (const auto& o : others) {
        const std::uint32_t word = m | (o[0] << 9) | (o[1] << 18) | (e << 27);
        ASSERT_EQ(encode_rgb9e5(decode_rgb9e5(word)), word) << std::hex << word;
      }
    }
  }
  // The exponent bump: 511.5 quanta rounds to 512 and moves up one exponent.
  EXPECT_EQ(encode_rgb9e5(Vec3{511.5f * 0x1p-16f, 0, 0}) >> 27, 9u);
  EXPECT_EQ(decode_rgb9e5(encode_rgb9e5(Vec3{511.5f * 0x1p-16f, 0, 0})).x, 256 * 0x1p-15f);
  EXPECT_EQ(encode_rgb9e5(Vec3{0x1p-25f, 0, 0}), 0u);  // a tie goes to even (0), not up
  EXPECT_EQ(decode_rgb9e5(encode_rgb9e5(Vec3{1e9f, 2.0f, -3.0f})), (Vec3{kRgb9e5Max, 0.0f, 0.0f}));
}

TEST(HdrCodes, RgbmCanonicalWordsReencodeToThemselves) {
  // Canonical: the multiplier is the smallest that reaches the largest code, and that code is
  // at or above the previous multiplier's top (where the encoder puts it).
  for (int gamma = 0; gamma < 2; ++gamma) {
    for (std::uint32_t m = 1; m < 256; ++m) {
      // The smallest top code that m - 1 cannot reach: top * m > 255 * (m - 1).
      const std::uint32_t lowest_top = 255 * (m - 1) / m + 1;
      for (std::uint32_t top : {255u, lowest_top, (lowest_top + 255) / 2}) {
        const std::uint32_t word = top | ((top / 2) << 8) | ((top / 5) << 16) | (m << 24);
        const Vec3 c = gamma ? decode_rgbm_gamma(word) : decode_rgbm(word);
        const std::uint32_t again = gamma ? encode_rgbm_gamma(c) : encode_rgbm(c);
        ASSERT_EQ(again, word) << std::hex << again << " " << word << std::dec << " gamma " << gamma << " m " << m
                               << " top " << top;
      }
    }
  }
  EXPECT_EQ(encode_rgbm(Vec3{}), 1u << 24);  // black keeps multiplier 1
  EXPECT_EQ(decode_rgbm(encode_rgbm(Vec3{12, 3, 0}), 6.0f).x, 6.0f);
  EXPECT_NEAR(decode_rgbm(encode_rgbm(Vec3{12, 3, 0}, 16.0f), 16.0f).x, 12.0f, 12.0f / 255);
}

// For the Luv formats: the decoded colour of a word with an in-gamut chroma code re-encodes to
// the same word.
template <class Enc, class Dec>
void expect_luv_words_reencode(Enc enc, Dec dec,
                               std::uint32_t (*make)(std::uint32_t l, std::uint32_t uc, std::uint32_t vc),
                               std::uint32_t l_max) {
  std::size_t checked = 0;
  for (std::uint32_t uc = 0; uc < 256; uc += 5) {
    for (std::uint32_t vc = 0; vc < 256; vc += 3) {
      for (std::uint32_t l = 1; l <= l_max; l += l_max / 97 + 1) {
        const std::uint32_t word = make(l, uc, vc);
        const Vec3 c = dec(word);
        if (!(c.x > 0 && c.y > 0 && c.z > 0)) break;  // chroma outside the gamut (clamped)
        ASSERT_EQ(enc(c), word) << std::hex << enc(c) << " " << word << " " << c.x << " " << c.y << " " << c.z;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 5000u);
}

TEST(HdrCodes, LuvWordsReencodeToThemselves) {
  expect_luv_words_reencode(
      [](const Vec3& c) { return encode_logluv(c); }, [](std::uint32_t w) { return decode_logluv(w); },
      [](std::uint32_t l, std::uint32_t u, std::uint32_t v) { return u | v << 8 | (l >> 8) << 16 | (l & 255) << 24; },
      65535);
  expect_luv_words_reencode(
      [](const Vec3& c) { return encode_ps3luv(c); }, [](std::uint32_t w) { return decode_ps3luv(w); },
      [](std::uint32_t l, std::uint32_t u, std::uint32_t v) { return u | v << 8 | (l >> 8) << 16 | (l & 255) << 24; },
      65535);
  expect_luv_words_reencode(
      [](const Vec3& c) { return encode_ward_logluv(c); }, [](std::uint32_t w) { return decode_ward_logluv(w); },
      [](std::uint32_t l, std::uint32_t u, std::uint32_t v) { return l << 16 | u << 8 | v; }, 32767);
  // Every luminance code of a grey, exhaustively.
  const Vec3 white = decode_logluv(encode_logluv(Vec3{1, 1, 1}));
  const std::uint32_t chroma = encode_logluv(white) & 0xffffu;
  for (std::uint32_t l = 1; l < 65536; ++l) {
    const std::uint32_t word = chroma | (l >> 8) << 16 | (l & 255) << 24;
    ASSERT_EQ(encode_logluv(decode_logluv(word)), word) << l;
    ASSERT_EQ(encode_ps3luv(decode_ps3luv(word)), word) << l;
  }
  const std::uint32_t ward_chroma = encode_ward_logluv(Vec3{1, 1, 1}) & 0xffffu;
  for (std::uint32_t le = 1; le < 32768; ++le) {
    ASSERT_EQ(encode_ward_logluv(decode_ward_logluv(le << 16 | ward_chroma)), le << 16 | ward_chroma) << le;
  }
  // Greys stay grey: the chroma grid passes through the D65 white (LogLuv and PS3Luv).
  for (float y : {1e-6f, 0.18f, 1.0f, 40.0f}) {
    for (const Vec3& c : {decode_logluv(encode_logluv(Vec3{y, y, y})), decode_ps3luv(encode_ps3luv(Vec3{y, y, y}))}) {
      EXPECT_NEAR(c.x / c.y, 1.0f, 2e-5f) << y;
      EXPECT_NEAR(c.z / c.y, 1.0f, 2e-5f) << y;
    }
  }
  // Black, and the sign bit of Ward's format.
  EXPECT_EQ(decode_logluv(encode_logluv(Vec3{})), Vec3{});
  EXPECT_EQ(encode_logluv(Vec3{}) >> 16, 0u);
  EXPECT_LT(decode_ward_logluv(encode_ward_logluv(Vec3{1, 1, 1}) | 0x80000000u).y, -0.99f);
  EXPECT_EQ(encode_ward_logluv(Vec3{-1, -1, -1}) >> 31, 0u);
}

TEST(HdrCodes, RgbeCanonicalWordsReencodeAndDecodeAtBinCentres) {
  for (std::uint32_t e = 23; e < 256; e += 1) {  // E = 22 only from 1e-32 up
    for (std::uint32_t m = 128; m < 256; m += 9) {
      const std::uint32_t word = m | ((m / 2) << 8) | ((m / 3) << 16) | (e << 24);
      ASSERT_EQ(encode_rgbe(decode_rgbe(word)), word) << std::hex << word;
    }
  }
  // (m + 0.5) * 2^(E - 136): 1.0 is stored as m = 128, E = 129 and decodes to 128.5 / 128.
  EXPECT_EQ(encode_rgbe(Vec3{1, 0, 0}), 128u | 129u << 24);
  EXPECT_EQ(decode_rgbe(128u | 129u << 24), (Vec3{128.5f / 128, 0.5f / 128, 0.5f / 128}));
  EXPECT_EQ(encode_rgbe(Vec3{1e-33f, 1e-33f, 1e-33f}), 0u);
  EXPECT_EQ(decode_rgbe(0x00ffffffu), Vec3{});
  // The smallest exponent decodes exactly, into float denormals.
  EXPECT_EQ(decode_rgbe(255u | 1u << 24).x, 255.5f * std::ldexp(1.0f, -135));
}

TEST(HdrCodes, HalfBatchKeepsNanPayloadsLikeTheScalarReference) {
  std::vector<float> in;
  for (std::uint32_t payload : {1u, 2u, 0x1000u, 0x2000u, 0x3fffffu, 0x400000u, 0x7fffffu}) {
    in.push_back(std::bit_cast<float>(0x7f800000u | payload));
    in.push_back(std::bit_cast<float>(0xff800000u | payload));
  }
  while (in.size() % 8 != 3) in.push_back(static_cast<float>(in.size()));
  for_both_paths([&](KernelChoice kernels) {
    std::vector<std::uint16_t> h(in.size());
    float_to_half_batch(in, h, kernels);
    std::vector<float> back(in.size());
    half_to_float_batch(h, back, kernels);
    for (std::size_t i = 0; i < in.size(); ++i) {
      ASSERT_EQ(h[i], float_to_half(in[i])) << i;
      ASSERT_EQ(bits(back[i]), bits(half_to_float(h[i]))) << i;
    }
  });
  EXPECT_EQ(float_to_half(std::bit_cast<float>(0x7f800001u)), 0x7c01);
  EXPECT_EQ(bits(half_to_float(0x7c01)), 0x7f802000u);
}

}  // namespace
}  // namespace probekit
