// Projection of cube maps and lat-long maps to L2 radiance SH.
//
// Both projections work row by row with per-row "moments" that keep the inner loop at six
// multiply-adds per channel and texel, whatever the face or row:
//
// Cube face, row y (v fixed), texel x (u varies): the face point is p = a u + (b v + c) = a u + e
// (sh/cubemap.h). Every L2 basis function is a homogeneous polynomial in p of degree l divided by
// |p|^l (Y6 too, as 3z^2 - 1 = (2 pz^2 - px^2 - py^2) / |p|^2 on the sphere). With the texel
// solid angle w and w1 = w / |p|, w2 = w / |p|^2, the row needs only the sums
//   S = sum w L, T0 = sum w1 L, T1 = sum w1 u L, U0 = sum w2 L, U1 = sum w2 u L, U2 = sum w2 u^2 L
// from which sum w1 L p_k = a_k T1 + e_k T0 and
// sum w2 L p_j p_k = a_j a_k U2 + (a_j e_k + a_k e_j) U1 + e_j e_k U0 follow exactly (in double).
// w, w1, w2 depend on u^2 and v^2 only, so one table of half a face serves all six faces.
//
// Lat-long row j (theta fixed), pixel i (phi varies): x = sin(theta) cos(phi), y = cos(theta),
// z = sin(theta) sin(phi) and the row weight is constant, so the row needs
//   sum L, sum c L, sum s L, sum c^2 L, sum s^2 L, sum s c L   (c = cos phi, s = sin phi).
//
// The moments are summed in float lanes over at most kProjectChunk texels and folded into
// double, so accuracy does not depend on the image size (see sh/project.h).
#include "probekit/runtime/sh/project.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <vector>

#include "kernels.h"
#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/half.h"
#include "probekit/runtime/sh/basis.h"
#include "probekit/runtime/sh/latlong.h"

namespace probekit {
namespace {

using detail::CubeRowWeights;
using detail::kProjectChunk;
using detail::LatLongRowWeights;

struct CubeTable {
  int size = 0;
  int half_rows = 0;              // rows 0 .. half_rows-1; row y uses row min(y, size-1-y)
  std::vector<float> w0, w1, w2;  // half_rows * size
  std::vector<float> u;           // size
};

struct LatLongTable {
  int width = 0;
  std::vector<float> c, s, cc, ss, sc;  // width each
};

// A small thread-safe cache of tables keyed by size, keeping the most recently used few.
template <class T>
class TableCache {
 public:
  template <class Build>
  std::shared_ptr<const T> get(int key, Build&& build) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (std::size_t k = 0; k < entries_.size(); ++k) {
        if (entries_[k].first == key) {
          auto hit = entries_[k];
          entries_.erase(entries_.begin() + static_cast<std::ptrdiff_t>(k));
          entries_.insert(entries_.begin(), hit);
          return hit.second;
        }
      }
    }
    std::shared_ptr<const T> table = build(key);  // built outside the lock
    std::lock_guard<std::mutex> lock(mutex_);
    entries_.insert(entries_.begin(), {key, table});
    if (entries_.size() > kKeep) entries_.pop_back();
    return table;
  }

 private:
  static constexpr std::size_t kKeep = 4;
  std::mutex mutex_;
  std::vector<std::pair<int, std::shared_ptr<const T>>> entries_;
};

std::shared_ptr<const CubeTable> build_cube_table(int n) {
  auto t = std::make_shared<CubeTable>();
  t->size = n;
  t->half_rows = (n + 1) / 2;
  const auto un = static_cast<std::size_t>(n);
  const auto rows = static_cast<std::size_t>(t->half_rows);
  t->w0.resize(rows * un);
  t->w1.resize(rows * un);
  t->w2.resize(rows * un);
  t->u.resize(un);
  for (int x = 0; x < n; ++x) t->u[static_cast<std::size_t>(x)] = static_cast<float>(cube_texel_coord(x, n));
  for (int y = 0; y < t->half_rows; ++y) {
    const double v = cube_texel_coord(y, n);
    for (int x = 0; x < n; ++x) {
      const double u = cube_texel_coord(x, n);
      const double w = cube_texel_solid_angle(x, y, n);
      const double r2 = 1.0 + u * u + v * v;
      const std::size_t k = static_cast<std::size_t>(y) * un + static_cast<std::size_t>(x);
      t->w0[k] = static_cast<float>(w);
      t->w1[k] = static_cast<float>(w / std::sqrt(r2));
      t->w2[k] = static_cast<float>(w / r2);
    }
  }
  return t;
}

