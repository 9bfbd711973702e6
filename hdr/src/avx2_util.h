// Private: AVX2 helpers for the HDR codec kernels (hdr_*_avx2.cpp only).
//
// Rules for every file that includes this one (they keep the portable build safe):
// - Everything here has internal linkage (anonymous namespace). An inline function with
//   external linkage compiled with -mavx2 in one translation unit may be the copy the linker
//   keeps for the portable ones, and would then crash on a CPU without AVX2. For the same
//   reason the kernels use no standard-library templates (no std::span, std::min, bit_cast):
//   raw pointers, sizes and intrinsics only.
// - No scalar float arithmetic: tails (count % 8) are left to the portable caller, so the
//   scalar reference is the only scalar code and nothing can be contracted differently.
// - These files are compiled with -ffp-contract=off (runtime/CMakeLists.txt): GCC implements
//   _mm256_mul_ps/_mm256_add_ps as plain vector operators and would otherwise fuse them into
//   FMAs, which round once instead of twice and break bit-equality with the scalar code.
#pragma once

#include <cstddef>
#include <cstdint>

#include <immintrin.h>

namespace probekit::detail {
namespace {

// 8 pixels of interleaved RGB (24 floats) -> one vector per channel.
// The three loads hold r0 g0 b0 r1 g1 b1 r2 g2 | b2 r3 g3 b3 r4 g4 b4 r5 | g5 b5 r6 g6 b6 r7 g7 b7.
// Each channel's eight values sit at eight distinct lane positions across the three vectors, so
// two blends gather them into one vector and one lane permute puts them in order.
inline void load_rgb8(const float* p, __m256& r, __m256& g, __m256& b) {
  const __m256 v0 = _mm256_loadu_ps(p);
  const __m256 v1 = _mm256_loadu_ps(p + 8);
  const __m256 v2 = _mm256_loadu_ps(p + 16);
  const __m256 rm = _mm256_blend_ps(_mm256_blend_ps(v0, v1, 0x92), v2, 0x24);
  const __m256 gm = _mm256_blend_ps(_mm256_blend_ps(v0, v1, 0x24), v2, 0x49);
  const __m256 bm = _mm256_blend_ps(_mm256_blend_ps(v0, v1, 0x49), v2, 0x92);
  r = _mm256_permutevar8x32_ps(rm, _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
  g = _mm256_permutevar8x32_ps(gm, _mm256_setr_epi32(1, 4, 7, 2, 5, 0, 3, 6));
  b = _mm256_permutevar8x32_ps(bm, _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
}

// The inverse of load_rgb8 (the three permutations are their own inverses' partners).
inline void store_rgb8(float* p, __m256 r, __m256 g, __m256 b) {
  const __m256 rp = _mm256_permutevar8x32_ps(r, _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
  const __m256 gp = _mm256_permutevar8x32_ps(g, _mm256_setr_epi32(5, 0, 3, 6, 1, 4, 7, 2));
  const __m256 bp = _mm256_permutevar8x32_ps(b, _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
  _mm256_storeu_ps(p, _mm256_blend_ps(_mm256_blend_ps(rp, gp, 0x92), bp, 0x24));
  _mm256_storeu_ps(p + 8, _mm256_blend_ps(_mm256_blend_ps(rp, gp, 0x24), bp, 0x49));
  _mm256_storeu_ps(p + 16, _mm256_blend_ps(_mm256_blend_ps(rp, gp, 0x49), bp, 0x92));
}

inline __m256i load_u32x8(const std::uint32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
inline void store_u32x8(std::uint32_t* p, __m256i v) { _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v); }

inline __m256i splat(std::uint32_t v) { return _mm256_set1_epi32(static_cast<int>(v)); }
inline __m256 splatf(float v) { return _mm256_set1_ps(v); }
inline __m256 as_float(__m256i v) { return _mm256_castsi256_ps(v); }
inline __m256i as_int(__m256 v) { return _mm256_castps_si256(v); }

// max(x, 0) with NaN -> 0, the same as the scalar "x > 0 ? x : 0" (maxps returns its second
// operand when either is NaN).
inline __m256 max0(__m256 x) { return _mm256_max_ps(x, _mm256_setzero_ps()); }
// min(x, hi) as the scalar "x < hi ? x : hi" (NaN -> hi; callers apply max0 first).
inline __m256 minf(__m256 x, float hi) { return _mm256_min_ps(x, _mm256_set1_ps(hi)); }

// Four 8-bit codes per lane (each already in 0..255) -> RGBA8 words, R in bits 0-7.
inline __m256i pack_rgba8(__m256i r, __m256i g, __m256i b, __m256i a) {
  return _mm256_or_si256(_mm256_or_si256(r, _mm256_slli_epi32(g, 8)),
                         _mm256_or_si256(_mm256_slli_epi32(b, 16), _mm256_slli_epi32(a, 24)));
}
inline __m256i byte_at(__m256i v, int shift) {
  return _mm256_and_si256(_mm256_srli_epi32(v, shift), _mm256_set1_epi32(0xff));
}

// Round to integer in the current rounding mode (round-to-nearest-even by default), as the
// scalar code's std::nearbyint, then clamp to [lo, hi].
inline __m256i round_clamp(__m256 x, int lo, int hi) {
  const __m256i v = _mm256_cvtps_epi32(x);
  return _mm256_min_epi32(_mm256_max_epi32(v, _mm256_set1_epi32(lo)), _mm256_set1_epi32(hi));
}

// The float 2^k for integer lanes k in [-126, 127].
inline __m256 pow2i(__m256i k) { return as_float(_mm256_slli_epi32(_mm256_add_epi32(k, _mm256_set1_epi32(127)), 23)); }

}  // namespace
}  // namespace probekit::detail
