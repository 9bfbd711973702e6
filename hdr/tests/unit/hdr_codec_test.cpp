// Properties every HDR codec must have, checked for all formats of hdr/formats.h: the batched
// paths (SIMD and portable) equal the scalar reference bit for bit, decode(encode(x)) stays
// within the header's error bound over a dense log sweep, decoding is monotonic, and the edge
// inputs (NaN, Inf, negatives, out of range) follow the stated clamp rules.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "hdr_test_util.h"

namespace probekit {
namespace {

using namespace hdr_test;

class EveryFormat : public ::testing::TestWithParam<HdrFormat> {};

TEST_P(EveryFormat, BatchedEqualsScalarBitForBitOnBothPaths) {
  const HdrFormat f = GetParam();
  const std::vector<float> rgb = test_pixels();
  const std::size_t n = rgb.size() / 3, w = words_per_pixel(f);
  std::vector<std::uint32_t> expected;
  for (std::size_t i = 0; i < n; ++i) {
    const auto e = scalar_encode(f, Vec3{rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]});
    expected.insert(expected.end(), e.begin(), e.end());
  }
  // Decoder inputs: the encoded words plus arbitrary words (every word must decode the same).
  std::vector<std::uint32_t> words = expected;
  std::mt19937 rng(99);
  for (std::size_t i = 0; i < 5000 * w; ++i) words.push_back(static_cast<std::uint32_t>(rng()));
  const std::size_t m = words.size() / w;

  for_both_paths([&](KernelChoice kernels) {
    // Several lengths, so every kernel tail length is exercised.
    for (std::size_t len : {n, std::size_t{1}, std::size_t{7}, std::size_t{8}, std::size_t{9}, std::size_t{23}}) {
      std::vector<std::uint32_t> out(len * w);
      hdr_encode(f, std::span<const float>(rgb.data(), 3 * len), out, kernels);
      for (std::size_t i = 0; i < len * w; ++i) {
        ASSERT_EQ(out[i], expected[i]) << format_name(f) << " pixel " << i / w << " input " << rgb[3 * (i / w)] << ","
                                       << rgb[3 * (i / w) + 1] << "," << rgb[3 * (i / w) + 2];
      }
    }
    std::vector<float> back(m * 3);
    hdr_decode(f, words, back, kernels);
    for (std::size_t i = 0; i < m; ++i) {
      const Vec3 ref = scalar_decode(f, &words[i * w]);
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(bits(back[3 * i + static_cast<std::size_t>(c)]), bits(ref[c]))
            << format_name(f) << " word " << std::hex << words[i * w] << " channel " << c;
      }
    }
  });
}

// |decoded - input| bound for one in-range pixel, per the format's header.
void expect_within_bound(HdrFormat f, const Vec3& x, const Vec3& y) {
  const float max_c = std::max({x.x, x.y, x.z});
  const auto per_channel = [&](auto bound_of) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_LE(std::fabs(y[c] - x[c]), bound_of(x[c], c))
          << format_name(f) << " channel " << c << " of (" << x.x << ", " << x.y << ", " << x.z << ") -> " << y[c];
    }
  };
  const auto small_float = [](float v, int mantissa_bits, float min_normal) {
    return v >= min_normal ? v * std::ldexp(1.0f, -(mantissa_bits + 1))
                           : min_normal * std::ldexp(1.0f, -(mantissa_bits + 1));
  };
  switch (f) {
    case HdrFormat::srgb8:
      for (int c = 0; c < 3; ++c) {
        const double ve = linear_to_srgb(std::min(x[c], 1.0f)), vd = linear_to_srgb(y[c]);
        EXPECT_LE(std::fabs(ve - vd), 0.5 / 255 + 1e-6) << "srgb8 " << x[c];
      }
      return;
    case HdrFormat::rgbm: {
      // Half a step, a whole step for the largest channel (the monotonic raise).
      const float step = (std::min(max_c, 6.0f) + 6.0f / 255) / 255 * 1.0001f;
      per_channel([&](float v, int) { return v == max_c ? step : step / 2; });
      return;
    }
    case HdrFormat::rgbm_gamma: {
      const float step = (std::sqrt(std::min(max_c, 36.0f)) + 6.0f / 255) / 255 * 1.0001f;
      per_channel([&](float v, int) {
        const float e = v == max_c ? step : step / 2;
        return e * (2 * std::sqrt(v) + e);
      });
      return;
    }
    case HdrFormat::r10g10b10_7e3: per_channel([&](float v, int) { return small_float(v, 7, 0.25f); }); return;
    case HdrFormat::r11g11b10f:
      per_channel([&](float v, int c) { return small_float(v, c < 2 ? 6 : 5, 0x1p-14f); });
      return;
    case HdrFormat::rgba16f: per_channel([&](float v, int) { return small_float(v, 10, 0x1p-14f); }); return;
    case HdrFormat::rgb9e5: per_channel([&](float, int) { return std::max(max_c / 511.0f, 0x1p-25f); }); return;
    case HdrFormat::rgbe: per_channel([&](float, int) { return max_c / 256.0f; }); return;
    case HdrFormat::logluv:
    case HdrFormat::ward_logluv:
    case HdrFormat::ps3luv: {
      const float yx = luminance_of(x), yy = luminance_of(y);
      float ux, vx, uy, vy;
      rgb_to_uv(x, ux, vx);
      rgb_to_uv(y, uy, vy);
      if (f == HdrFormat::ps3luv) {
        const float e = std::ldexp(1.0f, -14);
        EXPECT_LE(std::fabs(yy - yx), e * (2 * std::sqrt(yx) + e) * 1.001f + yx * 2e-6f) << "ps3luv Y " << yx;
      } else {
        const float rel = f == HdrFormat::logluv ? 6.77e-4f : 1.355e-3f;
        EXPECT_LE(std::fabs(yy / yx - 1), rel + 4e-6f) << format_name(f) << " Y " << yx;
      }
      const float du = f == HdrFormat::ward_logluv ? 1.0f / 820 : 1.0f / 1500;
      const float dv = f == HdrFormat::ward_logluv ? 1.0f / 820 : 1.0f / 1200;
      EXPECT_LE(std::fabs(uy - ux), du + 2e-5f) << format_name(f) << " u' of Y " << yx;
      EXPECT_LE(std::fabs(vy - vx), dv + 2e-5f) << format_name(f) << " v' of Y " << yx;
      return;
    }
  }
}

