// Private: the batched entry points of every HDR codec (hdr/src/<codec>.cpp) in one place. A
// batch checks its sizes, lets the codec's AVX2 kernel (kernels.h) take the largest multiple of
// 8 pixels when the kernels are in use, and finishes the tail with the scalar reference, so both
// paths give the same bits. Portable translation units only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"

// PROBEKIT_AVX2_KERNEL(kernel): the kernel (a function or a lambda taking (in, out, count) and
// returning how many pixels it did) where this build compiled the AVX2 kernels, nullptr where
// it did not, so that portable builds never name a kernel that is not there.
#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
#define PROBEKIT_AVX2_KERNEL(...) __VA_ARGS__
#else
#define PROBEKIT_AVX2_KERNEL(...) nullptr
#endif

namespace probekit::detail {

// The one decision whether a batch runs the AVX2 kernels.
inline bool use_avx2_kernels(KernelChoice kernels) { return kernel_features(kernels).avx2; }

// How many of the first `count` pixels the kernel did (0 where it is absent or not in use).
template <class Kernel, class In, class Out>
std::size_t run_avx2_kernel(const Kernel& kernel, const In* in, Out* out, std::size_t count,
                            [[maybe_unused]] KernelChoice kernels) {
  if constexpr (std::is_null_pointer_v<Kernel>) {
    return 0;
  } else {
    return use_avx2_kernels(kernels) ? kernel(in, out, count) : 0;
  }
}

// packed[i] = encode_one(pixel i of rgb) for every pixel, the kernel first where `kernels` allows.
template <class Kernel, class EncodeOne>
void encode_batch(std::span<const float> rgb, std::span<std::uint32_t> packed, const Kernel& kernel,
                  const EncodeOne& encode_one, KernelChoice kernels) {
  PROBEKIT_ASSERT(rgb.size() == packed.size() * 3, "rgb needs three floats per packed pixel");
  const std::size_t done = run_avx2_kernel(kernel, rgb.data(), packed.data(), packed.size(), kernels);
  for (std::size_t i = done; i < packed.size(); ++i) {
    packed[i] = encode_one(Vec3{rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]});
  }
}

// pixel i of rgb = decode_one(packed[i]) for every pixel, the kernel first.
template <class Kernel, class DecodeOne>
void decode_batch(std::span<const std::uint32_t> packed, std::span<float> rgb, const Kernel& kernel,
                  const DecodeOne& decode_one, KernelChoice kernels) {
  PROBEKIT_ASSERT(rgb.size() == packed.size() * 3, "rgb needs three floats per packed pixel");
  const std::size_t done = run_avx2_kernel(kernel, packed.data(), rgb.data(), packed.size(), kernels);
  for (std::size_t i = done; i < packed.size(); ++i) {
    const Vec3 c = decode_one(packed[i]);
    rgb[3 * i] = c.x;
    rgb[3 * i + 1] = c.y;
    rgb[3 * i + 2] = c.z;
  }
}

}  // namespace probekit::detail
