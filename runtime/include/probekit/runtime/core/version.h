// The library version, for tools that print it and for files that record what wrote them.
#pragma once

namespace probekit {

// "MAJOR.MINOR.PATCH" of the probekit runtime library that was linked.
const char* version_string();

}  // namespace probekit
