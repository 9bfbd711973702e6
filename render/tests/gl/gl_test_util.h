// The GL tests' shared context: created once per test program, on the main thread, with a
// fixed llvmpipe thread count (LP_NUM_THREADS=2 unless the environment sets one; Mesa reads it
// when the display is first opened) and debug output kept for the tests to inspect.
#pragma once

#include <cstdlib>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "probekit/render/context.h"

namespace probekit::render::testing {

struct SharedContext {
  std::unique_ptr<GlContext> context;
  std::string error;  // why there is none
};

inline SharedContext& shared() {
  static SharedContext s = [] {
    SharedContext out;
    setenv("LP_NUM_THREADS", "2", 0);
    ContextOptions options;
    options.debug = true;
    Result<GlContext> created = GlContext::create_headless(options);
    if (created) {
      out.context = std::make_unique<GlContext>(std::move(*created));
    } else {
      out.error = created.error().to_string();
    }
    return out;
  }();
  return s;
}

// The context, current on this thread, or nullptr when the machine cannot give OpenGL 4.5 core.
inline GlContext* shared_context() {
  SharedContext& s = shared();
  if (s.context) (void)s.context->make_current();
  return s.context.get();
}

}  // namespace probekit::render::testing

// Skips the test when there is no GL 4.5 context, with the context's error as the reason.
#define PROBEKIT_REQUIRE_GL()                                                                        \
  do {                                                                                               \
    if (::probekit::render::testing::shared_context() == nullptr) {                                  \
      GTEST_SKIP() << "no OpenGL 4.5 core context: " << ::probekit::render::testing::shared().error; \
    }                                                                                                \
  } while (0)
