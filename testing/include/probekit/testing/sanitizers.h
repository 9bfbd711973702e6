// Whether this test program is built with AddressSanitizer (the asan preset). Its shadow memory
// and the quarantine that holds freed blocks back (256 MiB by default) raise a process's
// resident memory far past what the code under test uses, so assertions on peak memory (VmHWM,
// ru_maxrss) skip under it; the work they measure still runs, under the sanitizer.
#pragma once

namespace probekit::testing {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif

inline constexpr const char* kPeakMemoryUnderAsan =
    "peak memory is not measured under AddressSanitizer (shadow memory and quarantine)";

}  // namespace probekit::testing
