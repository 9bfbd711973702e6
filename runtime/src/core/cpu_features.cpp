// CPUID-based feature detection: <cpuid.h> and xgetbv on GCC and Clang, __cpuid/__cpuidex and
// _xgetbv on MSVC. AVX2 counts only where the operating system saves the YMM registers
// (OSXSAVE and XCR0 bits 1-2), the check GCC's __builtin_cpu_supports makes too.
#include "probekit/runtime/core/cpu_features.h"

#include <cstdint>

#if defined(PROBEKIT_HAVE_AVX2_KERNELS) && (defined(__x86_64__) || defined(_M_X64))
#define PROBEKIT_DETECT_X86 1
#if defined(_MSC_VER) && !defined(__clang__)
#include <immintrin.h>
#include <intrin.h>
#else
#include <cpuid.h>
#endif
#endif

namespace probekit {
namespace {

#if defined(PROBEKIT_DETECT_X86)
struct CpuidRegisters {
  std::uint32_t eax = 0, ebx = 0, ecx = 0, edx = 0;
};

CpuidRegisters cpuid(std::uint32_t leaf, std::uint32_t subleaf) {
  CpuidRegisters r;
#if defined(_MSC_VER) && !defined(__clang__)
  int regs[4] = {};
  __cpuidex(regs, static_cast<int>(leaf), static_cast<int>(subleaf));
  r = {static_cast<std::uint32_t>(regs[0]), static_cast<std::uint32_t>(regs[1]), static_cast<std::uint32_t>(regs[2]),
       static_cast<std::uint32_t>(regs[3])};
#else
  __cpuid_count(leaf, subleaf, r.eax, r.ebx, r.ecx, r.edx);
#endif
  return r;
}

// XCR0, the register-state components the operating system saves on a context switch.
std::uint64_t xcr0() {
#if defined(_MSC_VER) && !defined(__clang__)
  return _xgetbv(0);
#else
  std::uint32_t lo = 0, hi = 0;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (static_cast<std::uint64_t>(hi) << 32) | lo;
#endif
}

bool bit(std::uint32_t value, int n) { return ((value >> n) & 1u) != 0; }

CpuFeatures detect() {
  CpuFeatures f;
  if (cpuid(0, 0).eax < 7) return f;
  const CpuidRegisters leaf1 = cpuid(1, 0);
  const bool osxsave = bit(leaf1.ecx, 27);
  if (!osxsave || (xcr0() & 0x6u) != 0x6u) return f;  // XMM and YMM state
  const bool avx = bit(leaf1.ecx, 28), fma = bit(leaf1.ecx, 12), f16c = bit(leaf1.ecx, 29);
  const bool avx2 = bit(cpuid(7, 0).ebx, 5);
  f.avx2 = avx && avx2 && fma;
  f.f16c = f.avx2 && f16c;
  return f;
}
#else
CpuFeatures detect() { return {}; }
#endif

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
