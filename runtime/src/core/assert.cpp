// The handler behind PROBEKIT_ASSERT (core/assert.h).
#include "probekit/runtime/core/assert.h"

#include <cstdio>
#include <cstdlib>

namespace probekit {

void assert_failed(const char* file, int line, const char* condition, const char* message) noexcept {
  std::fprintf(stderr, "%s:%d: probekit assertion failed: %s: %s\n", file, line, condition, message);
  std::fflush(stderr);
  std::abort();
}

}  // namespace probekit