std::shared_ptr<const LatLongTable> build_latlong_table(int width) {
  auto t = std::make_shared<LatLongTable>();
  t->width = width;
  const auto uw = static_cast<std::size_t>(width);
  t->c.resize(uw);
  t->s.resize(uw);
  t->cc.resize(uw);
  t->ss.resize(uw);
  t->sc.resize(uw);
  for (std::size_t i = 0; i < uw; ++i) {
    const double phi = 2.0 * kPiD * (static_cast<double>(i) + 0.5) / width - kPiD;
    const double c = std::cos(phi), s = std::sin(phi);
    t->c[i] = static_cast<float>(c);
    t->s[i] = static_cast<float>(s);
    t->cc[i] = static_cast<float>(c * c);
    t->ss[i] = static_cast<float>(s * s);
    t->sc[i] = static_cast<float>(s * c);
  }
  return t;
}

std::shared_ptr<const CubeTable> cube_table(int n) {
  static TableCache<CubeTable> cache;
  return cache.get(n, build_cube_table);
}
std::shared_ptr<const LatLongTable> latlong_table(int width) {
  static TableCache<LatLongTable> cache;
  return cache.get(width, build_latlong_table);
}

// Portable moment kernels: double sums, non-finite channel values skipped.
void cube_moments_scalar(const float* rgb, std::size_t n, const CubeRowWeights& w, double m[3][6]) {
  for (std::size_t k = 0; k < n; ++k) {
    const double w0 = static_cast<double>(w.w0[k]), w1 = static_cast<double>(w.w1[k]);
    const double w2 = static_cast<double>(w.w2[k]), u = static_cast<double>(w.u[k]);
    const double wt[6] = {w0, w1, w1 * u, w2, w2 * u, w2 * u * u};
    for (std::size_t ch = 0; ch < 3; ++ch) {
      const float l = rgb[3 * k + ch];
      if (!std::isfinite(l)) continue;
      for (int j = 0; j < 6; ++j) m[ch][j] += wt[j] * static_cast<double>(l);
    }
  }
}

void latlong_moments_scalar(const float* rgb, std::size_t n, const LatLongRowWeights& w, double m[3][6]) {
  for (std::size_t k = 0; k < n; ++k) {
    const double wt[6] = {1.0,
                          static_cast<double>(w.c[k]),
                          static_cast<double>(w.s[k]),
                          static_cast<double>(w.cc[k]),
                          static_cast<double>(w.ss[k]),
                          static_cast<double>(w.sc[k])};
    for (std::size_t ch = 0; ch < 3; ++ch) {
      const float l = rgb[3 * k + ch];
      if (!std::isfinite(l)) continue;
      for (int j = 0; j < 6; ++j) m[ch][j] += wt[j] * static_cast<double>(l);
    }
  }
}

CubeRowWeights offset(const CubeRowWeights& w, std::size_t x) { return {w.w0 + x, w.w1 + x, w.w2 + x, w.u + x}; }
LatLongRowWeights offset(const LatLongRowWeights& w, std::size_t x) {
  return {w.c + x, w.s + x, w.cc + x, w.ss + x, w.sc + x};
}

void assert_valid(const EnvImageView& v) {
  PROBEKIT_ASSERT(v.pixels != nullptr && v.width > 0 && v.height > 0 && v.pixel_stride >= 3,
                  "an image view needs pixels, a positive size and at least 3 floats per pixel");
  PROBEKIT_ASSERT(v.row_stride == 0 || v.row_stride >= static_cast<std::size_t>(v.width) * v.pixel_stride,
                  "row_stride must be 0 or at least one row");
  (void)v;
}

std::size_t row_stride(const EnvImageView& v) {
  return v.row_stride != 0 ? v.row_stride : static_cast<std::size_t>(v.width) * v.pixel_stride;
}

