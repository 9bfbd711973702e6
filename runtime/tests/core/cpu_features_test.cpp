// The kernel choice: portable calls may use no instruction-set extension, automatic ones what
// the CPU and the build allow.
#include <gtest/gtest.h>

#include "probekit/runtime/core/cpu_features.h"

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

}  // namespace
}  // namespace probekit
