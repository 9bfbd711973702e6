// Affine transforms in double precision for flattening node hierarchies.
//
// Node transforms are composed in double so that deep hierarchies and large coordinates lose
// no more precision than the final float positions have. Conventions match core/math.h: matrices
// multiply column vectors, p' = L p + t. glTF node matrices are stored column-major; TRS means
// T * R * S (glTF 2.0 section 3.5.3).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

#include "probekit/runtime/core/math.h"

namespace probekit::scene::detail {

struct Affine {
  // Row-major 3x4: linear part in columns 0..2, translation in column 3.
  std::array<std::array<double, 4>, 3> m{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};

  static Affine identity() { return {}; }

  // From glTF's 16 column-major numbers (the last row, always 0 0 0 1 in glTF, is ignored).
  static Affine from_column_major(const double* v) {
    Affine a;
    for (std::size_t r = 0; r < 3; ++r) {
      for (std::size_t c = 0; c < 4; ++c) a.m[r][c] = v[c * 4 + r];
    }
    return a;
  }

  // T * R * S with a unit quaternion (x, y, z, w).
  static Affine from_trs(const std::array<double, 3>& t, const std::array<double, 4>& q,
                         const std::array<double, 3>& s) {
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    const double rot[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                              {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                              {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
    Affine a;
    for (std::size_t r = 0; r < 3; ++r) {
      for (std::size_t c = 0; c < 3; ++c) a.m[r][c] = rot[r][c] * s[c];
      a.m[r][3] = t[r];
    }
    return a;
  }

  double linear(int r, int c) const { return m[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)]; }

  double determinant() const {
    return linear(0, 0) * (linear(1, 1) * linear(2, 2) - linear(1, 2) * linear(2, 1)) -
           linear(0, 1) * (linear(1, 0) * linear(2, 2) - linear(1, 2) * linear(2, 0)) +
           linear(0, 2) * (linear(1, 0) * linear(2, 1) - linear(1, 1) * linear(2, 0));
  }

  Vec3 apply_point(const Vec3& p) const {
    const double x = p.x, y = p.y, z = p.z;
    return {static_cast<float>(m[0][0] * x + m[0][1] * y + m[0][2] * z + m[0][3]),
            static_cast<float>(m[1][0] * x + m[1][1] * y + m[1][2] * z + m[1][3]),
            static_cast<float>(m[2][0] * x + m[2][1] * y + m[2][2] * z + m[2][3])};
  }
  Vec3 apply_vector(const Vec3& v) const {
    const double x = v.x, y = v.y, z = v.z;
    return {static_cast<float>(m[0][0] * x + m[0][1] * y + m[0][2] * z),
            static_cast<float>(m[1][0] * x + m[1][1] * y + m[1][2] * z),
            static_cast<float>(m[2][0] * x + m[2][1] * y + m[2][2] * z)};
  }
  Vec3 translation() const {
    return {static_cast<float>(m[0][3]), static_cast<float>(m[1][3]), static_cast<float>(m[2][3])};
  }
  // The matrix that transforms normals: the inverse transpose of the linear part, computed as
  // the cofactor matrix times the sign of the determinant (the inverse transpose is the cofactor
  // matrix divided by the determinant; normals are renormalised after use, so only the sign of
  // the divisor matters, and the cofactors exist for singular transforms too). Under a mirror
  // (negative determinant) this keeps normals pointing out of the mirrored surface, consistent
  // with the flipped winding of mirrored meshes.
  Mat3 normal_matrix() const {
    auto a = [&](int r, int c) { return linear(r, c); };
    const double cof[3][3] = {{a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1), a(1, 2) * a(2, 0) - a(1, 0) * a(2, 2),
                               a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0)},
                              {a(0, 2) * a(2, 1) - a(0, 1) * a(2, 2), a(0, 0) * a(2, 2) - a(0, 2) * a(2, 0),
                               a(0, 1) * a(2, 0) - a(0, 0) * a(2, 1)},
                              {a(0, 1) * a(1, 2) - a(0, 2) * a(1, 1), a(0, 2) * a(1, 0) - a(0, 0) * a(1, 2),
                               a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0)}};
    // Scale to keep values near 1 for tiny or huge transforms (float range).
    double largest = 0.0;
    for (const auto& row : cof) {
      for (double v : row) largest = std::fmax(largest, std::fabs(v));
    }
    const double s = (largest > 0.0 ? 1.0 / largest : 1.0) * (determinant() < 0.0 ? -1.0 : 1.0);
    Mat3 out;
    for (std::size_t r = 0; r < 3; ++r) {
      for (std::size_t c = 0; c < 3; ++c) out.m[r][c] = static_cast<float>(cof[r][c] * s);
    }
    return out;
  }
  bool finite() const {
    for (const auto& row : m) {
      for (double v : row) {
        if (!std::isfinite(v)) return false;
      }
    }
    return true;
  }
};

// a * b (apply b first).
inline Affine operator*(const Affine& a, const Affine& b) {
  Affine out;
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 4; ++c) {
      double v = a.m[r][0] * b.m[0][c] + a.m[r][1] * b.m[1][c] + a.m[r][2] * b.m[2][c];
      if (c == 3) v += a.m[r][3];
      out.m[r][c] = v;
    }
  }
  return out;
}

// The unit quaternion of a rotation matrix (orthonormal, determinant +1), by Shepperd's method:
// take the square root of the largest of the four diagonal combinations, so no division by a
// small number happens.
inline Quat quat_from_rotation(const Mat3& r) {
  auto d = [&](std::size_t row, std::size_t col) { return static_cast<double>(r.m[row][col]); };
  const double m00 = d(0, 0), m11 = d(1, 1), m22 = d(2, 2);
  const double trace = m00 + m11 + m22;
  double x, y, z, w;
  if (trace >= m00 && trace >= m11 && trace >= m22) {
    const double s = 2.0 * std::sqrt(std::fmax(0.0, 1.0 + trace));
    w = 0.25 * s;
    x = (d(2, 1) - d(1, 2)) / s;
    y = (d(0, 2) - d(2, 0)) / s;
    z = (d(1, 0) - d(0, 1)) / s;
  } else if (m00 >= m11 && m00 >= m22) {
    const double s = 2.0 * std::sqrt(std::fmax(0.0, 1.0 + m00 - m11 - m22));
    x = 0.25 * s;
    w = (d(2, 1) - d(1, 2)) / s;
    y = (d(0, 1) + d(1, 0)) / s;
    z = (d(0, 2) + d(2, 0)) / s;
  } else if (m11 >= m22) {
    const double s = 2.0 * std::sqrt(std::fmax(0.0, 1.0 - m00 + m11 - m22));
    y = 0.25 * s;
    w = (d(0, 2) - d(2, 0)) / s;
    x = (d(0, 1) + d(1, 0)) / s;
    z = (d(1, 2) + d(2, 1)) / s;
  } else {
    const double s = 2.0 * std::sqrt(std::fmax(0.0, 1.0 - m00 - m11 + m22));
    z = 0.25 * s;
    w = (d(1, 0) - d(0, 1)) / s;
    x = (d(0, 2) + d(2, 0)) / s;
    y = (d(1, 2) + d(2, 1)) / s;
  }
  // One sign per rotation (w >= 0), so equal boxes compare equal.
  if (w < 0.0) {
    x = -x;
    y = -y;
    z = -z;
    w = -w;
  }
  return normalize(Quat{static_cast<float>(x), static_cast<float>(y), static_cast<float>(z), static_cast<float>(w)});
}

}  // namespace probekit::scene::detail