// The moments of one image row, dispatched to the fastest kernel the CPU and the pixel layout
// allow. Layouts other than packed RGB go through a small float buffer.
template <class Weights, class F32Simd, class F16Simd, class F32Scalar>
void row_moments(const EnvImageView& img, int row, const Weights& weights, F32Simd f32_simd, F16Simd f16_simd,
                 F32Scalar f32_scalar, const CpuFeatures& cpu, double m[3][6]) {
  const std::size_t stride = img.pixel_stride;
  const std::size_t row_start = static_cast<std::size_t>(row) * row_stride(img);
  const auto width = static_cast<std::size_t>(img.width);
  float buffer[3 * kProjectChunk];
  for (std::size_t x0 = 0; x0 < width; x0 += kProjectChunk) {
    const std::size_t n = std::min(kProjectChunk, width - x0);
    const Weights w = offset(weights, x0);
    const std::size_t first = row_start + x0 * stride;
    const float* rgb = nullptr;
    if (img.format == PixelFormat::rgb_f32) {
      const float* src = static_cast<const float*>(img.pixels) + first;
      if (stride == 3) {
        rgb = src;
      } else {
        for (std::size_t k = 0; k < n; ++k) {
          for (std::size_t c = 0; c < 3; ++c) buffer[3 * k + c] = src[k * stride + c];
        }
        rgb = buffer;
      }
    } else {
      const std::uint16_t* src = static_cast<const std::uint16_t*>(img.pixels) + first;
      if (stride == 3 && cpu.f16c) {
        f16_simd(src, n, w, m);
        continue;
      }
      for (std::size_t k = 0; k < n; ++k) {
        for (std::size_t c = 0; c < 3; ++c) buffer[3 * k + c] = half_to_float(src[k * stride + c]);
      }
      rgb = buffer;
    }
    if (cpu.avx2) {
      f32_simd(rgb, n, w, m);
    } else {
      f32_scalar(rgb, n, w, m);
    }
  }
}

#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
constexpr auto kCubeF32 = detail::cube_moments_f32_avx2;
constexpr auto kCubeF16 = detail::cube_moments_f16_avx2;
constexpr auto kLatLongF32 = detail::latlong_moments_f32_avx2;
constexpr auto kLatLongF16 = detail::latlong_moments_f16_avx2;
#else
// Never called: kernel_features() reports no AVX2/F16C in builds without the kernels.
constexpr auto kCubeF32 = cube_moments_scalar;
void cube_f16_unavailable(const std::uint16_t*, std::size_t, const CubeRowWeights&, double[3][6]) {}
constexpr auto kCubeF16 = cube_f16_unavailable;
constexpr auto kLatLongF32 = latlong_moments_scalar;
void latlong_f16_unavailable(const std::uint16_t*, std::size_t, const LatLongRowWeights&, double[3][6]) {}
constexpr auto kLatLongF16 = latlong_f16_unavailable;
#endif

using Coeffs = std::array<double, 27>;

void fold_cube_row(const CubeFaceAxes& f, double v, const double m[3][6], Coeffs& out) {
  const double a[3] = {static_cast<double>(f.a.x), static_cast<double>(f.a.y), static_cast<double>(f.a.z)};
  const auto d = [](float x) { return static_cast<double>(x); };
  const double e[3] = {d(f.b.x) * v + d(f.c.x), d(f.b.y) * v + d(f.c.y), d(f.b.z) * v + d(f.c.z)};
  for (std::size_t ch = 0; ch < 3; ++ch) {
    const double s = m[ch][0], t0 = m[ch][1], t1 = m[ch][2], u0 = m[ch][3], u1 = m[ch][4], u2 = m[ch][5];
    const auto p = [&](int k) { return a[k] * t1 + e[k] * t0; };
    const auto q = [&](int j, int k) { return a[j] * a[k] * u2 + (a[j] * e[k] + a[k] * e[j]) * u1 + e[j] * e[k] * u0; };
    double* c = out.data() + 9 * ch;
    const double qxx = q(0, 0), qyy = q(1, 1), qzz = q(2, 2);
    c[0] += kShY00 * s;
    c[1] += -kShY1 * p(1);
    c[2] += kShY1 * p(2);
    c[3] += -kShY1 * p(0);
    c[4] += kShY2a * q(0, 1);
    c[5] += -kShY2a * q(1, 2);
    c[6] += kShY20 * (2.0 * qzz - qxx - qyy);
    c[7] += -kShY2a * q(0, 2);
    c[8] += kShY22 * (qxx - qyy);
  }
}

