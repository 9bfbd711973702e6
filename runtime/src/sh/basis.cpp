// Batched L2 basis evaluation (scalar loop; AVX2 kernel in runtime/src/sh/eval_avx2.cpp).
#include "probekit/runtime/sh/basis.h"

#include "kernels.h"
#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/cpu_features.h"

namespace probekit {

void sh_basis_batch(std::span<const Vec3> dirs, std::span<Sh9> out) {
  PROBEKIT_ASSERT(out.size() >= dirs.size(), "out needs one entry per direction");
  for (std::size_t k = 0; k < dirs.size(); ++k) out[k] = sh_basis(dirs[k]);
}

void sh_basis_batch_soa(const float* x, const float* y, const float* z, std::size_t count, float* out,
                        std::size_t out_stride, [[maybe_unused]] KernelChoice kernels) {
  PROBEKIT_ASSERT(out_stride >= count, "out_stride must be at least count");
#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
  if (kernel_features(kernels).avx2) {
    detail::sh_basis_batch_soa_avx2(x, y, z, count, out, out_stride);
    return;
  }
#endif
  for (std::size_t k = 0; k < count; ++k) {
    const Sh9 b = sh_basis({x[k], y[k], z[k]});
    for (int i = 0; i < kShCoeffCount; ++i) out[static_cast<std::size_t>(i) * out_stride + k] = b[i];
  }
}

}  // namespace probekit
