// Data URIs, percent-decoding and the relative-path policy of uri.h.
#include "probekit/scene/uri.h"

#include <gtest/gtest.h>

namespace probekit::scene {
namespace {

std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

TEST(DataUri, DecodesBase64WithAndWithoutPadding) {
  auto a = decode_data_uri("data:application/octet-stream;base64,aGVsbG8=");
  ASSERT_TRUE(a.ok()) << a.error().to_string();
  EXPECT_EQ(a->bytes, bytes("hello"));
  EXPECT_EQ(a->media_type, "application/octet-stream");
  auto b = decode_data_uri("data:image/png;base64,aGVsbG8");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->bytes, bytes("hello"));
  EXPECT_EQ(b->media_type, "image/png");
  auto c = decode_data_uri("DATA:;BASE64,aGk=");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->bytes, bytes("hi"));
  EXPECT_EQ(c->media_type, "");
}

TEST(DataUri, DecodesPercentEncodedPayloads) {
  auto a = decode_data_uri("data:text/plain;charset=utf-8,a%20b%ff");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->media_type, "text/plain");
  EXPECT_EQ(a->bytes, (std::vector<std::uint8_t>{'a', ' ', 'b', 0xFF}));
}

TEST(DataUri, SizeMatchesDecodeWithoutAllocating) {
  for (const char* uri :
       {"data:;base64,", "data:;base64,QQ==", "data:;base64,QUI=", "data:;base64,QUJD", "data:,x%41y"}) {
    auto size = data_uri_payload_size(uri);
    auto data = decode_data_uri(uri);
    ASSERT_TRUE(size.ok() && data.ok()) << uri;
    EXPECT_EQ(*size, data->bytes.size()) << uri;
  }
}

TEST(DataUri, RejectsMalformedPayloads) {
  EXPECT_FALSE(decode_data_uri("data:;base64,QUJ!").ok());              // invalid character
  EXPECT_FALSE(decode_data_uri("data:;base64,Q").ok());                 // dangling character
  EXPECT_FALSE(decode_data_uri("data:;base64,QQ=A").ok());              // padding in the middle
  EXPECT_FALSE(decode_data_uri("data:;base64,QUJD=").ok());             // padding after a full group
  EXPECT_FALSE(decode_data_uri("data:;base64,QU JD").ok());             // whitespace
  EXPECT_FALSE(decode_data_uri("data:application/octet-stream").ok());  // no comma
  EXPECT_FALSE(decode_data_uri("data:,%4").ok());                       // truncated escape
  EXPECT_FALSE(decode_data_uri("data:,%zz").ok());                      // bad escape
  EXPECT_FALSE(decode_data_uri("file.bin").ok());                       // not a data URI
  EXPECT_FALSE(data_uri_payload_size("data:;base64,QUJ!").ok());
}

TEST(PercentDecode, DecodesEscapesAndRefusesNul) {
  auto a = percent_decode("my%20file%2Bv2.bin");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(*a, "my file+v2.bin");
  EXPECT_EQ(*percent_decode("a+b"), "a+b");  // '+' is a plain character in paths
  EXPECT_FALSE(percent_decode("a%00b").ok());
  EXPECT_FALSE(percent_decode("a%").ok());
}

TEST(RelativePath, NormalisesSegments) {
  EXPECT_EQ(*relative_uri_to_path("a.bin"), "a.bin");
  EXPECT_EQ(*relative_uri_to_path("./textures/../textures/a%20b.png"), "textures/a b.png");
  EXPECT_EQ(*relative_uri_to_path("textures//a.png"), "textures/a.png");
  EXPECT_EQ(*relative_uri_to_path("a.png?version=2#frag"), "a.png");
}

TEST(RelativePath, RefusesEscapesUnlessAllowed) {
  auto escape = relative_uri_to_path("../shared/a.png");
  ASSERT_FALSE(escape.ok());
  EXPECT_NE(escape.error().message.find("outside"), std::string::npos);
  EXPECT_FALSE(relative_uri_to_path("a/../../b.png").ok());
  EXPECT_EQ(*relative_uri_to_path("../shared/a.png", true), "../shared/a.png");
  EXPECT_EQ(*relative_uri_to_path("x/../../../a.png", true), "../../a.png");
}

TEST(RelativePath, RefusesSchemesAbsolutePathsAndOddCharacters) {
  for (const char* uri : {"http://example.com/a.bin", "file:///etc/passwd", "C:/x.bin", "/etc/passwd",
                          "//host/share/a.bin", "%2Fetc%2Fpasswd"}) {
    auto r = relative_uri_to_path(uri);
    ASSERT_FALSE(r.ok()) << uri;
    EXPECT_EQ(r.error().kind, ErrorKind::unsupported) << uri << ": " << r.error().message;
  }
  EXPECT_FALSE(relative_uri_to_path("textures\\a.png").ok());
  EXPECT_FALSE(relative_uri_to_path(std::string("a\0b", 3)).ok());
  EXPECT_FALSE(relative_uri_to_path("").ok());
  EXPECT_FALSE(relative_uri_to_path("textures/..").ok());
  EXPECT_FALSE(relative_uri_to_path(".").ok());
  // A colon after the first '/' is part of a file name, not a scheme.
  EXPECT_EQ(*relative_uri_to_path("dir/a:b.png"), "dir/a:b.png");
}

}  // namespace
}  // namespace probekit::scene
