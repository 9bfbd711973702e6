// CPUID-based feature detection through the compiler's builtins.
#include "probekit/runtime/core/cpu_features.h"

namespace probekit {
namespace {

CpuFeatures detect() {
  CpuFeatures f;
#if defined(PROBEKIT_HAVE_AVX2_KERNELS) && (defined(__GNUC__) || defined(__clang__)) && \
    (defined(__x86_64__) || defined(_M_X64))
  __builtin_cpu_init();
  f.avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  f.f16c = f.avx2 && __builtin_cpu_supports("f16c");
#endif
  return f;
}

}  // namespace

const CpuFeatures& cpu_features() {
  static const CpuFeatures features = detect();
  return features;
}

const CpuFeatures& kernel_features(KernelChoice choice) {
  static constexpr CpuFeatures kPortable{};
  return choice == KernelChoice::portable ? kPortable : cpu_features();
}

}  // namespace probekit
