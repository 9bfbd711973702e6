// GGX split-sum prefilter of cubemaps with filtered importance sampling (ggx_prefilter.h:
// Karis 2013; Krivanek and Colbert 2008; Hammersley point sets).
#include "probekit/bake/ggx_prefilter.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "probekit/bake/sampling.h"
#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/sh/cubemap.h"

namespace probekit::bake {

namespace {

std::size_t texel_offset(int n, int face, int x, int y) {
  return (static_cast<std::size_t>(face) * static_cast<std::size_t>(n) * static_cast<std::size_t>(n) +
          static_cast<std::size_t>(y) * static_cast<std::size_t>(n) + static_cast<std::size_t>(x)) *
         3;
}

io::EnvironmentImage make_cube(int n) {
  io::EnvironmentImage cube;
  cube.layout = io::EnvironmentLayout::cube;
  cube.image = io::ImageRgb(n, 6 * n);
  return cube;
}

Vec3 texel(const io::EnvironmentImage& cube, int face, int x, int y) {
  const std::size_t i = texel_offset(cube.image.width, face, x, y);
  const std::vector<float>& p = cube.image.pixels;
  return {p[i], p[i + 1], p[i + 2]};
}

}  // namespace

int cube_mip_count(int face_size) {
  PROBEKIT_ASSERT(is_power_of_two(face_size), "the face size must be a power of two");
  return std::countr_zero(static_cast<unsigned>(face_size)) + 1;
}

float prefilter_roughness(int level, int levels) {
  return levels <= 1 ? 0.0f : static_cast<float>(level) / static_cast<float>(levels - 1);
}

float ggx_ndf(float n_dot_h, float alpha) {
  const float a2 = alpha * alpha;
  const float d = n_dot_h * n_dot_h * (a2 - 1.0f) + 1.0f;
  return a2 / (kPi * d * d);
}

Hammersley hammersley(std::uint32_t i, std::uint32_t n) {
  // Radical inverse in base 2: the bits of i mirrored about the binary point.
  std::uint32_t bits = i;
  bits = (bits << 16u) | (bits >> 16u);
  bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
  bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
  bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
  bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
  // Top 24 bits, so the float is exact and below 1.
  const float u2 = static_cast<float>(bits >> 8u) * (1.0f / 16777216.0f);
  const float u1 = static_cast<float>(static_cast<double>(i) / static_cast<double>(n));
  return {u1, u2};
}

Vec3 sample_ggx_half_vector(float u1, float u2, float alpha) {
  const float a2 = alpha * alpha;
  const float cos2 = (1.0f - u1) / (1.0f + (a2 - 1.0f) * u1);
  const float cos_theta = std::sqrt(std::clamp(cos2, 0.0f, 1.0f));
  const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - cos_theta * cos_theta));
  const float phi = 2.0f * kPi * u2;
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

std::vector<io::EnvironmentImage> build_radiance_mips(const io::EnvironmentImage& cube) {
  PROBEKIT_ASSERT(cube.valid() && cube.layout == io::EnvironmentLayout::cube && is_power_of_two(cube.face_size()),
                  "needs a cube map with power-of-two faces");
  std::vector<io::EnvironmentImage> mips;
  mips.push_back(cube);
  for (int n = cube.face_size() / 2; n >= 1; n /= 2) {
    const io::EnvironmentImage& src = mips.back();
    const int m = 2 * n;
    io::EnvironmentImage dst = make_cube(n);
    for (int face = 0; face < 6; ++face) {
      for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
          double sum[3] = {0, 0, 0};
          double weight = 0.0;
          for (int dy = 0; dy < 2; ++dy) {
            for (int dx = 0; dx < 2; ++dx) {
              const double w = cube_texel_solid_angle(2 * x + dx, 2 * y + dy, m);
              const Vec3 v = texel(src, face, 2 * x + dx, 2 * y + dy);
              for (int c = 0; c < 3; ++c) sum[c] += w * static_cast<double>(v[c]);
              weight += w;
            }
          }
          const std::size_t i = texel_offset(n, face, x, y);
          for (std::size_t c = 0; c < 3; ++c) dst.image.pixels[i + c] = static_cast<float>(sum[c] / weight);
        }
      }
    }
    mips.push_back(std::move(dst));
  }
  return mips;
}

