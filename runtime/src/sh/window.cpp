// SH windowing (Hann, Lanczos) and deringing with an exact irradiance minimum.
//
// The irradiance of an L2 SH channel is E(n) = E_avg + g.n + n^T Q n on the unit sphere
// (band 1 a linear form, band 2 a traceless quadratic form; see runtime/src/sh/rotate.cpp for the mapping
// of coefficients to g and Q). Minimising g.n + n^T Q n over |n| = 1 is the trust-region
// subproblem: in the eigenbasis of Q (eigenvalues l_i, b = V^T g / 2) the minimum is the
// maximum over mu < l_min of the concave dual d(mu) = mu - sum b_i^2 / (l_i - mu), reached at
// the root of sum b_i^2 / (l_i - mu)^2 = 1 (the secular equation; More & Sorensen 1983). Every
// d(mu) with mu < l_min is a lower bound, so rounding can only make the bound slightly loose,
// never wrong.
#include "probekit/runtime/sh/window.h"

#include <algorithm>
#include <cmath>

#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/eval.h"

namespace probekit {
namespace {

struct Sym3 {
  double a[3][3];
};

// Jacobi eigendecomposition of a symmetric 3x3 matrix: values ascending, vectors as columns.
void eigen_sym3(Sym3 m, double values[3], double vectors[3][3]) {
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = std::fabs(m.a[0][1]) + std::fabs(m.a[0][2]) + std::fabs(m.a[1][2]);
    const double scale = std::fabs(m.a[0][0]) + std::fabs(m.a[1][1]) + std::fabs(m.a[2][2]) + off;
    if (off <= 1e-300 || off <= scale * 1e-18) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        const double apq = m.a[p][q];
        if (std::fabs(apq) <= 1e-300) continue;
        const double theta = (m.a[q][q] - m.a[p][p]) / (2.0 * apq);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < 3; ++k) {  // A <- J^T A J
          const double akp = m.a[k][p], akq = m.a[k][q];
          m.a[k][p] = c * akp - s * akq;
          m.a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {
          const double apk = m.a[p][k], aqk = m.a[q][k];
          m.a[p][k] = c * apk - s * aqk;
          m.a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int j) { return m.a[i][i] < m.a[j][j]; });
  for (int k = 0; k < 3; ++k) {
    values[k] = m.a[order[k]][order[k]];
    for (int r = 0; r < 3; ++r) vectors[r][k] = v[r][order[k]];
  }
}

struct SphereMin {
  double lower = 0.0;  // a lower bound of min over |n| = 1 of g.n + n^T Q n (tight)
  double n[3] = {0, 0, 1};
};

// Minimum of g.n + n^T Q n on the unit sphere, given Q's eigendecomposition.
SphereMin sphere_min(const double lambda[3], const double vec[3][3], const double g[3]) {
  double b[3];
  for (int i = 0; i < 3; ++i) b[i] = 0.5 * (vec[0][i] * g[0] + vec[1][i] * g[1] + vec[2][i] * g[2]);
  const double bnorm = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  SphereMin out;
  double y[3] = {1, 0, 0};
  if (!(bnorm > 0.0)) {
    out.lower = lambda[0];
  } else {
    const auto phi = [&](double mu) {
      double s = 0.0;
      for (int i = 0; i < 3; ++i) s += b[i] * b[i] / ((lambda[i] - mu) * (lambda[i] - mu));
      return s - 1.0;
    };
    const auto dual = [&](double mu) {
      double s = mu;
      for (int i = 0; i < 3; ++i) s -= b[i] * b[i] / (lambda[i] - mu);
      return s;
    };
    // phi increases on (-inf, l0); phi(l0 - |b|) <= 0. The root is in [l0 - |b|, l0).
    // Newton on psi(mu) = 1 - 1/sqrt(s(mu)), s = sum b_i^2/(l_i - mu)^2, which is nearly
    // linear in mu (More & Sorensen), kept inside the bracket [lo, hi] by bisection steps.
    double lo = lambda[0] - bnorm, hi = lambda[0];
    double mu = lo;
    for (int it = 0; it < 100 && hi - lo > 0.0; ++it) {
      double sum = 0.0, dsum = 0.0;
      for (int i = 0; i < 3; ++i) {
        const double inv = 1.0 / (lambda[i] - mu);
        const double t = b[i] * b[i] * inv * inv;
        sum += t;
        dsum += 2.0 * t * inv;
      }
      if (sum - 1.0 > 0.0) {
        hi = mu;
      } else {
        lo = mu;
      }
      const double root = std::sqrt(sum);
      const double psi = 1.0 - 1.0 / root, dpsi = 0.5 * dsum / (sum * root);
      if (std::fabs(psi) <= 1e-14) break;  // |y| = 1 to double precision: mu is the root
      double next = dpsi > 0.0 ? mu - psi / dpsi : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (next <= lo || next >= hi) break;
      const bool converged = std::fabs(next - mu) <= 1e-15 * (std::fabs(mu) + bnorm);
      mu = next;
      if (converged) break;
    }
    (void)phi;
    // mu < l0 always (every iterate lies strictly inside the bracket), so dual(mu) is a lower
    // bound; at the root it is the minimum.
    out.lower = dual(mu);
    // The minimiser y_i = -b_i / (l_i - mu); in the "hard case" (b_0 ~ 0) fill y_0 to unit length.
    double len2 = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double d = lambda[i] - mu;
      y[i] = d > 0.0 ? -b[i] / d : 0.0;
      len2 += y[i] * y[i];
    }
    if (len2 < 1.0) {  // hard case: the rest of the unit length goes along the first eigenvector
      const double rest = len2 - y[0] * y[0];
      y[0] = (y[0] >= 0.0 ? 1.0 : -1.0) * std::sqrt(std::max(0.0, 1.0 - rest));
    }
    len2 = y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
    const double inv = len2 > 0.0 ? 1.0 / std::sqrt(len2) : 0.0;
    for (double& c : y) c *= inv;
    if (!(len2 > 0.0)) y[0] = 1.0;
  }
  for (int r = 0; r < 3; ++r) out.n[r] = vec[r][0] * y[0] + vec[r][1] * y[1] + vec[r][2] * y[2];
  return out;
}

