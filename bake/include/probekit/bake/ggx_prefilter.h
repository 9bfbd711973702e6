// GGX prefiltered cubemaps for rough reflections: the "split-sum" prefilter of environment maps.
//
// Method (Karis, "Real Shading in Unreal Engine 4", SIGGRAPH 2013 course notes):
//  - The specular integral is split into a prefiltered environment term and a BRDF term. The
//    environment term at reflection direction R and roughness r is the GGX-lobe average of the
//    incident radiance, computed with the isotropic assumption N = V = R:
//        P(R, r) = sum_k L(l_k) (N.l_k) / sum_k (N.l_k),
//    over half vectors h_k drawn from the GGX (Trowbridge-Reitz) normal distribution D(h) (N.h)
//    and l_k = 2 (V.h_k) h_k - V (the reflection of V about h_k), samples with N.l_k <= 0
//    skipped. The weight N.l is Karis's empirical choice; the result is a normalised average,
//    so a constant environment prefilters to itself exactly and the mean radiance over the
//    sphere is kept (the kernel depends only on R.l, so it is symmetric).
//  - GGX / Trowbridge-Reitz NDF: D(h) = a^2 / (pi ((N.h)^2 (a^2 - 1) + 1)^2), with a = r^2 (the
//    perceptual roughness remap of Burley 2012, also Karis 2013). Half vectors are sampled with
//    cos(theta_h) = sqrt((1 - u1) / (1 + (a^2 - 1) u1)), phi = 2 pi u2 (pdf D(h) N.h), on the
//    Hammersley point set (Hammersley 1964; the van der Corput radical inverse in base 2), so
//    the prefilter is deterministic and needs no seed.
//  - Filtered importance sampling (Krivanek and Colbert, "Real-time Shading with Filtered
//    Importance Sampling", EGSR 2008; GPU Gems 3, ch. 20): each sample reads the source at the
//    mip level whose texels cover the sample's share of the lobe, lod = 0.5 log2(Os / Op) + 1
//    with Os = 1 / (S pdf(l)) (pdf(l) = D(h) / 4 when N = V) and Op = 4 pi / (6 N^2) the solid
//    angle of a source texel, from a box-filtered radiance chain (build_radiance_mips). This
//    removes the bright-pixel speckle that plain importance sampling leaves with a few hundred
//    samples; it can be turned off for tests.
//
// Mip chain (what prefilter_ggx returns, and what env_map.h writes): level k of a face size N =
// 2^m cube has face size N / 2^k, k = 0..m, and roughness r_k = k / m (prefilter_roughness): level
// 0 is the captured radiance itself (the mirror, r = 0) and the 1 x 1 level is r = 1. A renderer
// reads level r * m, that is lod = roughness * (levels - 1), with trilinear filtering.
//
// Cubes are io::EnvironmentImage with layout cube: float RGB, six N x N faces stacked in one
// N x 6N image, faces and orientation of ../shared/DESIGN.md (CubeLayout::gl). Lookups are
// bilinear and seamless: a tap beyond a face edge reads the neighbouring face's texel that the
// extended face plane points into (what GPUs do with seamless cube-map filtering), so coarse
// levels show no face seams.
//
// Threads: prefilter_ggx runs its texels in parallel (oneTBB, the caller's task arena); every
// texel is computed independently in a fixed order, so the result is identical for any thread
// count. The other functions are pure and allocate only their results.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "probekit/io/environment.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/core/math.h"

namespace probekit::bake {

inline constexpr int kMaxPrefilterSamples = 65536;

struct GgxPrefilterSettings {
  int samples = 128;              // GGX samples per output texel, 1..kMaxPrefilterSamples
  bool filtered_sampling = true;  // read the source at the pdf's mip level (see above)
  float lod_bias = 1.0f;          // the + 1 of Krivanek and Colbert's level formula
};

// True for 1, 2, 4, ... (the face sizes prefilter_ggx accepts).
constexpr bool is_power_of_two(int n) { return n > 0 && (n & (n - 1)) == 0; }

// log2(N) + 1 for a power-of-two face size N: the cube levels down to 1 x 1 faces.
int cube_mip_count(int face_size);

// r_k = k / (levels - 1); 0 when levels == 1. The mapping a renderer inverts: lod = r (levels - 1).
float prefilter_roughness(int level, int levels);

// a = r^2.
constexpr float ggx_alpha(float roughness) { return roughness * roughness; }

// The GGX / Trowbridge-Reitz normal distribution for cos(theta_h) = n_dot_h and alpha a > 0.
float ggx_ndf(float n_dot_h, float alpha);

// Point i of the n-point Hammersley set: (i / n, radical_inverse_base2(i)), both in [0, 1).
struct Hammersley {
  float u1 = 0.0f, u2 = 0.0f;
};
Hammersley hammersley(std::uint32_t i, std::uint32_t n);

// A GGX half vector around +Z (the local frame's normal) for (u1, u2) in [0, 1)^2; its density
// is ggx_ndf(h.z, alpha) * h.z per steradian.
Vec3 sample_ggx_half_vector(float u1, float u2, float alpha);

// The box-filtered radiance chain of a cube (face size a power of two): level 0 is the cube,
// each texel of level k + 1 the solid-angle weighted mean of its four texels on level k (so the
// integral of radiance over the sphere is the same on every level, to rounding).
std::vector<io::EnvironmentImage> build_radiance_mips(const io::EnvironmentImage& cube);

// Radiance of a cube in direction d (any length, not zero): bilinear, across face edges.
Vec3 sample_cube_bilinear(const io::EnvironmentImage& cube, const Vec3& d);

// Trilinear lookup in a radiance chain: linear between levels floor(lod) and floor(lod) + 1,
// lod clamped to [0, mips.size() - 1]. mips must not be empty (asserted).
Vec3 sample_cube_lod(std::span<const io::EnvironmentImage> mips, const Vec3& d, float lod);

// The prefiltered radiance P(r, roughness) of the radiance chain (build_radiance_mips) in unit
// direction r. roughness 0 returns the bilinear mirror lookup of level 0.
Vec3 prefilter_ggx_direction(std::span<const io::EnvironmentImage> radiance_mips, const Vec3& r, float roughness,
                             const GgxPrefilterSettings& settings = {});

// The whole prefiltered chain of a cube (see "Mip chain" above): cube_mip_count(N) cubes, level 0
// a copy of the input. Errors: the image is not a valid cube, its face size is not a power of
// two, or samples is out of range.
Result<std::vector<io::EnvironmentImage>> prefilter_ggx(const io::EnvironmentImage& cube,
                                                        const GgxPrefilterSettings& settings = {});

}  // namespace probekit::bake
