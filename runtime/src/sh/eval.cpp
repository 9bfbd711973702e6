// Batched SH evaluation: radiance and irradiance for many directions (portable loops, with the
// AVX2 kernels of runtime/src/sh/eval_avx2.cpp chosen at run time).
#include "probekit/runtime/sh/eval.h"

#include "kernels.h"
#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/cpu_features.h"

namespace probekit {
namespace {

template <ShMeaning M>
void eval_batch(const ShRgb<M>& sh, std::span<const Vec3> dirs, std::span<Vec3> out,
                [[maybe_unused]] KernelChoice kernels) {
  PROBEKIT_ASSERT(out.size() >= dirs.size(), "out needs one entry per direction");
#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
  if (kernel_features(kernels).avx2) {
    static_assert(sizeof(Vec3) == 3 * sizeof(float), "Vec3 must be three packed floats");
    detail::eval_rgb_batch_avx2(&sh, reinterpret_cast<const float*>(dirs.data()), dirs.size(),
                                reinterpret_cast<float*>(out.data()));
    return;
  }
#endif
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const Sh9 y = sh_basis(dirs[k]);
    out[k] = {detail::dot9_tree(sh.ch[0], y), detail::dot9_tree(sh.ch[1], y), detail::dot9_tree(sh.ch[2], y)};
  }
}

}  // namespace

void eval_irradiance_batch(const IrradianceSh& sh, std::span<const Vec3> normals, std::span<Vec3> out,
                           KernelChoice kernels) {
  eval_batch(sh, normals, out, kernels);
}

void eval_radiance_batch(const RadianceSh& sh, std::span<const Vec3> dirs, std::span<Vec3> out, KernelChoice kernels) {
  eval_batch(sh, dirs, out, kernels);
}

void eval_irradiance_batch_soa(const IrradianceSh& sh, const float* nx, const float* ny, const float* nz,
                               std::size_t count, float* r, float* g, float* b, [[maybe_unused]] KernelChoice kernels) {
#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
  if (kernel_features(kernels).avx2) {
    detail::eval_rgb_batch_soa_avx2(&sh, nx, ny, nz, count, r, g, b);
    return;
  }
#endif
  for (std::size_t k = 0; k < count; ++k) {
    const Sh9 y = sh_basis({nx[k], ny[k], nz[k]});
    r[k] = detail::dot9_tree(sh.ch[0], y);
    g[k] = detail::dot9_tree(sh.ch[1], y);
    b[k] = detail::dot9_tree(sh.ch[2], y);
  }
}

}  // namespace probekit
