// Private: the AVX2/FMA/F16C SH kernels (sh_*_avx2.cpp) and the portable code that calls them.
// Call an avx2 kernel only when cpu_features() reports the features (see each declaration).
//
// Rule for the *_avx2.cpp files: they take raw float/uint16 pointers and must not odr-use any
// inline function from a shared header (probekit types' members, std::isfinite, ...). Such a
// function would be emitted there compiled with -mavx2, and the linker may keep that copy for
// the portable callers too, which would then fault on a CPU without AVX2. Helpers in those
// files live in anonymous namespaces; constants (inline constexpr variables) are fine.
#pragma once

#include <cstddef>
#include <cstdint>

namespace probekit::detail {

// Require cpu_features().avx2. sh: 27 floats, channel-major (the ShRgb layout, 108 bytes).
// dirs: count xyz triples; out: count RGB triples (Vec3 arrays viewed as floats).
void eval_rgb_batch_avx2(const void* sh, const float* dirs, std::size_t count, float* out);
void eval_rgb_batch_soa_avx2(const void* sh, const float* nx, const float* ny, const float* nz, std::size_t count,
                             float* r, float* g, float* b);
void sh_basis_batch_soa_avx2(const float* x, const float* y, const float* z, std::size_t count, float* out,
                             std::size_t out_stride);

}  // namespace probekit::detail

namespace probekit::detail {

// Projection moments of one run of texels (runtime/src/sh/project.cpp explains them). Each kernel adds, for
// k < n and channel ch, w_j[k] * L_ch[k] to m[ch][j] (j = 0..5), L read as packed RGB (stride
// 3). Non-finite channel values are skipped. Float lanes, folded into m (double) at the end, so
// keep n <= kProjectChunk.
inline constexpr std::size_t kProjectChunk = 256;

// Cube: weights w0, w1, w1 u, w2, w2 u, w2 u^2 from the planes w0, w1, w2 and u.
struct CubeRowWeights {
  const float* w0;
  const float* w1;
  const float* w2;
  const float* u;
};
// Lat-long: weights 1, c, s, c^2, s^2, s c (c = cos phi, s = sin phi per column).
struct LatLongRowWeights {
  const float* c;
  const float* s;
  const float* cc;
  const float* ss;
  const float* sc;
};

// Require cpu_features().avx2 (and .f16c for the f16 forms).
void cube_moments_f32_avx2(const float* rgb, std::size_t n, const CubeRowWeights& w, double m[3][6]);
void cube_moments_f16_avx2(const std::uint16_t* rgb, std::size_t n, const CubeRowWeights& w, double m[3][6]);
void latlong_moments_f32_avx2(const float* rgb, std::size_t n, const LatLongRowWeights& w, double m[3][6]);
void latlong_moments_f16_avx2(const std::uint16_t* rgb, std::size_t n, const LatLongRowWeights& w, double m[3][6]);

}  // namespace probekit::detail
