// A window with an OpenGL 4.5 core context (GLFW 3), for `probekit play`: the renderer draws
// into its own targets as it does headless, and present() copies the display target to the
// window. Keys are reported as they are pressed; the title carries the frame time.
//
// Needs a display (X11 or Wayland; Xvfb for tests). Errors of kind unsupported say what is
// missing: no display, or no OpenGL 4.5 core (with the version the machine has).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "probekit/render/context.h"
#include "probekit/render/targets.h"
#include "probekit/runtime/core/error.h"

namespace probekit::render {

class Window {
 public:
  // Opens the window and makes its context current on this thread.
  static Result<Window> open(const std::string& title, Extent size);
  Window(Window&&) noexcept;
  Window& operator=(Window&&) noexcept;
  ~Window();

  const GlInfo& info() const { return info_; }
  bool should_close() const;
  // Processes window events; returns the keys pressed since the last call, as GLFW key codes
  // (letters and digits are their upper-case ASCII codes; Escape is 256).
  std::vector<int> poll();
  // Copies `display` (an SRGB8_ALPHA8 target) to the window, scaled to its framebuffer, and
  // swaps buffers (vsync off, so the frame time is the renderer's).
  void present(const Target& display);
  void set_title(const std::string& title);
  Extent framebuffer_size() const;

 private:
  struct State;
  explicit Window(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
  GlInfo info_;
};

inline constexpr int kKeyEscape = 256;

}  // namespace probekit::render
