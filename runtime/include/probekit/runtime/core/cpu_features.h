// Run-time CPU feature checks, so the runtime can pick AVX2/F16C kernels on machines that have
// them and portable code elsewhere.
#pragma once

namespace probekit {

struct CpuFeatures {
  bool avx2 = false;  // AVX2 and FMA
  bool f16c = false;  // half <-> float conversion instructions
};

// What this CPU supports AND what this build compiled kernels for. Computed once.
// Setting the environment variable PROBEKIT_NO_SIMD=1 forces the portable paths (tests use it
// to check that both paths agree).
const CpuFeatures& cpu_features();

// Re-reads PROBEKIT_NO_SIMD (tests toggle it between runs of the same process).
void refresh_cpu_features_for_testing();

}  // namespace probekit
