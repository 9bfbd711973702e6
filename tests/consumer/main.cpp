// Uses the installed probekit::runtime the way a game engine would: headers from the install
// prefix, the static library, nothing else.
#include <cstdio>
#include <cstring>

#include "probekit/runtime/core/half.h"
#include "probekit/runtime/sh/types.h"
#include "probekit/runtime/core/version.h"

int main() {
  probekit::RadianceSh probe;
  probe.r()[0] = 1.0f;
  probe *= 2.0f;
  const float back = probekit::half_to_float(probekit::float_to_half(probe.r()[0]));
  std::printf("probekit %s: %zu-byte probe, c0 %.1f\n", probekit::version_string(), sizeof(probe), back);
  // The installed version macros must describe the installed library.
  const bool same_version = std::strcmp(PROBEKIT_VERSION_STRING, probekit::version_string()) == 0;
  return back == 2.0f && same_version ? 0 : 1;
}
