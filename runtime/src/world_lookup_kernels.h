// Private: the probe-accumulation kernels of the world lookup (world_lookup.cpp and
// world_lookup_avx2.cpp). The avx2 kernels may be called only when cpu_features().avx2 says so.
//
// As for every *_avx2.cpp file (see sh_kernels.h), the AVX2 kernels take raw float pointers and
// use no inline function of a shared header. Both files are compiled with -ffp-contract=off
// (runtime/CMakeLists.txt): the fused kernel below promises the portable path's exact bits for
// its global-probe term, so the compiler may not fuse that multiply and add.
#pragma once

#include <cstddef>
#include <cstdint>

namespace probekit::detail {

// One volume as the lookup sees it (WorldLookup::Prepared is this struct; world_lookup.cpp fills
// it). The 4-lane arrays hold (x, y, z, pad) so the box transform, fade and grid coordinates run
// as one SIMD lane per axis. Plain data: no member has an initialiser, so no constructor is
// emitted in the AVX2 file, which only reads it.
struct LookupVolume {
  // u = col[0] p.x + col[1] p.y + col[2] p.z + col[3]: box-local unit coordinates (|u| < 1 inside).
  alignas(16) float col[4][4];
  alignas(16) float fade_scale[4];  // h_a / fade_a; (1 - |u_a|) fade_scale_a is the fade argument (pad: 1)
  alignas(16) float grid_scale[4];  // (n_a - 1) / 2: grid coordinate g_a = (u_a + 1) grid_scale_a (pad: 0)
  alignas(16) float grid_top[4];    // n_a - 1: g_a is clamped to [0, n_a - 1] (pad: 0)
  alignas(16) float max_cell[4];    // n_a - 2 (0 for n_a = 1): the last cell's first probe, as float (pad: 0)
  std::uint32_t step[3];            // probe index step per axis (0 for n_a = 1)
  std::uint32_t corner_offset[8];   // corner c's offset from the cell's first probe, in floats
  const float* probes;              // the volume's probes as 27 floats each
  // Where this volume's cell masks start in the lookup's mask array: the byte at probe index b
  // has bit c set when corner c of the cell whose first probe is b is valid (unused for
  // all_valid volumes).
  std::uint32_t cell_valid_offset;
  std::int32_t priority;
  std::int32_t environment_map;
  bool all_valid;
  bool has_overrides;
  bool has_area_lights;
};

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

// The whole lookup for the commonest case, in one pass: the first of the candidate volumes
// (indices into volumes, lookup order) that contains p has a valid probe in its cell, no other
// candidate of its priority contains p, and either its weight w (world_lookup.h) is 1 or no
// later candidate contains p (with need_map, a weight of 1 counts as covering only for a volume
// with an environment map, as the environment layering then looks further down). Then
// out[0..26] (any alignment) = its validity-renormalised trilinear interpolation times w, plus
// (1 - w) times global when w is below 1; *volume = its index, *fade = its fade; true.
// cell_valid: the lookup's mask array (LookupVolume::cell_valid_offset).
// Every step is the portable path's (locate, interpolate, accumulate, add_scaled in
// world_lookup.cpp) operation for operation, so the bits are the same. Otherwise false and
// nothing is written: the caller runs the general code. The world has no overrides (the caller
// checks).
bool sample_one_volume_avx2(const LookupVolume* volumes, const std::uint32_t* candidates, std::size_t count, float x,
                            float y, float z, bool need_map, float inv_validity_fade, const std::uint8_t* cell_valid,
                            const float* global, float* out, std::uint32_t* volume, float* fade);

// sample_one_volume_avx2 in two halves, so a batch can find the probes of several points (and
// prefetch them, with prefetch) before it reads them: find_one_volume_avx2 decides as above and
// fills *hit (nothing is read from the probes); finish_one_volume_avx2 then writes the 27
// floats. Together they give sample_one_volume_avx2's bits.
struct OneVolumeHit {
  alignas(16) float w[8];        // the corner weights, times the volume's k
  const float* base;             // the cell's first probe
  const std::uint32_t* offsets;  // the corners' offsets from base, in floats
  const float* global;           // the global probe, or null where it takes no weight
  float global_scale;
  std::uint32_t volume;
  float fade;
};
bool find_one_volume_avx2(const LookupVolume* volumes, const std::uint32_t* candidates, std::size_t count, float x,
                          float y, float z, bool need_map, float inv_validity_fade, const std::uint8_t* cell_valid,
                          const float* global, bool prefetch, OneVolumeHit* hit);
void finish_one_volume_avx2(const OneVolumeHit& hit, float* out);

}  // namespace probekit::detail