// g and Q of E(n) - E_avg for one channel of radiance SH (cosine factors applied here).
void irradiance_forms(const Sh9& c, double& e_avg, double g[3], Sym3& q) {
  const double a1 = kShCosineLobeD[1], a2 = kShCosineLobeD[2];
  e_avg = kShCosineLobeD[0] * kShY00 * static_cast<double>(c[0]);
  const double c1 = static_cast<double>(c[1]), c2 = static_cast<double>(c[2]), c3 = static_cast<double>(c[3]);
  const double c4 = static_cast<double>(c[4]), c5 = static_cast<double>(c[5]), c6 = static_cast<double>(c[6]);
  const double c7 = static_cast<double>(c[7]), c8 = static_cast<double>(c[8]);
  g[0] = -a1 * kShY1 * c3;
  g[1] = -a1 * kShY1 * c1;
  g[2] = a1 * kShY1 * c2;
  const double qxx = a2 * (-kShY20 * c6 + kShY22 * c8);
  const double qyy = a2 * (-kShY20 * c6 - kShY22 * c8);
  const double qzz = a2 * 2.0 * kShY20 * c6;
  const double qxy = a2 * 0.5 * kShY2a * c4;
  const double qyz = -a2 * 0.5 * kShY2a * c5;
  const double qxz = -a2 * 0.5 * kShY2a * c7;
  q = {{{qxx, qxy, qxz}, {qxy, qyy, qyz}, {qxz, qyz, qzz}}};
}

Vec3 to_vec3(const double n[3]) {
  return {static_cast<float>(n[0]), static_cast<float>(n[1]), static_cast<float>(n[2])};
}

struct ChannelExtrema {
  double e_avg, min_h, max_h;
  Vec3 argmin, argmax;
};