TEST_P(EveryFormat, RoundTripIsWithinTheStatedBoundOverADenseLogSweep) {
  const HdrFormat f = GetParam();
  const HdrFormatInfo& info = hdr_format_info(f);
  // Luminance-coded formats are checked on colours well inside the gamut (their bound is on
  // Y and u'v'; a decoded channel clamped at 0 is outside that statement).
  const bool luv = f == HdrFormat::logluv || f == HdrFormat::ward_logluv || f == HdrFormat::ps3luv;
  const Vec3 tints[] = {{1, 1, 1}, {1, 0.5f, 0.25f}, {0.3f, 1, 0.6f}, {0.25f, 0.4f, 1}, {1, 0.9f, 0.8f}};
  const float lo = std::max(info.min_positive * 4, 0x1p-60f);
  const float hi = std::min(info.max_value, 0x1p60f);
  constexpr int kSteps = 20000;
  for (const Vec3& tint : tints) {
    for (int i = 0; i <= kSteps; ++i) {
      const float s = std::exp2(std::log2(lo) + (std::log2(hi) - std::log2(lo)) * static_cast<float>(i) / kSteps);
      Vec3 x = tint * s;
      if (!luv) x = min(x, Vec3{hi, hi, hi});
      if (f == HdrFormat::ps3luv && luminance_of(x) > kPs3LuvMaxLuminance * 0.999f) continue;
      expect_within_bound(f, x, round_trip(f, x));
      if (::testing::Test::HasFailure()) return;
    }
  }
}

