// Headless OpenGL 4.5 core context through EGL's surfaceless platform (EGL_MESA_platform_surfaceless,
// EGL_KHR_create_context, EGL_KHR_surfaceless_context), with KHR_debug output routed to the caller.
// libepoxy loads EGL and GL; it aborts when it cannot open a library, so the libraries are
// probed with dlopen first and a missing one becomes an Error instead.
#include "probekit/render/context.h"

#include <cstring>
#include <deque>
#include <mutex>
#include <string_view>
#include <utility>

#include <dlfcn.h>
#include <epoxy/egl.h>
#include <epoxy/gl.h>

namespace probekit::render {

struct GlContext::State {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GlInfo info;
  bool debug = false;
  std::function<void(const DebugMessage&)> on_debug_message;
  std::size_t max_kept = 0;
  std::deque<DebugMessage> kept;
  std::size_t dropped = 0;
  ~State();
};

namespace {

Error unsupported(std::string message) {
  return Error{"", "OpenGL context", std::move(message), ErrorKind::unsupported};
}

// eglInitialize is reference-free in EGL (one initialisation per display), so the process
// counts its contexts and terminates the display with the last one.
std::mutex g_display_mutex;
int g_display_users = 0;

bool library_loads(const char* name) {
  void* handle = dlopen(name, RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) return false;
  dlclose(handle);
  return true;
}

bool has_word(const char* list, std::string_view word) {
  if (list == nullptr) return false;
  std::string_view rest(list);
  while (!rest.empty()) {
    const std::size_t space = rest.find(' ');
    if (rest.substr(0, space) == word) return true;
    if (space == std::string_view::npos) break;
    rest.remove_prefix(space + 1);
  }
  return false;
}

std::string gl_string(GLenum name) {
  const GLubyte* s = glGetString(name);
  return s == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(s));
}

std::string egl_error_name(EGLint code) {
  switch (code) {
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    default: return "EGL error " + std::to_string(code);
  }
}

const char* source_name(GLenum source) {
  switch (source) {
    case GL_DEBUG_SOURCE_API: return "api";
    case GL_DEBUG_SOURCE_SHADER_COMPILER: return "shader compiler";
    case GL_DEBUG_SOURCE_WINDOW_SYSTEM: return "window system";
    case GL_DEBUG_SOURCE_THIRD_PARTY: return "third party";
    case GL_DEBUG_SOURCE_APPLICATION: return "application";
    default: return "other";
  }
}

const char* type_name(GLenum type) {
  switch (type) {
    case GL_DEBUG_TYPE_ERROR: return "error";
    case GL_DEBUG_TYPE_DEPRECATED_BEHAVIOR: return "deprecated";
    case GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR: return "undefined behaviour";
    case GL_DEBUG_TYPE_PORTABILITY: return "portability";
    case GL_DEBUG_TYPE_PERFORMANCE: return "performance";
    case GL_DEBUG_TYPE_MARKER: return "marker";
    case GL_DEBUG_TYPE_PUSH_GROUP: return "push group";
    case GL_DEBUG_TYPE_POP_GROUP: return "pop group";
    default: return "other";
  }
}

DebugSeverity severity_of(GLenum severity) {
  switch (severity) {
    case GL_DEBUG_SEVERITY_HIGH: return DebugSeverity::high;
    case GL_DEBUG_SEVERITY_MEDIUM: return DebugSeverity::medium;
    case GL_DEBUG_SEVERITY_LOW: return DebugSeverity::low;
    default: return DebugSeverity::notification;
  }
}

void GLAPIENTRY on_gl_debug(GLenum source, GLenum type, GLuint id, GLenum severity, GLsizei length, const GLchar* text,
                            const void* user) {
  auto* state = static_cast<GlContext::State*>(const_cast<void*>(user));
  DebugMessage m{severity_of(severity), source_name(source), type_name(type), id,
                 length >= 0 ? std::string(text, static_cast<std::size_t>(length)) : std::string(text)};
  if (state->on_debug_message) {
    state->on_debug_message(m);
    return;
  }
  if (state->kept.size() >= state->max_kept) {
    if (state->kept.empty()) {
      ++state->dropped;
      return;
    }
    state->kept.pop_front();
    ++state->dropped;
  }
  state->kept.push_back(std::move(m));
}

void install_debug_output(GlContext::State& state) {
  glEnable(GL_DEBUG_OUTPUT);
  glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
  glDebugMessageCallback(on_gl_debug, &state);
  glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_TRUE);
}

// The EGL libraries libepoxy would open; a missing one would make it abort.
Status check_libraries() {
  if (!library_loads("libEGL.so.1")) {
    return unsupported(std::string("EGL is not installed (libEGL.so.1 cannot be loaded: ") + dlerror() + "); " +
                       kMesaInstallHint);
  }
  if (!library_loads("libOpenGL.so.0") && !library_loads("libGL.so.1")) {
    return unsupported(std::string("no OpenGL library is installed (neither libOpenGL.so.0 nor libGL.so.1 loads); ") +
                       kMesaInstallHint);
  }
  return Ok{};
}