// The texel at integer position (x, y) of face `face`, where x or y may lie one texel beyond the
// face: such a tap is the texel of the neighbouring face that the extended face plane points
// into, so lookups blend across edges (seamless cube filtering) instead of clamping.
Vec3 texel_across_edges(const io::EnvironmentImage& cube, int face, int x, int y) {
  const int n = cube.face_size();
  if (x >= 0 && y >= 0 && x < n && y < n) return texel(cube, face, x, y);
  const auto u = static_cast<float>(cube_texel_coord(x, n));
  const auto v = static_cast<float>(cube_texel_coord(y, n));
  const CubeTexel t = cube_direction_to_texel(CubeLayout::gl, cube_face_point(CubeLayout::gl, face, u, v), n);
  return texel(cube, t.face, t.x, t.y);
}

Vec3 sample_cube_bilinear(const io::EnvironmentImage& cube, const Vec3& d) {
  const int n = cube.face_size();
  const CubeTexel t = cube_direction_to_texel(CubeLayout::gl, d, n);
  // Continuous texel coordinates: texel x covers [x, x + 1), its centre at x + 0.5.
  const float fx = (t.u + 1.0f) * 0.5f * static_cast<float>(n) - 0.5f;
  const float fy = (t.v + 1.0f) * 0.5f * static_cast<float>(n) - 0.5f;
  const int x0 = static_cast<int>(std::floor(fx));
  const int y0 = static_cast<int>(std::floor(fy));
  const float tx = fx - static_cast<float>(x0);
  const float ty = fy - static_cast<float>(y0);
  const Vec3 top =
      texel_across_edges(cube, t.face, x0, y0) * (1.0f - tx) + texel_across_edges(cube, t.face, x0 + 1, y0) * tx;
  const Vec3 bottom = texel_across_edges(cube, t.face, x0, y0 + 1) * (1.0f - tx) +
                      texel_across_edges(cube, t.face, x0 + 1, y0 + 1) * tx;
  return top * (1.0f - ty) + bottom * ty;
}

Vec3 sample_cube_lod(std::span<const io::EnvironmentImage> mips, const Vec3& d, float lod) {
  PROBEKIT_ASSERT(!mips.empty(), "needs at least one mip level");
  const float top = static_cast<float>(mips.size() - 1);
  const float l = std::clamp(lod, 0.0f, top);  // NaN is not expected: the callers compute finite levels
  const auto l0 = static_cast<std::size_t>(l);
  const float t = l - static_cast<float>(l0);
  const Vec3 a = sample_cube_bilinear(mips[l0], d);
  if (t <= 0.0f || l0 + 1 >= mips.size()) return a;
  return a * (1.0f - t) + sample_cube_bilinear(mips[l0 + 1], d) * t;
}

