// A headless OpenGL 4.5 core context: EGL on Mesa's surfaceless platform
// (EGL_MESA_platform_surfaceless), rendering only into framebuffer objects. On a machine
// without a GPU this is Mesa's llvmpipe; with a GPU driver that offers the same platform, the
// same binary uses it. GL and EGL functions are loaded by libepoxy.
//
// What a caller gets
//  - GlContext::create_headless() returns the context, current on the calling thread, or an
//    Error of kind unsupported that says what is missing and what the machine has: no EGL
//    library, no surfaceless platform, or no OpenGL 4.5 core profile (then the message quotes
//    the GL_VERSION and GL_RENDERER of the best context EGL could make) and how to install Mesa.
//  - info(): GL_RENDERER, GL_VERSION, GL_VENDOR and GL_SHADING_LANGUAGE_VERSION, for every
//    report that gives a figure measured on this context.
//  - Debug output (KHR_debug, core in 4.3): with ContextOptions::debug (on by default in builds
//    without NDEBUG, and wherever PROBEKIT_ENABLE_ASSERTS is defined) the context is a debug
//    context and every driver message goes to ContextOptions::on_debug_message, or, without a
//    callback, into a bounded list that take_debug_messages() empties.
//
// Thread safety: a context is current on one thread at a time (make_current()); everything in
// probekit::render that touches GL expects the context it was created with to be current.
// Several contexts may exist in one process; the EGL display is shared and closed with the last.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"

namespace probekit::render {

// The strings a report quotes to say what a figure was measured on.
struct GlInfo {
  std::string renderer;        // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string version;         // GL_VERSION, e.g. "4.5 (Core Profile) Mesa 22.3.6"
  std::string vendor;          // GL_VENDOR
  std::string glsl_version;    // GL_SHADING_LANGUAGE_VERSION
  bool timer_queries = false;  // GL_TIMESTAMP queries give results (GL_QUERY_COUNTER_BITS > 0)

  // "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6"
  std::string summary() const;
};

// The strings and capabilities of the context current on this thread (whoever made it: EGL
// here, GLFW for a window).
GlInfo current_gl_info();

enum class DebugSeverity { notification, low, medium, high };

// One KHR_debug message.
struct DebugMessage {
  DebugSeverity severity = DebugSeverity::notification;
  std::string source;  // "api", "shader compiler", "window system", "third party", "application", "other"
  std::string type;    // "error", "deprecated", "undefined behaviour", "portability", "performance", "other", ...
  std::uint32_t id = 0;
  std::string text;
};

#if !defined(NDEBUG) || defined(PROBEKIT_ENABLE_ASSERTS)
inline constexpr bool kDebugContextByDefault = true;
#else
inline constexpr bool kDebugContextByDefault = false;
#endif

struct ContextOptions {
  bool debug = kDebugContextByDefault;
  // Called on the thread that issued the GL call, synchronously (GL_DEBUG_OUTPUT_SYNCHRONOUS),
  // so a message can be traced to its call. Empty: messages are kept for take_debug_messages().
  std::function<void(const DebugMessage&)> on_debug_message;
  // Messages kept without a callback; older ones are dropped and counted.
  std::size_t max_kept_messages = 256;
};

class GlContext {
 public:
  // Creates the context and makes it current on this thread. Errors: unsupported (what is
  // missing, what the machine has, how to install Mesa).
  static Result<GlContext> create_headless(const ContextOptions& options = {});

  GlContext(GlContext&&) noexcept;
  GlContext& operator=(GlContext&&) noexcept;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;
  ~GlContext();

  const GlInfo& info() const;
  bool debug() const;
  // Makes this context current on the calling thread (after another context was).
  Status make_current() const;
  // The messages kept so far (none when a callback was given), oldest first; empties the list.
  std::vector<DebugMessage> take_debug_messages();
  std::size_t dropped_debug_messages() const;

  struct State;  // EGL handles and the debug sink; stable in memory for the driver's callback

 private:
  explicit GlContext(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// The text of Mesa's install hint used by the errors above, for callers that print their own.
inline constexpr const char* kMesaInstallHint =
    "install Mesa's EGL and GL drivers (Debian/Ubuntu: apt-get install libegl-mesa0 libgl1-mesa-dri), "
    "which give OpenGL 4.5 core through llvmpipe without a GPU";

}  // namespace probekit::render
