// CPUID-based feature detection through the compiler's builtins.
#include "probekit/runtime/core/cpu_features.h"

#include <cstdlib>
#include <cstring>

namespace probekit {
namespace {

CpuFeatures detect() {
  CpuFeatures f;
  const char* off = std::getenv("PROBEKIT_NO_SIMD");
  if (off != nullptr && std::strcmp(off, "0") != 0 && *off != '\0') return f;
#if defined(PROBEKIT_HAVE_AVX2_KERNELS) && (defined(__GNUC__) || defined(__clang__)) && \
    (defined(__x86_64__) || defined(_M_X64))
  __builtin_cpu_init();
  f.avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  f.f16c = f.avx2 && __builtin_cpu_supports("f16c");
#endif
  return f;
}

CpuFeatures& storage() {
  static CpuFeatures features = detect();
  return features;
}

}  // namespace

const CpuFeatures& cpu_features() { return storage(); }

void refresh_cpu_features_for_testing() { storage() = detect(); }

}  // namespace probekit
