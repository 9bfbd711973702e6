#include "probekit/runtime/core/version.h"

namespace probekit {

const char* version_string() { return PROBEKIT_VERSION_STRING; }

}  // namespace probekit
