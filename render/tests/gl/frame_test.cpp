// The frame runs its passes in order, times each (CPU, and GPU timestamps where the driver has
// them), stops at the first pass that fails and passes its error on; targets are made by name.
#include "probekit/render/frame.h"

#include <string>
#include <vector>

#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include "gl/gl_test_util.h"

namespace probekit::render {
namespace {

// Clears its target to a colour; fails when asked to.
class ClearPass final : public Pass {
 public:
  ClearPass(std::string name, std::vector<std::string>* log, bool fail = false)
      : name_(std::move(name)), log_(log), fail_(fail) {}
  std::string name() const override { return name_; }
  Status run(TargetSet& targets) override {
    log_->push_back(name_);
    if (fail_) return Error{"", name_, "asked to fail", ErrorKind::internal};
    if (Status s = targets.ensure("colour", TargetFormat::rgba32f, {8, 4}); !s) return s;
    const Target* colours[] = {targets.find("colour")};
    Result<GlObject> fbo = make_framebuffer(colours, nullptr);
    if (!fbo) return fbo.error();
    const float value[4] = {0.25f, 0.5f, static_cast<float>(log_->size()), 1.0f};
    glClearNamedFramebufferfv(fbo->get(), GL_COLOR, 0, value);
    return Ok{};
  }

 private:
  std::string name_;
  std::vector<std::string>* log_;
  bool fail_;
};

TEST(Frame, RunsPassesInOrderAndTimesEach) {
  PROBEKIT_REQUIRE_GL();
  const bool timers = testing::shared_context()->info().timer_queries;
  std::vector<std::string> log;
  Frame frame(timers);
  frame.add(std::make_unique<ClearPass>("first", &log));
  frame.add(std::make_unique<ClearPass>("second", &log));
  TargetSet targets;
  Result<FrameTimings> t = frame.render(targets);
  ASSERT_TRUE(t.ok()) << t.error().to_string();
  EXPECT_EQ(log, (std::vector<std::string>{"first", "second"}));
  ASSERT_EQ(t->passes.size(), 2u);
  EXPECT_EQ(t->passes[1].name, "second");
  for (const PassTiming& p : t->passes) {
    EXPECT_GE(p.cpu_ms, 0.0);
    if (timers) {
      ASSERT_TRUE(p.gpu_ms.has_value()) << p.name;
      EXPECT_GE(*p.gpu_ms, 0.0);
      EXPECT_LE(*p.gpu_ms, t->cpu_ms);
    }
  }
  // The second pass cleared last: its blue channel is 2.
  const std::vector<float> px = read_rgba32f(*targets.find("colour"));
  ASSERT_EQ(px.size(), 8u * 4u * 4u);
  EXPECT_EQ(px[2], 2.0f);
  EXPECT_FALSE(targets.get("absent").ok());
  EXPECT_EQ(targets.get("absent").error().kind, ErrorKind::invalid_argument);
}

TEST(Frame, StopsAtTheFirstFailingPass) {
  PROBEKIT_REQUIRE_GL();
  std::vector<std::string> log;
  Frame frame(false);
  frame.add(std::make_unique<ClearPass>("ok", &log));
  frame.add(std::make_unique<ClearPass>("broken", &log, true));
  frame.add(std::make_unique<ClearPass>("never", &log));
  TargetSet targets;
  Result<FrameTimings> t = frame.render(targets);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().element, "broken");
  EXPECT_EQ(log, (std::vector<std::string>{"ok", "broken"}));
  EXPECT_FALSE(targets.ensure("bad", TargetFormat::rgba16f, {0, 4}).ok());
}

}  // namespace
}  // namespace probekit::render
