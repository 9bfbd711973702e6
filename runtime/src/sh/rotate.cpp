// L2 SH rotation through the linear (band 1) and traceless quadratic (band 2) forms; see
// sh/rotate.h for the derivation.
#include "probekit/runtime/sh/rotate.h"

#include "probekit/runtime/sh/basis.h"

namespace probekit {
namespace {

constexpr auto kY2a = static_cast<float>(kShY2a);  // xy, yz, xz terms
constexpr auto kY20 = static_cast<float>(kShY20);  // (3z^2 - 1) = (2z^2 - x^2 - y^2) on the sphere
constexpr auto kY22 = static_cast<float>(kShY22);  // x^2 - y^2

// Band 1: with f1(d) = k (g . d), g = (-c3, -c1, c2) (k = Y1 cancels), g' = R g.
inline void rotate_band1(const float* c, const Mat3& r, float* out) {
  const float gx = -c[3], gy = -c[1], gz = c[2];
  const auto& m = r.m;
  const float x = m[0][0] * gx + m[0][1] * gy + m[0][2] * gz;
  const float y = m[1][0] * gx + m[1][1] * gy + m[1][2] * gz;
  const float z = m[2][0] * gx + m[2][1] * gy + m[2][2] * gz;
  out[1] = -y;
  out[2] = z;
  out[3] = -x;
}

// Band 2: f2(d) = d^T Q d with
//   Qxx = -Y20 c6 + Y22 c8, Qyy = -Y20 c6 - Y22 c8, Qzz = 2 Y20 c6,
//   Qxy = Y2a c4 / 2, Qyz = -Y2a c5 / 2, Qxz = -Y2a c7 / 2.
// Q' = R Q R^T; entry (i, j) is row_i(R) . Q row_j(R). Coefficients back:
//   c4 = 2 Q'xy / Y2a, c5 = -2 Q'yz / Y2a, c7 = -2 Q'xz / Y2a, c6 = Q'zz / (2 Y20),
//   c8 = (Q'xx - Q'yy) / (2 Y22) = (2 Q'xx + Q'zz) / (2 Y22)  (trace 0).
inline void rotate_band2(const float* c, const Mat3& r, float* out) {
  const float qxx = -kY20 * c[6] + kY22 * c[8];
  const float qyy = -kY20 * c[6] - kY22 * c[8];
  const float qzz = 2.0f * kY20 * c[6];
  const float qxy = 0.5f * kY2a * c[4];
  const float qyz = -0.5f * kY2a * c[5];
  const float qxz = -0.5f * kY2a * c[7];
  const auto& m = r.m;
  // Q times rows 0 and 2 of R (Q symmetric, so Q r = rows of Q dotted with r).
  const auto qmul = [&](const std::array<float, 3>& v, float& a, float& b, float& cc) {
    a = qxx * v[0] + qxy * v[1] + qxz * v[2];
    b = qxy * v[0] + qyy * v[1] + qyz * v[2];
    cc = qxz * v[0] + qyz * v[1] + qzz * v[2];
  };
  float a0, a1, a2, b0, b1, b2;
  qmul(m[0], a0, a1, a2);  // Q r0
  qmul(m[2], b0, b1, b2);  // Q r2
  const float pxx = m[0][0] * a0 + m[0][1] * a1 + m[0][2] * a2;
  const float pxy = m[1][0] * a0 + m[1][1] * a1 + m[1][2] * a2;
  const float pxz = m[2][0] * a0 + m[2][1] * a1 + m[2][2] * a2;
  const float pyz = m[1][0] * b0 + m[1][1] * b1 + m[1][2] * b2;
  const float pzz = m[2][0] * b0 + m[2][1] * b1 + m[2][2] * b2;
  constexpr float inv_y2a = 1.0f / kY2a, inv_y20 = 1.0f / kY20, inv_y22 = 1.0f / kY22;
  out[4] = 2.0f * pxy * inv_y2a;
  out[5] = -2.0f * pyz * inv_y2a;
  out[6] = 0.5f * pzz * inv_y20;
  out[7] = -2.0f * pxz * inv_y2a;
  out[8] = (pxx + 0.5f * pzz) * inv_y22;
}

#if defined(__GNUC__) || defined(__clang__)
// The three channels side by side in the lanes of a 4-float vector (GCC/Clang vector
// extensions: SSE on x86-64, NEON on ARM, scalar code elsewhere), so one pass of the formulas
// above rotates R, G and B at once: about 2x faster than three single-channel rotations.
using V4 = float __attribute__((vector_size(16)));

template <ShMeaning M>
ShRgb<M> rotate_rgb(const ShRgb<M>& sh, const Mat3& r) {
  V4 c[9];
  for (int i = 1; i < 9; ++i) c[i] = V4{sh.at(0, i), sh.at(1, i), sh.at(2, i), 0.0f};
  const auto& m = r.m;
  V4 o[9];
  {
    const V4 gx = -c[3], gy = -c[1], gz = c[2];
    o[3] = -(m[0][0] * gx + m[0][1] * gy + m[0][2] * gz);
    o[1] = -(m[1][0] * gx + m[1][1] * gy + m[1][2] * gz);
    o[2] = m[2][0] * gx + m[2][1] * gy + m[2][2] * gz;
  }
  const V4 qxx = -kY20 * c[6] + kY22 * c[8];
  const V4 qyy = -kY20 * c[6] - kY22 * c[8];
  const V4 qzz = 2.0f * kY20 * c[6];
  const V4 qxy = 0.5f * kY2a * c[4];
  const V4 qyz = -0.5f * kY2a * c[5];
  const V4 qxz = -0.5f * kY2a * c[7];
  const V4 a0 = qxx * m[0][0] + qxy * m[0][1] + qxz * m[0][2];
  const V4 a1 = qxy * m[0][0] + qyy * m[0][1] + qyz * m[0][2];
  const V4 a2 = qxz * m[0][0] + qyz * m[0][1] + qzz * m[0][2];
  const V4 b0 = qxx * m[2][0] + qxy * m[2][1] + qxz * m[2][2];
  const V4 b1 = qxy * m[2][0] + qyy * m[2][1] + qyz * m[2][2];
  const V4 b2 = qxz * m[2][0] + qyz * m[2][1] + qzz * m[2][2];
  const V4 pxx = m[0][0] * a0 + m[0][1] * a1 + m[0][2] * a2;
  const V4 pxy = m[1][0] * a0 + m[1][1] * a1 + m[1][2] * a2;
  const V4 pxz = m[2][0] * a0 + m[2][1] * a1 + m[2][2] * a2;
  const V4 pyz = m[1][0] * b0 + m[1][1] * b1 + m[1][2] * b2;
  const V4 pzz = m[2][0] * b0 + m[2][1] * b1 + m[2][2] * b2;
  constexpr float inv_y2a = 1.0f / kY2a, inv_y20 = 1.0f / kY20, inv_y22 = 1.0f / kY22;
  o[4] = (2.0f * inv_y2a) * pxy;
  o[5] = (-2.0f * inv_y2a) * pyz;
  o[6] = (0.5f * inv_y20) * pzz;
  o[7] = (-2.0f * inv_y2a) * pxz;
  o[8] = (pxx + 0.5f * pzz) * inv_y22;
  ShRgb<M> out;
  for (int ch = 0; ch < 3; ++ch) {
    out.at(ch, 0) = sh.at(ch, 0);
    for (int i = 1; i < 9; ++i) out.at(ch, i) = o[i][ch];
  }
  return out;
}
#else
template <ShMeaning M>
ShRgb<M> rotate_rgb(const ShRgb<M>& sh, const Mat3& r) {
  ShRgb<M> out;
  for (std::size_t ch = 0; ch < 3; ++ch) out.ch[ch] = rotate_sh(sh.ch[ch], r);
  return out;
}
#endif

template <ShMeaning M>
ShRgb<M> apply_rgb(const ShRotation& rot, const ShRgb<M>& sh) {
#if defined(__GNUC__) || defined(__clang__)
  V4 c[9];
  for (int i = 1; i < 9; ++i) c[i] = V4{sh.at(0, i), sh.at(1, i), sh.at(2, i), 0.0f};
  V4 o[9];
  for (std::size_t row = 0; row < 3; ++row) {
    const auto& b = rot.band1[row];
    o[1 + row] = b[0] * c[1] + b[1] * c[2] + b[2] * c[3];
  }
  for (std::size_t row = 0; row < 5; ++row) {
    const auto& b = rot.band2[row];
    o[4 + row] = b[0] * c[4] + b[1] * c[5] + b[2] * c[6] + b[3] * c[7] + b[4] * c[8];
  }
  ShRgb<M> out;
  for (int ch = 0; ch < 3; ++ch) {
    out.at(ch, 0) = sh.at(ch, 0);
    for (int i = 1; i < 9; ++i) out.at(ch, i) = o[i][ch];
  }
  return out;
#else
  ShRgb<M> out;
  for (std::size_t ch = 0; ch < 3; ++ch) out.ch[ch] = rot.apply(sh.ch[ch]);
  return out;
#endif
}

}  // namespace

Sh9 rotate_sh(const Sh9& sh, const Mat3& r) {
  Sh9 out;
  out[0] = sh[0];
  rotate_band1(sh.c.data(), r, out.c.data());
  rotate_band2(sh.c.data(), r, out.c.data());
  return out;
}

RadianceSh rotate_sh(const RadianceSh& sh, const Mat3& r) { return rotate_rgb(sh, r); }
IrradianceSh rotate_sh(const IrradianceSh& sh, const Mat3& r) { return rotate_rgb(sh, r); }

ShRotation ShRotation::from_matrix(const Mat3& r) {
  // Column k of each block is the rotation of the k-th unit coefficient vector of that band.
  ShRotation rot;
  for (int k = 0; k < 3; ++k) {
    Sh9 e;
    e[1 + k] = 1.0f;
    const Sh9 t = rotate_sh(e, r);
    for (int row = 0; row < 3; ++row) {
      rot.band1[static_cast<std::size_t>(row)][static_cast<std::size_t>(k)] = t[1 + row];
    }
  }
  for (int k = 0; k < 5; ++k) {
    Sh9 e;
    e[4 + k] = 1.0f;
    const Sh9 t = rotate_sh(e, r);
    for (int row = 0; row < 5; ++row) {
      rot.band2[static_cast<std::size_t>(row)][static_cast<std::size_t>(k)] = t[4 + row];
    }
  }
  return rot;
}

Sh9 ShRotation::apply(const Sh9& sh) const {
  Sh9 out;
  out[0] = sh[0];
  for (std::size_t row = 0; row < 3; ++row) {
    const auto& b = band1[row];
    out[static_cast<int>(1 + row)] = b[0] * sh[1] + b[1] * sh[2] + b[2] * sh[3];
  }
  for (std::size_t row = 0; row < 5; ++row) {
    const auto& b = band2[row];
    out[static_cast<int>(4 + row)] = b[0] * sh[4] + b[1] * sh[5] + b[2] * sh[6] + b[3] * sh[7] + b[4] * sh[8];
  }
  return out;
}

RadianceSh ShRotation::apply(const RadianceSh& sh) const { return apply_rgb(*this, sh); }
IrradianceSh ShRotation::apply(const IrradianceSh& sh) const { return apply_rgb(*this, sh); }

}  // namespace probekit
