// The high-water mark of the test process's resident memory, for tests that assert a reader or
// a bake does not allocate what its input only declares.
#pragma once

#include <sys/resource.h>

#include <cstdint>

namespace probekit::testing {

// Bytes (Linux reports the figure in KiB). It only grows: measure before and after.
inline std::uint64_t peak_rss_bytes() {
  struct rusage usage {};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<std::uint64_t>(usage.ru_maxrss) * 1024u;
}

}  // namespace probekit::testing
