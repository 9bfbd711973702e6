// The library version, for tools that print it and for files that record what wrote them.
//
// PROBEKIT_VERSION_MAJOR, _MINOR, _PATCH (integers) and PROBEKIT_VERSION_STRING ("1.2.3") are
// the version of the headers being compiled against, for preprocessor checks; version_string()
// is the version of the library that was linked. They differ only when headers and library come
// from different installs.
#pragma once

#include "probekit/runtime/core/version_config.h"

namespace probekit {

// "MAJOR.MINOR.PATCH" of the probekit runtime library that was linked.
const char* version_string();

}  // namespace probekit