ChannelExtrema channel_extrema(const Sh9& c, bool want_max = true) {
  double e_avg, g[3];
  Sym3 q;
  irradiance_forms(c, e_avg, g, q);
  double lambda[3], vec[3][3];
  eigen_sym3(q, lambda, vec);
  const SphereMin lo = sphere_min(lambda, vec, g);
  if (!want_max) return {e_avg, lo.lower, 0.0, to_vec3(lo.n), Vec3{}};
  // max f = -min(-f): negate Q (eigenvalues reverse) and g.
  const double nl[3] = {-lambda[2], -lambda[1], -lambda[0]};
  double nv[3][3];
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) nv[r][k] = vec[r][2 - k];
  }
  const double ng[3] = {-g[0], -g[1], -g[2]};
  const SphereMin hi = sphere_min(nl, nv, ng);
  return {e_avg, lo.lower, -hi.lower, to_vec3(lo.n), to_vec3(hi.n)};
}

}  // namespace

ShWindow sh_window_hann(float width) {
  ShWindow w{1.0f, 0.0f, 0.0f};
  for (int l = 1; l <= 2; ++l) {
    if (static_cast<float>(l) < width) {
      w[static_cast<std::size_t>(l)] =
          static_cast<float>(0.5 * (1.0 + std::cos(kPiD * l / static_cast<double>(width))));
    }
  }
  return w;
}

ShWindow sh_window_lanczos(float width) {
  ShWindow w{1.0f, 0.0f, 0.0f};
  for (int l = 1; l <= 2; ++l) {
    if (static_cast<float>(l) < width) {
      const double x = kPiD * l / static_cast<double>(width);
      w[static_cast<std::size_t>(l)] = static_cast<float>(std::sin(x) / x);
    }
  }
  return w;
}

Sh9 apply_window(const Sh9& sh, const ShWindow& w) {
  Sh9 out;
  for (int i = 0; i < kShCoeffCount; ++i) out[i] = sh[i] * w[static_cast<std::size_t>(sh_band(i))];
  return out;
}

RadianceSh apply_window(const RadianceSh& sh, const ShWindow& w) {
  RadianceSh out;
  for (std::size_t c = 0; c < 3; ++c) out.ch[c] = apply_window(sh.ch[c], w);
  return out;
}

ShIrradianceExtrema sh_irradiance_extrema(const RadianceSh& sh) {
  ShIrradianceExtrema out;
  for (int c = 0; c < 3; ++c) {
    const ChannelExtrema e = channel_extrema(sh.ch[static_cast<std::size_t>(c)]);
    out.min[c] = static_cast<float>(e.e_avg + e.min_h);
    out.max[c] = static_cast<float>(e.e_avg + e.max_h);
    out.argmin[c] = e.argmin;
    out.argmax[c] = e.argmax;
  }
  return out;
}

RadianceSh dering_sh(const RadianceSh& sh, float margin, Vec3* scale) {
  RadianceSh out = sh;
  Vec3 t_all{1, 1, 1};
  const double m = std::clamp(static_cast<double>(margin), 0.0, 1.0);
  for (int c = 0; c < 3; ++c) {
    const Sh9& ch = sh.ch[static_cast<std::size_t>(c)];
    const ChannelExtrema e = channel_extrema(ch, false);
    double t = 1.0;
    if (!(e.e_avg > 0.0)) {
      t = 0.0;  // black (or negative) mean: only the constant term can be kept
    } else if (e.e_avg + e.min_h < m * e.e_avg) {
      // E_t(n) = E_avg + t h(n) >= E_avg + t min h = m E_avg.
      t = std::clamp((1.0 - m) * e.e_avg / -e.min_h, 0.0, 1.0);
      // Round t down a little so the float coefficients cannot undo the margin.
      t *= 1.0 - 1e-6;
    }
    if (t < 1.0) {
      Sh9& o = out.ch[static_cast<std::size_t>(c)];
      for (int i = 1; i < kShCoeffCount; ++i) o[i] = static_cast<float>(static_cast<double>(ch[i]) * t);
    }
    t_all[c] = static_cast<float>(t);
  }
  if (scale != nullptr) *scale = t_all;
  return out;
}

}  // namespace probekit
