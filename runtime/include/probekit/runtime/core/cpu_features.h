// Run-time CPU feature checks, so the runtime can pick AVX2/F16C kernels on machines that have
// them and portable code elsewhere.
#pragma once

namespace probekit {

struct CpuFeatures {
  bool avx2 = false;  // AVX2 and FMA
  bool f16c = false;  // half <-> float conversion instructions
};

// What this CPU supports AND what this build compiled kernels for. Computed once, thread-safe.
const CpuFeatures& cpu_features();

// Which kernels a batch function (or a WorldLookup, when it is built) runs: `automatic` takes
// the fastest that cpu_features() allows, `portable` the plain C++ loops. The two give the same
// results (bit for bit, or to the float rounding each function states), so `portable` is for
// comparing them in tests and benchmarks and for tools that must run the same code everywhere.
enum class KernelChoice : unsigned char {
  automatic = 0,
  portable = 1,
};

// The features a call made with `choice` may use: cpu_features() for automatic, none for portable.
const CpuFeatures& kernel_features(KernelChoice choice);

}  // namespace probekit
