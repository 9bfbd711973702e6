// Private: the probe-accumulation kernels of the world lookup (world_lookup.cpp and
// world_lookup_avx2.cpp). The avx2 kernels may be called only when cpu_features().avx2 says so.
//
// As for every *_avx2.cpp file (see sh_kernels.h), the AVX2 kernels take raw float pointers and
// use no inline function of a shared header. Both files are compiled with -ffp-contract=off
// (runtime/CMakeLists.txt): the fused kernel below promises the portable path's exact bits for
// its global-probe term, so the compiler may not fuse that multiply and add.
#pragma once

#include <cstdint>

namespace probekit::detail {

// acc[i] += sum_{c < 8} w[c] * base[offsets[c] + i] for i < 27; with init, acc[i] = the sum
// (acc is not read; entries 27..31 are set to zero). acc holds 32 floats, 32-byte aligned;
// otherwise entries 27..31 stay as they are (zero). Each base + offsets[c] points at 27
// readable floats (a RadianceSh); nothing past them is read.
void accumulate_corners_avx2(float* acc, const float* base, const std::uint32_t* offsets, const float* w, bool init);

// The single-volume lookup's whole arithmetic in one pass, written straight to the caller's
// result: out[i] = sum_{c < 8} w[c] * base[offsets[c] + i], plus g_scale * g[i] when g is not
// null (a volume in its fade region over the global probe), for i < 27. out: 27 floats, any
// alignment, nothing else written. The sum is the same, bit for bit, as accumulate_corners_avx2
// with init, and the g term as acc[i] += g_scale * g[i] computed as a product then a sum.
void sample_corners_avx2(float* out, const float* base, const std::uint32_t* offsets, const float* w, const float* g,
                         float g_scale);

}  // namespace probekit::detail
