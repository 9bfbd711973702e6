// The render-target table (render/hdr_target.h): names are the runtime's, shader numbers the
// HdrFormat values, storage fits the encoding, and --target parsing lists the valid names.
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "probekit/render/hdr_target.h"

namespace probekit::render {
namespace {

TEST(HdrTargetTable, NamesAreTheRuntimeFormatsAndParseBack) {
  std::set<std::string_view> names;
  for (const HdrTarget& t : hdr_targets()) {
    EXPECT_EQ(t.name, to_string(t.format));
    EXPECT_EQ(t.shader_id, static_cast<int>(t.format)) << t.name;
    EXPECT_EQ(find_hdr_target(t.format), &t) << t.name;
    Result<HdrTarget> parsed = parse_hdr_target(t.name);
    ASSERT_TRUE(parsed.ok()) << t.name;
    EXPECT_EQ(parsed->format, t.format);
    names.insert(t.name);
  }
  EXPECT_EQ(names, (std::set<std::string_view>{"rgba16f", "r11g11b10f", "7e3", "rgbm", "rgbm-gamma", "logluv", "ps3luv",
                                               "srgb8"}));
  EXPECT_EQ(find_hdr_target(HdrFormat::rgb9e5), nullptr);
  EXPECT_EQ(find_hdr_target(HdrFormat::ward_logluv), nullptr);
  EXPECT_EQ(find_hdr_target(HdrFormat::rgbe), nullptr);
}

TEST(HdrTargetTable, StorageAndBehaviourFollowTheEncoding) {
  for (const HdrTarget& t : hdr_targets()) {
    const HdrFormatInfo& info = hdr_format_info(t.format);
    EXPECT_EQ(info.bits_per_pixel, t.format == HdrFormat::rgba16f ? 64 : 32) << t.name;
    // What GL blends and filters correctly here is what the runtime's table says the format
    // supports natively, except 7e3, whose codes sit in a UNORM target instead of the Xbox
    // 360's native format.
    const bool native_blend = info.alpha_blending == Support::yes && t.format != HdrFormat::r10g10b10_7e3;
    const bool native_filter = info.bilinear_filtering == Support::yes && t.format != HdrFormat::r10g10b10_7e3;
    EXPECT_EQ(t.blends, native_blend) << t.name;
    EXPECT_EQ(t.filters, native_filter) << t.name;
  }
  EXPECT_EQ(find_hdr_target(HdrFormat::r10g10b10_7e3)->storage, TargetFormat::rgb10_a2);
  EXPECT_EQ(find_hdr_target(HdrFormat::logluv)->storage, TargetFormat::rgba8);
  EXPECT_EQ(find_hdr_target(HdrFormat::r11g11b10f)->storage, TargetFormat::r11g11b10f);
  EXPECT_EQ(find_hdr_target(HdrFormat::srgb8)->storage, TargetFormat::srgb8_alpha8);
}

TEST(HdrTargetTable, AnUnknownNameListsTheValidOnes) {
  Result<HdrTarget> bad = parse_hdr_target("rgb16");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().kind, ErrorKind::invalid_argument);
  EXPECT_EQ(bad.error().message,
            "'rgb16' is not a format name (valid: rgba16f, r11g11b10f, 7e3, rgbm, rgbm-gamma, logluv, ps3luv, srgb8)");
  Result<HdrTarget> not_target = parse_hdr_target("rgb9e5");
  ASSERT_FALSE(not_target.ok());
  EXPECT_NE(not_target.error().message.find("'rgb9e5' is not a render-target format"), std::string::npos);
  EXPECT_FALSE(parse_hdr_target("RGBM").ok());  // case-sensitive, as hdr_format_from_string
}

}  // namespace
}  // namespace probekit::render