Vec3 prefilter_ggx_direction(std::span<const io::EnvironmentImage> mips, const Vec3& r, float roughness,
                             const GgxPrefilterSettings& settings) {
  PROBEKIT_ASSERT(!mips.empty(), "needs at least one mip level");
  if (!(roughness > 0.0f)) return sample_cube_bilinear(mips[0], r);
  const float alpha = ggx_alpha(roughness);
  const auto count = static_cast<std::uint32_t>(settings.samples);
  const int n0 = mips[0].face_size();
  // Solid angle of a level-0 texel (the mean: 4 pi over all texels).
  const float texel_solid_angle = 4.0f * kPi / (6.0f * static_cast<float>(n0) * static_cast<float>(n0));
  const Frame frame = frame_from_normal(r);
  double sum[3] = {0, 0, 0};
  double weight = 0.0;
  for (std::uint32_t i = 0; i < count; ++i) {
    const Hammersley u = hammersley(i, count);
    const Vec3 h_local = sample_ggx_half_vector(u.u1, u.u2, alpha);
    // N = V = R: in the local frame V = (0, 0, 1), so l = 2 (V.h) h - V.
    const float v_dot_h = h_local.z;
    const Vec3 l_local = h_local * (2.0f * v_dot_h) - Vec3{0.0f, 0.0f, 1.0f};
    const float n_dot_l = l_local.z;
    if (n_dot_l <= 0.0f) continue;
    const Vec3 l = frame.to_world(l_local);
    Vec3 radiance;
    if (settings.filtered_sampling) {
      // pdf of l: D(h) (N.h) / (4 (V.h)) = D(h) / 4 with N = V.
      const float pdf = ggx_ndf(h_local.z, alpha) * 0.25f;
      const float sample_solid_angle = 1.0f / (static_cast<float>(count) * pdf + 1e-30f);
      const float lod = 0.5f * std::log2(sample_solid_angle / texel_solid_angle) + settings.lod_bias;
      radiance = sample_cube_lod(mips, l, std::max(lod, 0.0f));
    } else {
      radiance = sample_cube_bilinear(mips[0], l);
    }
    for (int c = 0; c < 3; ++c) sum[c] += static_cast<double>(radiance[c]) * static_cast<double>(n_dot_l);
    weight += static_cast<double>(n_dot_l);
  }
  // The first Hammersley point (u1 = 0) is h = N, so l = N and weight >= 1.
  return {static_cast<float>(sum[0] / weight), static_cast<float>(sum[1] / weight),
          static_cast<float>(sum[2] / weight)};
}

Result<std::vector<io::EnvironmentImage>> prefilter_ggx(const io::EnvironmentImage& cube,
                                                        const GgxPrefilterSettings& settings) {
  if (cube.layout != io::EnvironmentLayout::cube || !cube.valid()) {
    return Error{"", "prefilter", "the environment is not a cube map (N x 6N)"};
  }
  const int n = cube.face_size();
  if (!is_power_of_two(n)) {
    return Error{"", "prefilter", "the cube's face size " + std::to_string(n) + " is not a power of two"};
  }
  if (settings.samples < 1 || settings.samples > kMaxPrefilterSamples) {
    return Error{"", "prefilter samples", "must be between 1 and " + std::to_string(kMaxPrefilterSamples),
                 ErrorKind::invalid_argument};
  }
  const std::vector<io::EnvironmentImage> source = build_radiance_mips(cube);
  const int levels = cube_mip_count(n);
  std::vector<io::EnvironmentImage> out;
  out.reserve(static_cast<std::size_t>(levels));
  out.push_back(cube);  // level 0: the mirror
  for (int level = 1; level < levels; ++level) {
    const int m = n >> level;
    const float roughness = prefilter_roughness(level, levels);
    io::EnvironmentImage dst = make_cube(m);
    const int rows = 6 * m;
    tbb::parallel_for(tbb::blocked_range<int>(0, rows), [&](const tbb::blocked_range<int>& range) {
      for (int row = range.begin(); row != range.end(); ++row) {
        const int face = row / m;
        const int y = row % m;
        for (int x = 0; x < m; ++x) {
          const Vec3 r = cube_texel_direction(CubeLayout::gl, face, x, y, m);
          const Vec3 v = prefilter_ggx_direction(source, r, roughness, settings);
          const std::size_t i = texel_offset(m, face, x, y);
          dst.image.pixels[i] = v.x;
          dst.image.pixels[i + 1] = v.y;
          dst.image.pixels[i + 2] = v.z;
        }
      }
    });
    out.push_back(std::move(dst));
  }
  return out;
}

}  // namespace probekit::bake
