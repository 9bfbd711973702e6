// AVX2/FMA kernels for batched SH evaluation (compiled with -mavx2 -mfma -mf16c; called only
// after cpu_features() says so). Eight directions per iteration.
//
// The basis constants are folded into the coefficients once per call, so a channel costs eight
// FMAs per eight directions:
//   f(d) = k0 + k1 y + k2 z + k3 x + k4 xy + k5 yz + k6 z^2 + k7 xz + k8 (x^2 - y^2)
// with k0 = Y00 c0 - Y20 c6 (the constant part of Y6) and k6 = 3 Y20 c6.
// Array-of-Vec3 input is transposed to x/y/z planes with six shuffles (and back for the output),
// the technique of Intel's "3D Vector Normalization Using 256-Bit Intel AVX" note.
#include <cstring>

#include <immintrin.h>

#include "kernels.h"
#include "probekit/runtime/sh/basis.h"  // constants only (see the rule in sh_kernels.h)

namespace probekit::detail {
namespace {

struct Folded {
  float k[3][9];
};

Folded fold(const void* sh) {
  float c[27];
  std::memcpy(c, sh, sizeof(c));
  Folded f{};
  const auto y00 = static_cast<float>(kShY00), y1 = static_cast<float>(kShY1);
  const auto y2a = static_cast<float>(kShY2a), y20 = static_cast<float>(kShY20);
  const auto y22 = static_cast<float>(kShY22);
  for (int ch = 0; ch < 3; ++ch) {
    const float* s = c + 9 * ch;
    f.k[ch][0] = y00 * s[0] - y20 * s[6];
    f.k[ch][1] = -y1 * s[1];
    f.k[ch][2] = y1 * s[2];
    f.k[ch][3] = -y1 * s[3];
    f.k[ch][4] = y2a * s[4];
    f.k[ch][5] = -y2a * s[5];
    f.k[ch][6] = 3.0f * y20 * s[6];
    f.k[ch][7] = -y2a * s[7];
    f.k[ch][8] = y22 * s[8];
  }
  return f;
}

struct Monomials {
  __m256 x, y, z, xy, yz, zz, xz, x2y2;
};

inline Monomials monomials(__m256 x, __m256 y, __m256 z) {
  Monomials m;
  m.x = x;
  m.y = y;
  m.z = z;
  m.xy = _mm256_mul_ps(x, y);
  m.yz = _mm256_mul_ps(y, z);
  m.zz = _mm256_mul_ps(z, z);
  m.xz = _mm256_mul_ps(x, z);
  m.x2y2 = _mm256_fmsub_ps(x, x, _mm256_mul_ps(y, y));
  return m;
}

inline __m256 channel(const float* k, const Monomials& m) {
  __m256 a = _mm256_fmadd_ps(_mm256_set1_ps(k[1]), m.y, _mm256_set1_ps(k[0]));
  __m256 b = _mm256_mul_ps(_mm256_set1_ps(k[2]), m.z);
  a = _mm256_fmadd_ps(_mm256_set1_ps(k[3]), m.x, a);
  b = _mm256_fmadd_ps(_mm256_set1_ps(k[4]), m.xy, b);
  a = _mm256_fmadd_ps(_mm256_set1_ps(k[5]), m.yz, a);
  b = _mm256_fmadd_ps(_mm256_set1_ps(k[6]), m.zz, b);
  a = _mm256_fmadd_ps(_mm256_set1_ps(k[7]), m.xz, a);
  b = _mm256_fmadd_ps(_mm256_set1_ps(k[8]), m.x2y2, b);
  return _mm256_add_ps(a, b);
}

inline float channel_scalar(const float* k, float x, float y, float z) {
  return k[0] + k[1] * y + k[2] * z + k[3] * x + k[4] * x * y + k[5] * y * z + k[6] * z * z + k[7] * x * z +
         k[8] * (x * x - y * y);
}

// 24 floats (8 xyz triples) -> x, y, z planes (lane order is a fixed permutation, undone by
// store_aos8).
inline void load_aos8(const float* p, __m256& x, __m256& y, __m256& z) {
  __m256 m03 = _mm256_castps128_ps256(_mm_loadu_ps(p + 0));
  __m256 m14 = _mm256_castps128_ps256(_mm_loadu_ps(p + 4));
  __m256 m25 = _mm256_castps128_ps256(_mm_loadu_ps(p + 8));
  m03 = _mm256_insertf128_ps(m03, _mm_loadu_ps(p + 12), 1);
  m14 = _mm256_insertf128_ps(m14, _mm_loadu_ps(p + 16), 1);
  m25 = _mm256_insertf128_ps(m25, _mm_loadu_ps(p + 20), 1);
  const __m256 xy = _mm256_shuffle_ps(m14, m25, _MM_SHUFFLE(2, 1, 3, 2));
  const __m256 yz = _mm256_shuffle_ps(m03, m14, _MM_SHUFFLE(1, 0, 2, 1));
  x = _mm256_shuffle_ps(m03, xy, _MM_SHUFFLE(2, 0, 3, 0));
  y = _mm256_shuffle_ps(yz, xy, _MM_SHUFFLE(3, 1, 2, 0));
  z = _mm256_shuffle_ps(yz, m25, _MM_SHUFFLE(3, 0, 3, 1));
}

inline void store_aos8(float* p, __m256 x, __m256 y, __m256 z) {
  const __m256 rxy = _mm256_shuffle_ps(x, y, _MM_SHUFFLE(2, 0, 2, 0));
  const __m256 ryz = _mm256_shuffle_ps(y, z, _MM_SHUFFLE(3, 1, 3, 1));
  const __m256 rzx = _mm256_shuffle_ps(z, x, _MM_SHUFFLE(3, 1, 2, 0));
  const __m256 r03 = _mm256_shuffle_ps(rxy, rzx, _MM_SHUFFLE(2, 0, 2, 0));
  const __m256 r14 = _mm256_shuffle_ps(ryz, rxy, _MM_SHUFFLE(3, 1, 2, 0));
  const __m256 r25 = _mm256_shuffle_ps(rzx, ryz, _MM_SHUFFLE(3, 1, 3, 1));
  _mm_storeu_ps(p + 0, _mm256_castps256_ps128(r03));
  _mm_storeu_ps(p + 4, _mm256_castps256_ps128(r14));
  _mm_storeu_ps(p + 8, _mm256_castps256_ps128(r25));
  _mm_storeu_ps(p + 12, _mm256_extractf128_ps(r03, 1));
  _mm_storeu_ps(p + 16, _mm256_extractf128_ps(r14, 1));
  _mm_storeu_ps(p + 20, _mm256_extractf128_ps(r25, 1));
}

}  // namespace

void eval_rgb_batch_avx2(const void* sh, const float* in, std::size_t count, float* o) {
  const Folded f = fold(sh);
  std::size_t k = 0;
  for (; k + 8 <= count; k += 8) {
    __m256 x, y, z;
    load_aos8(in + 3 * k, x, y, z);
    const Monomials m = monomials(x, y, z);
    store_aos8(o + 3 * k, channel(f.k[0], m), channel(f.k[1], m), channel(f.k[2], m));
  }
  for (; k < count; ++k) {
    const float* d = in + 3 * k;
    for (int ch = 0; ch < 3; ++ch) o[3 * k + static_cast<std::size_t>(ch)] = channel_scalar(f.k[ch], d[0], d[1], d[2]);
  }
}

void eval_rgb_batch_soa_avx2(const void* sh, const float* nx, const float* ny, const float* nz, std::size_t count,
                             float* r, float* g, float* b) {
  const Folded f = fold(sh);
  std::size_t k = 0;
  for (; k + 8 <= count; k += 8) {
    const Monomials m = monomials(_mm256_loadu_ps(nx + k), _mm256_loadu_ps(ny + k), _mm256_loadu_ps(nz + k));
    _mm256_storeu_ps(r + k, channel(f.k[0], m));
    _mm256_storeu_ps(g + k, channel(f.k[1], m));
    _mm256_storeu_ps(b + k, channel(f.k[2], m));
  }
  for (; k < count; ++k) {
    r[k] = channel_scalar(f.k[0], nx[k], ny[k], nz[k]);
    g[k] = channel_scalar(f.k[1], nx[k], ny[k], nz[k]);
    b[k] = channel_scalar(f.k[2], nx[k], ny[k], nz[k]);
  }
}

void sh_basis_batch_soa_avx2(const float* x, const float* y, const float* z, std::size_t count, float* out,
                             std::size_t stride) {
  const __m256 y00 = _mm256_set1_ps(static_cast<float>(kShY00));
  const __m256 y1 = _mm256_set1_ps(static_cast<float>(kShY1));
  const __m256 ny1 = _mm256_set1_ps(-static_cast<float>(kShY1));
  const __m256 y2a = _mm256_set1_ps(static_cast<float>(kShY2a));
  const __m256 ny2a = _mm256_set1_ps(-static_cast<float>(kShY2a));
  const __m256 y20 = _mm256_set1_ps(static_cast<float>(kShY20));
  const __m256 y22 = _mm256_set1_ps(static_cast<float>(kShY22));
  const __m256 three = _mm256_set1_ps(3.0f), one = _mm256_set1_ps(1.0f);
  std::size_t k = 0;
  for (; k + 8 <= count; k += 8) {
    const __m256 vx = _mm256_loadu_ps(x + k), vy = _mm256_loadu_ps(y + k), vz = _mm256_loadu_ps(z + k);
    _mm256_storeu_ps(out + k, y00);
    _mm256_storeu_ps(out + stride + k, _mm256_mul_ps(ny1, vy));
    _mm256_storeu_ps(out + 2 * stride + k, _mm256_mul_ps(y1, vz));
    _mm256_storeu_ps(out + 3 * stride + k, _mm256_mul_ps(ny1, vx));
    _mm256_storeu_ps(out + 4 * stride + k, _mm256_mul_ps(_mm256_mul_ps(y2a, vx), vy));
    _mm256_storeu_ps(out + 5 * stride + k, _mm256_mul_ps(_mm256_mul_ps(ny2a, vy), vz));
    _mm256_storeu_ps(out + 6 * stride + k, _mm256_mul_ps(y20, _mm256_fmsub_ps(_mm256_mul_ps(three, vz), vz, one)));
    _mm256_storeu_ps(out + 7 * stride + k, _mm256_mul_ps(_mm256_mul_ps(ny2a, vx), vz));
    _mm256_storeu_ps(out + 8 * stride + k, _mm256_mul_ps(y22, _mm256_fmsub_ps(vx, vx, _mm256_mul_ps(vy, vy))));
  }
  const auto c0 = static_cast<float>(kShY00), c1 = static_cast<float>(kShY1), c2a = static_cast<float>(kShY2a);
  const auto c20 = static_cast<float>(kShY20), c22 = static_cast<float>(kShY22);
  for (; k < count; ++k) {
    const float dx = x[k], dy = y[k], dz = z[k];
    out[k] = c0;
    out[stride + k] = -c1 * dy;
    out[2 * stride + k] = c1 * dz;
    out[3 * stride + k] = -c1 * dx;
    out[4 * stride + k] = c2a * dx * dy;
    out[5 * stride + k] = -c2a * dy * dz;
    out[6 * stride + k] = c20 * (3.0f * dz * dz - 1.0f);
    out[7 * stride + k] = -c2a * dx * dz;
    out[8 * stride + k] = c22 * (dx * dx - dy * dy);
  }
}

}  // namespace probekit::detail