void fold_latlong_row(double w, double theta, const double m[3][6], Coeffs& out) {
  const double st = std::sin(theta), ct = std::cos(theta);
  for (std::size_t ch = 0; ch < 3; ++ch) {
    const double m0 = m[ch][0], mc = m[ch][1], ms = m[ch][2], mcc = m[ch][3], mss = m[ch][4], msc = m[ch][5];
    double* c = out.data() + 9 * ch;
    c[0] += w * kShY00 * m0;
    c[1] += -w * kShY1 * ct * m0;
    c[2] += w * kShY1 * st * ms;
    c[3] += -w * kShY1 * st * mc;
    c[4] += w * kShY2a * st * ct * mc;
    c[5] += -w * kShY2a * ct * st * ms;
    c[6] += w * kShY20 * (3.0 * st * st * mss - m0);
    c[7] += -w * kShY2a * st * st * msc;
    c[8] += w * kShY22 * (st * st * mcc - ct * ct * m0);
  }
}

RadianceSh to_float(const Coeffs& c) {
  RadianceSh sh;
  for (int ch = 0; ch < 3; ++ch) {
    for (int i = 0; i < 9; ++i) sh.at(ch, i) = static_cast<float>(c[static_cast<std::size_t>(9 * ch + i)]);
  }
  return sh;
}

}  // namespace

CubeMapView cube_from_vertical_strip(const EnvImageView& strip, CubeLayout layout) {
  assert_valid(strip);
  PROBEKIT_ASSERT(strip.height == 6 * strip.width, "a strip of faces is 6 faces high");
  CubeMapView cube;
  cube.layout = layout;
  const std::size_t rs = row_stride(strip);
  const std::size_t elem = strip.format == PixelFormat::rgb_f32 ? sizeof(float) : sizeof(std::uint16_t);
  for (int f = 0; f < 6; ++f) {
    EnvImageView face = strip;
    face.height = strip.width;
    face.row_stride = rs;
    face.pixels = static_cast<const unsigned char*>(strip.pixels) +
                  static_cast<std::size_t>(f) * static_cast<std::size_t>(strip.width) * rs * elem;
    cube.faces[static_cast<std::size_t>(f)] = face;
  }
  return cube;
}

std::array<double, 27> project_cubemap_double(const CubeMapView& cube, KernelChoice kernels) {
  const int n = cube.faces[0].width;
  for (const EnvImageView& f : cube.faces) {
    assert_valid(f);
    PROBEKIT_ASSERT(f.width == n && f.height == n, "every face must be n by n");
  }
  const std::shared_ptr<const CubeTable> table = cube_table(n);
  Coeffs out{};
  const auto un = static_cast<std::size_t>(n);
  for (int face = 0; face < 6; ++face) {
    const EnvImageView& img = cube.faces[static_cast<std::size_t>(face)];
    const CubeFaceAxes& axes = cube_face_axes(cube.layout, face);
    for (int y = 0; y < n; ++y) {
      const auto trow = static_cast<std::size_t>(std::min(y, n - 1 - y));
      const CubeRowWeights w{table->w0.data() + trow * un, table->w1.data() + trow * un, table->w2.data() + trow * un,
                             table->u.data()};
      double m[3][6] = {};
      row_moments(img, y, w, kCubeF32, kCubeF16, cube_moments_scalar, kernel_features(kernels), m);
      fold_cube_row(axes, cube_texel_coord(y, n), m, out);
    }
  }
  return out;
}

std::array<double, 27> project_latlong_double(const EnvImageView& image, KernelChoice kernels) {
  assert_valid(image);
  const std::shared_ptr<const LatLongTable> table = latlong_table(image.width);
  const LatLongRowWeights w{table->c.data(), table->s.data(), table->cc.data(), table->ss.data(), table->sc.data()};
  Coeffs out{};
  for (int j = 0; j < image.height; ++j) {
    double m[3][6] = {};
    row_moments(image, j, w, kLatLongF32, kLatLongF16, latlong_moments_scalar, kernel_features(kernels), m);
    fold_latlong_row(latlong_pixel_solid_angle(j, image.width, image.height), kPiD * (j + 0.5) / image.height, m, out);
  }
  return out;
}

RadianceSh project_cubemap(const CubeMapView& cube, KernelChoice kernels) {
  return to_float(project_cubemap_double(cube, kernels));
}
RadianceSh project_latlong(const EnvImageView& image, KernelChoice kernels) {
  return to_float(project_latlong_double(image, kernels));
}

}  // namespace probekit
