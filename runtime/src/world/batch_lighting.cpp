// Batched lighting queries for objects and mesh vertices.
#include "probekit/runtime/world/batch_lighting.h"

#include <algorithm>
#include <array>
#include <cassert>

#include "probekit/runtime/sh/eval.h"

namespace probekit {

void sample_lighting_batch(const WorldLookup& lookup, std::span<const Vec3> positions, std::span<RadianceSh> sh_out,
                           std::span<EnvBlend> env_out) {
  assert(sh_out.size() == positions.size());
  assert(env_out.empty() || env_out.size() == positions.size());
  lookup.sample_batch(positions, sh_out, env_out);
}

void sample_irradiance_sh_batch(const WorldLookup& lookup, std::span<const Vec3> positions,
                                std::span<IrradianceSh> sh_out, std::span<EnvBlend> env_out) {
  assert(sh_out.size() == positions.size());
  assert(env_out.empty() || env_out.size() == positions.size());
  for (std::size_t k = 0; k < positions.size(); ++k) {
    if (env_out.empty()) {
      sh_out[k] = convolve_cosine(lookup.sample_sh(positions[k]));
    } else {
      const LightingSample s = lookup.sample(positions[k]);
      sh_out[k] = convolve_cosine(s.sh);
      env_out[k] = s.environment;
    }
  }
}

void light_vertices(const WorldLookup& lookup, std::span<const Vec3> positions, std::span<const Vec3> normals,
                    std::span<Vec3> irradiance_out) {
  assert(positions.size() == normals.size() && irradiance_out.size() == positions.size());
  // In chunks through the batch lookup (a chunk of SH on the stack: 64 x 108 bytes).
  constexpr std::size_t kChunk = 64;
  std::array<RadianceSh, kChunk> sh;
  for (std::size_t start = 0; start < positions.size(); start += kChunk) {
    const std::size_t m = std::min(kChunk, positions.size() - start);
    lookup.sample_batch(positions.subspan(start, m), std::span<RadianceSh>(sh.data(), m));
    for (std::size_t j = 0; j < m; ++j) {
      irradiance_out[start + j] = eval_irradiance(convolve_cosine(sh[j]), normals[start + j]);
    }
  }
}

}  // namespace probekit
