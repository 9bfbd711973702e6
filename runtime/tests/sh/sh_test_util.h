// Helpers shared by the SH unit tests: random directions and environments, SIMD toggling.
#pragma once

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/types.h"

namespace probekit::sh_test {

inline Vec3 random_direction(std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f);
  for (;;) {
    const Vec3 v{n(rng), n(rng), n(rng)};
    const float len = length(v);
    if (len > 1e-3f) return v * (1.0f / len);
  }
}

// A non-negative environment: ambient plus a few random delta lights, as radiance SH.
inline RadianceSh random_environment(std::mt19937& rng, int lights = 4) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) sh.at(c, 0) = 3.5449077f * 0.2f * u(rng);
  for (int k = 0; k < lights; ++k) {
    const Sh9 y = sh_basis(random_direction(rng));
    for (int c = 0; c < 3; ++c) sh.ch[static_cast<std::size_t>(c)] += y * (2.0f * u(rng));
  }
  return sh;
}

// Runs f(kernels) once with the SIMD kernels allowed and once with the portable ones; f passes
// kernels on to the functions it tests.
template <class F>
void with_and_without_simd(F&& f) {
  for (const KernelChoice kernels : {KernelChoice::automatic, KernelChoice::portable}) {
    SCOPED_TRACE(kernels == KernelChoice::portable ? "portable kernels" : "automatic kernels");
    f(kernels);
  }
}

}  // namespace probekit::sh_test
