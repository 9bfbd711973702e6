// PROBEKIT_ASSERT: checks of a caller's preconditions (spans of matching sizes, indices in range,
// sizes the caller must provide). Breaking one is a programming mistake, not bad data, so it stops
// the program at once with the file, the line and a message instead of returning an Error.
//
// On when PROBEKIT_ENABLE_ASSERTS is defined (the PROBEKIT_ASSERTS CMake option, which the ci,
// debug and asan presets set) or when NDEBUG is not; off, the condition is not evaluated, so the
// checks cost nothing in release builds and benchmarks.
#pragma once

#if defined(PROBEKIT_ENABLE_ASSERTS) || !defined(NDEBUG)
#define PROBEKIT_ASSERTS_ENABLED 1
#else
#define PROBEKIT_ASSERTS_ENABLED 0
#endif

namespace probekit {

// Prints "<file>:<line>: probekit assertion failed: <condition>: <message>" to stderr and aborts.
[[noreturn]] void assert_failed(const char* file, int line, const char* condition, const char* message) noexcept;

}  // namespace probekit

#if PROBEKIT_ASSERTS_ENABLED
#define PROBEKIT_ASSERT(condition, message) \
  ((condition) ? static_cast<void>(0) : ::probekit::assert_failed(__FILE__, __LINE__, #condition, message))
#else
// Unevaluated, but still compiled: names used only in checks stay "used" and the checks keep
// building when they are off.
#define PROBEKIT_ASSERT(condition, message) static_cast<void>(sizeof(!(condition)))
#endif
