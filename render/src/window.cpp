// The GLFW window of `probekit play`.
#include "probekit/render/window.h"

#include <epoxy/gl.h>
#include <GLFW/glfw3.h>

#include <mutex>

namespace probekit::render {
namespace {

std::mutex g_glfw_mutex;
int g_windows = 0;

void on_key(GLFWwindow* window, int key, int, int action, int) {
  auto* keys = static_cast<std::vector<int>*>(glfwGetWindowUserPointer(window));
  if (action == GLFW_PRESS && keys != nullptr) keys->push_back(key);
}

std::string glfw_error() {
  const char* text = nullptr;
  glfwGetError(&text);
  return text != nullptr ? text : "unknown GLFW error";
}

}  // namespace

struct Window::State {
  GLFWwindow* window = nullptr;
  std::vector<int> keys;
  GlObject read_framebuffer;
  std::uint32_t read_texture = 0;
  ~State() {
    read_framebuffer = GlObject{};
    std::lock_guard lock(g_glfw_mutex);
    if (window != nullptr) glfwDestroyWindow(window);
    if (--g_windows == 0) glfwTerminate();  // also after a failed glfwInit, which GLFW allows
  }
};

Result<Window> Window::open(const std::string& title, Extent size) {
  auto state = std::make_unique<State>();
  {
    std::lock_guard lock(g_glfw_mutex);
    // The State counts as a window from here: its destructor undoes this count, also on failure.
    if (g_windows++ == 0 && glfwInit() != GLFW_TRUE) {
      return Error{"", "window", "cannot open a window: " + glfw_error() + " (is DISPLAY set? Xvfb gives one headless)",
                   ErrorKind::unsupported};
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_SRGB_CAPABLE, GLFW_TRUE);
    state->window = glfwCreateWindow(size.width, size.height, title.c_str(), nullptr, nullptr);
  }
  if (state->window == nullptr) {
    return Error{"", "window",
                 "cannot open a window with OpenGL 4.5 core: " + glfw_error() + "; " + kMesaInstallHint,
                 ErrorKind::unsupported};
  }
  glfwSetWindowUserPointer(state->window, &state->keys);
  glfwSetKeyCallback(state->window, on_key);
  glfwMakeContextCurrent(state->window);
  glfwSwapInterval(0);
  Window w(std::move(state));
  w.info_ = current_gl_info();
  return w;
}

Window::Window(std::unique_ptr<State> state) : state_(std::move(state)) {}
Window::Window(Window&& o) noexcept = default;
Window& Window::operator=(Window&& o) noexcept = default;
Window::~Window() = default;

bool Window::should_close() const { return glfwWindowShouldClose(state_->window) == GLFW_TRUE; }

std::vector<int> Window::poll() {
  glfwSetWindowUserPointer(state_->window, &state_->keys);
  glfwPollEvents();
  std::vector<int> keys;
  keys.swap(state_->keys);
  return keys;
}

Extent Window::framebuffer_size() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(state_->window, &w, &h);
  return {w, h};
}

void Window::present(const Target& display) {
  if (!state_->read_framebuffer || state_->read_texture != display.texture.get()) {
    const Target* colors[] = {&display};
    Result<GlObject> fbo = make_framebuffer(colors, nullptr);
    if (!fbo) return;
    state_->read_framebuffer = std::move(*fbo);
    state_->read_texture = display.texture.get();
  }
  const Extent out = framebuffer_size();
  // The display target holds sRGB-encoded bytes; the window's framebuffer is sRGB-capable, so a
  // blit with GL_FRAMEBUFFER_SRGB off copies the bytes unchanged.
  glDisable(GL_FRAMEBUFFER_SRGB);
  glBlitNamedFramebuffer(state_->read_framebuffer.get(), 0, 0, 0, display.size.width, display.size.height, 0, 0,
                         out.width, out.height, GL_COLOR_BUFFER_BIT, GL_LINEAR);
  glfwSwapBuffers(state_->window);
}

void Window::set_title(const std::string& title) { glfwSetWindowTitle(state_->window, title.c_str()); }

}  // namespace probekit::render
