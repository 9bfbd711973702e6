// Helpers shared by the probe-world tests: fields with known interpolants, small worlds,
// comparisons and a deterministic random source.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/types.h"
#include "probekit/runtime/world/probe_world.h"
#include "probekit/runtime/world/visibility.h"

namespace probekit::test {

// A small deterministic generator (splitmix64), so tests do not depend on the standard
// library's distribution algorithms.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [lo, hi).
  float uniform(float lo = 0.0f, float hi = 1.0f) {
    const double u = static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
    return static_cast<float>(lo + (hi - lo) * u);
  }
  Vec3 vec(float lo, float hi) { return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)}; }
  Quat rotation() {
    // A uniformly random unit quaternion (normalised Gaussian-ish via rejection on the cube).
    for (;;) {
      const Quat q{uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};
      const float n = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
      if (n > 0.01f && n <= 1.0f) return normalize(q);
    }
  }

 private:
  std::uint64_t state_;
};

// A probe whose 27 coefficients are affine functions of position: trilinear interpolation
// reproduces such a field exactly, in any box orientation.
inline RadianceSh affine_probe(const Vec3& p, float seed = 0.0f) {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) {
      const float k = static_cast<float>(9 * c + i) + seed;
      sh.at(c, i) = 0.5f + 0.1f * std::sin(k) + 0.03f * std::cos(1.3f * k) * p.x + 0.02f * std::sin(0.7f * k) * p.y -
                    0.025f * std::cos(0.4f * k + 1.0f) * p.z;
    }
  }
  return sh;
}

inline RadianceSh constant_probe(float v) {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) sh.at(c, i) = v * (1.0f + 0.01f * static_cast<float>(9 * c + i));
  }
  return sh;
}

// Uniform radiance v in every direction (only c0; irradiance pi v at any normal).
inline RadianceSh ambient_probe(float v) {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) sh.at(c, 0) = v * 3.5449077f;
  return sh;
}

inline RadianceSh random_probe(Rng& rng, float lo = 0.0f, float hi = 1.0f) {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) sh.at(c, i) = rng.uniform(lo, hi);
  }
  return sh;
}

// A probe a non-negative light could produce: c0 in [0.5, 2], every other coefficient within
// 40 % of c0 (inside the compact encoding's band ranges).
inline RadianceSh plausible_probe(Rng& rng) {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) {
    const float c0 = rng.uniform(0.5f, 2.0f);
    sh.at(c, 0) = c0;
    for (int i = 1; i < kShCoeffCount; ++i) sh.at(c, i) = c0 * rng.uniform(-0.4f, 0.4f);
  }
  return sh;
}

inline float max_abs(const RadianceSh& a) {
  float m = 0.0f;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) m = std::max(m, std::fabs(a.at(c, i)));
  }
  return m;
}

inline float max_abs_diff(const RadianceSh& a, const RadianceSh& b) { return max_abs(a - b); }

// A volume whose probes sample affine_probe at their world positions.
inline ProbeVolume make_affine_volume(const OrientedBox& box, const ProbeGridDims& density, const Vec3& fade,
                                      float seed = 0.0f) {
  ProbeVolume v = make_probe_volume(box, density, fade);
  for (std::uint32_t k = 0; k < density.z; ++k) {
    for (std::uint32_t j = 0; j < density.y; ++j) {
      for (std::uint32_t i = 0; i < density.x; ++i) {
        v.probes[v.probe_index(i, j, k)] = affine_probe(v.probe_position(i, j, k), seed);
      }
    }
  }
  return v;
}

// Random walls through a volume's cells: each octant word clear with probability 1 / clear_one_in,
// else a plane of random normal at an offset uniform in [lo, hi] cell diagonals (world/visibility.h).
inline void add_random_walls(ProbeVolume& v, Rng& rng, unsigned clear_one_in, float lo, float hi) {
  const float diagonal = cell_diagonal(v);
  v.visibility.resize(v.probe_count() * kOctantsPerProbe);
  for (std::uint32_t& word : v.visibility) {
    word = rng.next() % clear_one_in == 0
               ? kClearOctant
               : encode_occluder_plane({normalize(rng.vec(-1, 1)), rng.uniform(lo, hi) * diagonal}, diagonal);
  }
}

inline OrientedBox axis_box(const Vec3& centre, const Vec3& half_extents) {
  return OrientedBox{centre, Quat{}, half_extents};
}

}  // namespace probekit::test
