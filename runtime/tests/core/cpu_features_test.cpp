// The kernel choice: portable calls may use no instruction-set extension, automatic ones what
// the CPU and the build allow.
#include "probekit/runtime/core/cpu_features.h"

#include <gtest/gtest.h>

namespace probekit {
namespace {

TEST(CpuFeatures, PortableChoiceAllowsNoExtension) {
  const CpuFeatures& portable = kernel_features(KernelChoice::portable);
  EXPECT_FALSE(portable.avx2);
  EXPECT_FALSE(portable.f16c);
}

TEST(CpuFeatures, AutomaticChoiceIsWhatTheCpuAllows) {
  const CpuFeatures& automatic = kernel_features(KernelChoice::automatic);
  EXPECT_EQ(&automatic, &cpu_features());
  // F16C kernels are only used beside the AVX2 ones.
  EXPECT_TRUE(!automatic.f16c || automatic.avx2);
}

// The CPUID/XGETBV detection against the compiler's own check, where there is one to compare
// with (runtime/tests/CMakeLists.txt defines PROBEKIT_HAVE_AVX2_KERNELS when the library has
// the kernels).
#if defined(PROBEKIT_HAVE_AVX2_KERNELS) && (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
TEST(CpuFeatures, DetectionAgreesWithTheCompilersCheck) {
  __builtin_cpu_init();
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  EXPECT_EQ(cpu_features().avx2, avx2);
#if !defined(__clang__)  // Clang 14 has no "f16c" feature name for the builtin
  EXPECT_EQ(cpu_features().f16c, avx2 && __builtin_cpu_supports("f16c"));
#endif
}
#endif

}  // namespace
}  // namespace probekit
