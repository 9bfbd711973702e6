// Batched lighting queries for objects and mesh vertices.
#include "probekit/runtime/world/batch_lighting.h"

#include <algorithm>
#include <array>

#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/sh/eval.h"

namespace probekit {

void sample_lighting_batch(const WorldLookup& lookup, std::span<const Vec3> positions, std::span<RadianceSh> sh_out,
                           std::span<EnvBlend> env_out, std::span<std::byte> scratch) {
  PROBEKIT_ASSERT(sh_out.size() == positions.size(), "sh_out needs one entry per position");
  PROBEKIT_ASSERT(env_out.empty() || env_out.size() == positions.size(),
                  "env_out is empty or has one entry per position");
  lookup.sample_batch(positions, sh_out, env_out, scratch);
}

void sample_irradiance_sh_batch(const WorldLookup& lookup, std::span<const Vec3> positions,
                                std::span<IrradianceSh> sh_out, std::span<EnvBlend> env_out) {
  PROBEKIT_ASSERT(sh_out.size() == positions.size(), "sh_out needs one entry per position");
  PROBEKIT_ASSERT(env_out.empty() || env_out.size() == positions.size(),
                  "env_out is empty or has one entry per position");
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
  PROBEKIT_ASSERT(positions.size() == normals.size() && irradiance_out.size() == positions.size(),
                  "normals and irradiance_out need one entry per position");
  // In chunks through the batch lookup (a chunk of SH on the stack: 32 x 108 bytes, which with
  // sample_batch's own stack still fits a 16 KiB job stack).
  constexpr std::size_t kChunk = 32;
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