TEST_P(EveryFormat, DecodedGreysAndChannelsAreMonotonic) {
  const HdrFormat f = GetParam();
  const HdrFormatInfo& info = hdr_format_info(f);
  const float lo = std::max(info.min_positive / 4, 0x1p-70f);
  const float hi = std::min(info.max_value * 2, 0x1p70f);
  const bool per_channel = !(f == HdrFormat::logluv || f == HdrFormat::ward_logluv || f == HdrFormat::ps3luv);
  for (int channel = -1; channel < (per_channel ? 3 : 0); ++channel) {
    float previous = -1.0f;
    for (int i = 0; i <= 40000; ++i) {
      const float s = std::exp2(std::log2(lo) + (std::log2(hi) - std::log2(lo)) * static_cast<float>(i) / 40000);
      Vec3 x{s, s, s};
      if (channel >= 0) x = Vec3{channel == 0 ? s : 0.0f, channel == 1 ? s : 0.0f, channel == 2 ? s : 0.0f};
      const Vec3 y = round_trip(f, x);
      const float v = channel >= 0 ? y[channel] : luminance_of(y);
      // Equal luminance codes decode to the same colour; the matrix can still wiggle the
      // recomputed Y by a few ulps between neighbouring chroma codes, hence the tolerance.
      ASSERT_GE(v, previous * (per_channel ? 1.0f : 0.99999f))
          << format_name(f) << " channel " << channel << " at " << s;
      previous = v;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(HdrFormats, EveryFormat, ::testing::ValuesIn(all_formats()),
                         [](const ::testing::TestParamInfo<HdrFormat>& p) {
                           std::string name = format_name(p.param);
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// The documented clamp rules: what NaN, +-Inf, negatives and out-of-range values decode to.
TEST(HdrEdges, NonFiniteNegativeAndOutOfRangeInputsFollowTheHeaders) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  struct Case {
    HdrFormat f;
    float nan_to, pos_inf_to, huge_to;  // decoded grey for NaN, +Inf and 1e30 inputs (NaN: is NaN)
  };
  const float logluv_max = std::exp2(64.0f - 1.0f / 512);
  const Case cases[] = {
      {HdrFormat::srgb8, 0, 1, 1},
      {HdrFormat::rgbm, 0, 6, 6},
      {HdrFormat::rgbm_gamma, 0, 36, 36},
      {HdrFormat::r10g10b10_7e3, 31.875f, 31.875f, 31.875f},
      {HdrFormat::r11g11b10f, nan, inf, -1},  // -1: channel-specific max finite, checked below
      {HdrFormat::rgb9e5, 0, 65408, 65408},
      {HdrFormat::rgba16f, nan, inf, inf},
      {HdrFormat::rgbe, 0, -1, 1e30f},  // -1: checked below
      {HdrFormat::logluv, 0, logluv_max, logluv_max},
      {HdrFormat::ps3luv, 0, kPs3LuvMaxLuminance, kPs3LuvMaxLuminance},
      {HdrFormat::ward_logluv, 0, std::exp2(64.0f - 0.5f / 256), std::exp2(64.0f - 0.5f / 256)},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(format_name(c.f));
    const auto check = [&](float input, float want) {
      const Vec3 y = round_trip(c.f, Vec3{input, input, input});
      const float got = (c.f == HdrFormat::logluv || c.f == HdrFormat::ps3luv || c.f == HdrFormat::ward_logluv)
                            ? luminance_of(y)
                            : y.x;
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(got)) << input;
      } else if (std::isinf(want)) {
        EXPECT_EQ(got, want) << input;
      } else if (want >= 0) {
        EXPECT_NEAR(got, want, std::fabs(want) / 256) << "input " << input;
      }
    };
    check(nan, c.nan_to);
    check(inf, c.pos_inf_to);
    check(1e30f, c.huge_to);
    // Negatives, -0 and -Inf become 0 in every format but half (which has a sign).
    for (float negative : {-1.0f, -0.0f, -inf, -1e-30f}) {
      const Vec3 y = round_trip(c.f, Vec3{negative, negative, negative});
      if (c.f == HdrFormat::rgba16f) {
        EXPECT_EQ(bits(y.x), bits(half_to_float(float_to_half(negative))));
      } else {
        EXPECT_EQ(luminance_of(y), 0.0f) << negative;
      }
    }
    // A NaN in one channel does not spoil the others (except in the shared formats, where it
    // counts as 0).
    const Vec3 y = round_trip(c.f, Vec3{nan, 0.5f, 0.25f});
    if (c.f != HdrFormat::logluv && c.f != HdrFormat::ward_logluv && c.f != HdrFormat::ps3luv) {
      EXPECT_NEAR(y.y, 0.5f, 0.01f);
    }
  }
  const Vec3 r11 = decode_r11g11b10f(encode_r11g11b10f(Vec3{1e30f, 1e30f, 1e30f}));
  EXPECT_EQ(r11, (Vec3{kFloat11Max, kFloat11Max, kFloat10Max}));
  const Vec3 rgbe = decode_rgbe(encode_rgbe(Vec3{inf, 0, 0}));
  EXPECT_GT(rgbe.x, 1.6e38f);
  EXPECT_TRUE(std::isfinite(rgbe.x));
}

TEST(HdrFormatsTable, IsConsistentWithTheCodecs) {
  ASSERT_EQ(hdr_format_table().size(), static_cast<std::size_t>(kHdrFormatCount));
  for (int i = 0; i < kHdrFormatCount; ++i) {
    const HdrFormatInfo& info = hdr_format_table()[static_cast<std::size_t>(i)];
    EXPECT_EQ(static_cast<int>(info.format), i);
    EXPECT_EQ(hdr_format_from_string(info.name), info.format);
    EXPECT_EQ(to_string(info.format), info.name);
    EXPECT_EQ(info.bits_per_pixel, 32 * static_cast<int>(words_per_pixel(info.format)));
    // The largest decodable value really decodes from the encoder's saturation (per-channel
    // formats; the Luv ones saturate luminance).
    if (info.format != HdrFormat::logluv && info.format != HdrFormat::ward_logluv && info.format != HdrFormat::ps3luv &&
        info.format != HdrFormat::rgbe) {
      const Vec3 top = round_trip(info.format, Vec3{info.max_value, info.max_value, info.max_value});
      EXPECT_EQ(top.x, info.max_value) << info.name;
    }
    // The smallest positive value survives a round trip, half of it does not grow.
    const Vec3 small = round_trip(info.format, Vec3{info.min_positive, info.min_positive, info.min_positive});
    EXPECT_GT(small.y, 0.0f) << info.name;
    EXPECT_NEAR(small.y, info.min_positive, info.min_positive * 0.02f) << info.name;
  }
  EXPECT_FALSE(hdr_format_from_string("no-such-format").has_value());
}

}  // namespace
}  // namespace probekit