Result<EGLDisplay> open_surfaceless_display() {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!has_word(client, "EGL_MESA_platform_surfaceless") || !has_word(client, "EGL_EXT_platform_base")) {
    return unsupported(std::string("EGL has no surfaceless platform (EGL_MESA_platform_surfaceless); its client "
                                   "extensions are: ") +
                       (client != nullptr ? client : "(none)") + "; " + kMesaInstallHint);
  }
  EGLDisplay display = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (display == EGL_NO_DISPLAY || eglInitialize(display, &major, &minor) != EGL_TRUE) {
    return unsupported("EGL's surfaceless display does not initialise (" + egl_error_name(eglGetError()) + "); " +
                       kMesaInstallHint);
  }
  return display;
}

EGLContext create_context(EGLDisplay display, bool core45, bool debug) {
  std::vector<EGLint> attributes;
  if (core45) {
    attributes = {EGL_CONTEXT_MAJOR_VERSION,          4, EGL_CONTEXT_MINOR_VERSION, 5, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                  EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT};
    if (debug) attributes.insert(attributes.end(), {EGL_CONTEXT_OPENGL_DEBUG, EGL_TRUE});
  }
  attributes.push_back(EGL_NONE);
  return eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes.data());
}

// After a failed 4.5 core request: the version the machine does give, for the message.
std::string best_available_version(EGLDisplay display) {
  EGLContext any = create_context(display, false, false);
  if (any == EGL_NO_CONTEXT) return "no OpenGL context at all (" + egl_error_name(eglGetError()) + ")";
  std::string text = "GL_VERSION '(unknown)'";
  if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, any) == EGL_TRUE) {
    text = "GL_VERSION '" + gl_string(GL_VERSION) + "', GL_RENDERER '" + gl_string(GL_RENDERER) + "'";
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  eglDestroyContext(display, any);
  return text;
}

// Opens (or reuses) the display and counts one more user of it.
Result<EGLDisplay> acquire_display() {
  std::lock_guard lock(g_display_mutex);
  Result<EGLDisplay> display = open_surfaceless_display();
  if (display) ++g_display_users;
  return display;
}

void release_display(EGLDisplay display) {
  std::lock_guard lock(g_display_mutex);
  if (--g_display_users == 0) eglTerminate(display);
}

}  // namespace

GlContext::State::~State() {
  if (context != EGL_NO_CONTEXT) {
    if (eglGetCurrentContext() == context) eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display, context);
  }
  if (display != EGL_NO_DISPLAY) release_display(display);
}

GlInfo current_gl_info() {
  GlInfo info;
  info.renderer = gl_string(GL_RENDERER);
  info.version = gl_string(GL_VERSION);
  info.vendor = gl_string(GL_VENDOR);
  info.glsl_version = gl_string(GL_SHADING_LANGUAGE_VERSION);
  GLint bits = 0;
  glGetQueryiv(GL_TIMESTAMP, GL_QUERY_COUNTER_BITS, &bits);
  info.timer_queries = bits > 0;
  return info;
}

std::string GlInfo::summary() const { return renderer + ", OpenGL " + version; }

Result<GlContext> GlContext::create_headless(const ContextOptions& options) {
  if (Status libs = check_libraries(); !libs) return libs.error();
  Result<EGLDisplay> display = acquire_display();
  if (!display) return display.error();
  auto state = std::make_unique<State>();
  state->display = *display;  // from here, ~State releases the display
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    return unsupported("EGL cannot bind the desktop OpenGL API (" + egl_error_name(eglGetError()) + "); " +
                       kMesaInstallHint);
  }
  state->context = create_context(*display, true, options.debug);
  if (state->context == EGL_NO_CONTEXT) {
    const std::string why = egl_error_name(eglGetError());
    return unsupported("OpenGL 4.5 core profile is not available (" + why + "); this machine's EGL gives " +
                       best_available_version(*display) + "; " + kMesaInstallHint);
  }
  if (eglMakeCurrent(*display, EGL_NO_SURFACE, EGL_NO_SURFACE, state->context) != EGL_TRUE) {
    return unsupported("EGL cannot make a context current without a surface (EGL_KHR_surfaceless_context, " +
                       egl_error_name(eglGetError()) + "); " + kMesaInstallHint);
  }
  state->info = current_gl_info();
  if (epoxy_gl_version() < 45) {
    return unsupported("the context EGL made is not OpenGL 4.5 (GL_VERSION '" + state->info.version + "'); " +
                       kMesaInstallHint);
  }
  state->debug = options.debug;
  state->on_debug_message = options.on_debug_message;
  state->max_kept = options.max_kept_messages;
  if (options.debug) install_debug_output(*state);
  return GlContext(std::move(state));
}

GlContext::GlContext(std::unique_ptr<State> state) : state_(std::move(state)) {}
GlContext::GlContext(GlContext&&) noexcept = default;
GlContext& GlContext::operator=(GlContext&&) noexcept = default;
GlContext::~GlContext() = default;

const GlInfo& GlContext::info() const { return state_->info; }
bool GlContext::debug() const { return state_->debug; }

Status GlContext::make_current() const {
  if (eglMakeCurrent(state_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, state_->context) != EGL_TRUE) {
    return Error{"", "OpenGL context", "eglMakeCurrent failed (" + egl_error_name(eglGetError()) + ")",
                 ErrorKind::internal};
  }
  return Ok{};
}

std::vector<DebugMessage> GlContext::take_debug_messages() {
  std::vector<DebugMessage> out(std::make_move_iterator(state_->kept.begin()),
                                std::make_move_iterator(state_->kept.end()));
  state_->kept.clear();
  return out;
}

std::size_t GlContext::dropped_debug_messages() const { return state_->dropped; }

}  // namespace probekit::render
