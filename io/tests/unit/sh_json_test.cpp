// The SH coefficients JSON: round trip, the oracle layout, and malformed documents.
#include "probekit/io/sh_json.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probekit/testing/shared_data.h"

namespace probekit::io {
namespace {

ShDocument sample_document() {
  ShDocument doc;
  for (std::size_t k = 0; k < 27; ++k)
    doc.coefficients[k] = 0.1 * static_cast<double>(k) - 1.3 + 1e-12 * static_cast<double>(k);
  doc.window = "hann";
  ShSourceInfo source;
  source.file = "dir/sky \"quoted\".exr";
  source.format = "OpenEXR";
  source.layout = "cube";
  source.source_layout = "openexr_cube";
  source.width = 64;
  source.height = 384;
  source.face_size = 64;
  source.nan_channel_values = 2;
  source.inf_channel_values = 3;
  source.negative_channel_values = 4;
  source.max_channel_value = 1657.25;
  doc.source = source;
  return doc;
}

TEST(ShJson, RoundTripKeepsEveryDoubleAndField) {
  const ShDocument doc = sample_document();
  const std::string text = sh_document_to_json(doc);
  EXPECT_EQ(text.rfind("{\n  \"format\": \"probekit.sh\",\n  \"version\": 1,", 0), 0u) << text;
  Result<ShDocument> back = parse_sh_document(text, "<test>");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(back->coefficients, doc.coefficients);
  EXPECT_EQ(back->window, "hann");
  ASSERT_TRUE(back->source.has_value());
  EXPECT_EQ(back->source->file, doc.source->file);
  EXPECT_EQ(back->source->face_size, 64);
  EXPECT_EQ(back->source->nan_channel_values, 2u);
  EXPECT_EQ(back->source->inf_channel_values, 3u);
  EXPECT_EQ(back->source->negative_channel_values, 4u);
  EXPECT_EQ(back->source->max_channel_value, 1657.25);
  // The coefficients are 9 x [R, G, B] in index order.
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["sh_radiance_rgb"][2][1].get<double>(), doc.coefficients[9 + 2]);
}

TEST(ShJson, ToRadianceShIsChannelMajor) {
  const RadianceSh sh = sample_document().to_radiance_sh();
  EXPECT_EQ(sh.g()[2], static_cast<float>(sample_document().coefficients[11]));
  EXPECT_EQ(sh.b()[8], static_cast<float>(sample_document().coefficients[26]));
}

TEST(ShJson, ReadsTheOracleLayout) {
  // An oracle file carries sh_radiance_rgb and no "format".
  const std::string text =
      R"({"image": "x.hdr", "sh_radiance_rgb": [[1,2,3],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[4,5,6.5]], "layout": "latlong"})";
  Result<ShDocument> doc = parse_sh_document(text, "oracle.json");
  ASSERT_TRUE(doc.ok()) << doc.error().to_string();
  EXPECT_EQ(doc->coefficients[0], 1.0);
  EXPECT_EQ(doc->coefficients[9], 2.0);
  EXPECT_EQ(doc->coefficients[26], 6.5);
  ASSERT_TRUE(doc->source.has_value());
  EXPECT_EQ(doc->source->file, "x.hdr");
  EXPECT_EQ(doc->source->width, 0);
  EXPECT_EQ(doc->window, "none");
}

TEST(ShJson, MalformedDocumentsAreErrorsNamingTheField) {
  const std::string nine = R"([[1,2,3],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]])";
  struct Case {
    std::string text;
    std::string element;
  };
  const Case cases[] = {
      {"", ""},
      {"{", ""},
      {"[1, 2]", ""},
      {"{}", "sh_radiance_rgb"},
      {R"({"sh_radiance_rgb": [[1,2,3]]})", "sh_radiance_rgb"},
      {R"({"sh_radiance_rgb": [[1,2],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]})",
       "sh_radiance_rgb[0]"},
      {R"({"sh_radiance_rgb": [[1,2,3],[0,"x",0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]})",
       "sh_radiance_rgb[1]"},
      {R"({"sh_radiance_rgb": [[1,2,3],[0,0,0],[0,0,1e39],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,0]]})",
       "sh_radiance_rgb[2]"},
      {R"({"format": "something.else", "sh_radiance_rgb": )" + nine + "}", "format"},
      {R"({"format": "probekit.sh", "sh_radiance_rgb": )" + nine + "}", "version"},
      {R"({"format": "probekit.sh", "version": 2, "sh_radiance_rgb": )" + nine + "}", "version"},
      {R"({"window": 3, "sh_radiance_rgb": )" + nine + "}", "window"},
      {R"({"image": {"width": "wide"}, "sh_radiance_rgb": )" + nine + "}", "image"},
      {R"({"image": 42, "sh_radiance_rgb": )" + nine + "}", "image"},
  };
  for (const Case& c : cases) {
    Result<ShDocument> doc = parse_sh_document(c.text, "bad.json");
    ASSERT_FALSE(doc.ok()) << c.text;
    EXPECT_EQ(doc.error().file, "bad.json");
    EXPECT_EQ(doc.error().element, c.element) << c.text;
    // Only a version this reader does not know is unsupported; everything else is malformed.
    const bool newer = c.text.find(R"("version": 2)") != std::string::npos;
    EXPECT_EQ(doc.error().kind, newer ? ErrorKind::unsupported : ErrorKind::malformed) << c.text;
  }
}

TEST(ShJson, FileRoundTripAndErrors) {
  probekit::testing::ScratchDir dir("probekit-shjson");
  ASSERT_TRUE(write_sh_document(dir / "sh.json", sample_document()).ok());
  Result<ShDocument> back = read_sh_document(dir / "sh.json");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(back->coefficients, sample_document().coefficients);
  Result<ShDocument> missing = read_sh_document(dir / "none.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().file, (dir / "none.json").string());
  EXPECT_EQ(missing.error().kind, ErrorKind::io);
}

}  // namespace
}  // namespace probekit::io
