// The headless context: OpenGL 4.5 core through EGL surfaceless, its strings, debug output to
// the caller, and the error a machine without GL 4.5 gets.
#include "probekit/render/context.h"

#include <cstdlib>
#include <string>
#include <vector>

#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include "gl/gl_test_util.h"

namespace probekit::render {
namespace {

TEST(Context, IsOpenGl45CoreWithItsStrings) {
  PROBEKIT_REQUIRE_GL();
  const GlInfo& info = testing::shared_context()->info();
  ::testing::Test::RecordProperty("gl_renderer", info.renderer);
  ::testing::Test::RecordProperty("gl_version", info.version);
  std::printf("GL_RENDERER %s, GL_VERSION %s\n", info.renderer.c_str(), info.version.c_str());
  EXPECT_FALSE(info.renderer.empty());
  EXPECT_FALSE(info.vendor.empty());
  GLint major = 0, minor = 0, profile = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_GE(major * 10 + minor, 45) << info.version;
  EXPECT_NE(profile & GL_CONTEXT_CORE_PROFILE_BIT, 0) << info.version;
  EXPECT_EQ(info.summary(), info.renderer + ", OpenGL " + info.version);
  EXPECT_TRUE(testing::shared_context()->debug());
}

TEST(Context, DebugOutputReachesTheCallersCallback) {
  PROBEKIT_REQUIRE_GL();
  std::vector<DebugMessage> seen;
  ContextOptions options;
  options.debug = true;
  options.on_debug_message = [&](const DebugMessage& m) { seen.push_back(m); };
  Result<GlContext> second = GlContext::create_headless(options);
  ASSERT_TRUE(second.ok()) << second.error().to_string();
  const std::string text = "probekit test marker";
  glDebugMessageInsert(GL_DEBUG_SOURCE_APPLICATION, GL_DEBUG_TYPE_MARKER, 42, GL_DEBUG_SEVERITY_HIGH,
                       static_cast<GLsizei>(text.size()), text.c_str());
  glBindTexture(GL_TEXTURE_2D, 123456);  // not a texture name: a GL_INVALID_OPERATION error message
  ASSERT_GE(seen.size(), 2u);
  EXPECT_EQ(seen[0].text, text);
  EXPECT_EQ(seen[0].id, 42u);
  EXPECT_EQ(seen[0].source, "application");
  EXPECT_EQ(seen[0].severity, DebugSeverity::high);
  EXPECT_EQ(seen[1].type, "error");
  EXPECT_EQ(glGetError(), static_cast<GLenum>(GL_INVALID_OPERATION));
}

TEST(Context, DebugMessagesAreKeptWithoutACallback) {
  PROBEKIT_REQUIRE_GL();
  GlContext& context = *testing::shared_context();
  (void)context.take_debug_messages();
  glBindTexture(GL_TEXTURE_2D, 654321);
  (void)glGetError();
  const std::vector<DebugMessage> kept = context.take_debug_messages();
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].type, "error");
  EXPECT_TRUE(context.take_debug_messages().empty());
}

// Runs only under the ctest entry render.ContextFailure.GlVersionTooOld, which tells Mesa to
// offer OpenGL 3.3 at most (MESA_GL_VERSION_OVERRIDE=3.3).
TEST(ContextFailure, NamesTheGlVersionTheMachineHasAndHowToGetMesa) {
  if (std::getenv("PROBEKIT_TEST_EXPECT_NO_GL45") == nullptr) {
    GTEST_SKIP() << "run by the ctest entry render.ContextFailure.GlVersionTooOld (MESA_GL_VERSION_OVERRIDE=3.3)";
  }
  Result<GlContext> context = GlContext::create_headless();
  ASSERT_FALSE(context.ok()) << "a GL 4.5 context despite MESA_GL_VERSION_OVERRIDE=3.3";
  const Error& e = context.error();
  EXPECT_EQ(e.kind, ErrorKind::unsupported);
  EXPECT_NE(e.message.find("libegl-mesa0"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("libgl1-mesa-dri"), std::string::npos) << e.message;
  // With Mesa's EGL present, the message quotes the version it gives.
  if (e.message.find("4.5 core profile is not available") != std::string::npos) {
    EXPECT_NE(e.message.find("GL_VERSION '3.3"), std::string::npos) << e.message;
  }
  std::printf("%s\n", e.to_string().c_str());
}

}  // namespace
}  // namespace probekit::render
