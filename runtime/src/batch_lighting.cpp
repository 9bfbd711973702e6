// Batched lighting queries for objects and mesh vertices.
#include "probekit/runtime/batch_lighting.h"

#include <cassert>

#include "probekit/runtime/sh_eval.h"

namespace probekit {

void sample_lighting_batch(const WorldLookup& lookup, std::span<const Vec3> positions, std::span<RadianceSh> sh_out,
                           std::span<EnvBlend> env_out) {
  assert(sh_out.size() == positions.size());
  assert(env_out.empty() || env_out.size() == positions.size());
  if (env_out.empty()) {
    for (std::size_t k = 0; k < positions.size(); ++k) lookup.sample_sh_to(positions[k], sh_out[k]);
    return;
  }
  for (std::size_t k = 0; k < positions.size(); ++k) lookup.sample_to(positions[k], sh_out[k], env_out[k]);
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
  for (std::size_t k = 0; k < positions.size(); ++k) {
    irradiance_out[k] = eval_irradiance(convolve_cosine(lookup.sample_sh(positions[k])), normals[k]);
  }
}

}  // namespace probekit
