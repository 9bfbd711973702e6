// Private: the probe-accumulation kernels of the world lookup (runtime/src/world/lookup.cpp and
// runtime/src/world/lookup_avx2.cpp). The avx2 kernels may be called only when cpu_features().avx2 says so.
//
// As for every *_avx2.cpp file (see runtime/src/sh/kernels.h), the AVX2 kernels take raw float pointers and
// use no inline function of a shared header. Both files are compiled with -ffp-contract=off
// (runtime/CMakeLists.txt): the fast passes below promise the general rule's exact bits for
// their box transforms and global-probe terms, so the compiler may not fuse those multiplies
// and adds.
#pragma once

#include <cstddef>
#include <cstdint>

namespace probekit::detail {

// One volume as the lookup sees it (WorldLookup::Prepared is this struct; runtime/src/world/lookup.cpp fills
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
  // Probe visibility (world/visibility.h), for volumes that have it: the box-local offset in
  // metres from corner c's probe to a point at fractional cell position f is
  // (f_a - bit_a(c)) spacing_a + u_a single_h_a (spacing 0 and single_h = h on an axis of one
  // slice, where the probe sits at the centre).
  alignas(16) float spacing[4];        // probe spacing per axis, 0 for a single slice (pad: 0)
  alignas(16) float single_h[4];       // h_a on an axis of a single slice, else 0 (pad: 0)
  const std::uint8_t* visibility;      // 8 u32 words a probe, host order (views need a little-endian host), or null
  std::uint32_t cell_occluded_offset;  // where its cells' flags start in the lookup's occlusion array
  // Those flags (cell_occluded[b]: the cell whose first probe is b needs the per-corner test,
  // which the AVX2 passes apply lane by lane), or null without visibility.
  const std::uint8_t* cell_occluded;
  float cell_diagonal;  // D
  std::int32_t priority;
  std::int32_t environment_map;
  bool all_valid;
  bool has_visibility;
  bool has_overrides;
  bool has_area_lights;
};

// Probe visibility (world/visibility.h) of one point from the 8 corners of its cell, one lane a
// corner: visible[c] = occluder_visibility(words[c], (dx[c], dy[c], dz[c]), diagonal), with the
// same float operations in the same order, so the same bits. All arrays 8 entries, 32-byte aligned.
void corner_visibility_avx2(const std::uint32_t* words, const float* dx, const float* dy, const float* dz,
                            float diagonal, float* visible);
inline constexpr float kVisibilityBandForKernels = 1.0f / 32.0f;  // world/visibility.h's kVisibilityBand

// acc[i] += sum_{c < 8} w[c] * base[offsets[c] + i] for i < 27; with init, acc[i] = the sum
// (acc is not read; entries 27..31 are set to zero). acc holds 32 floats, 32-byte aligned;
// otherwise entries 27..31 stay as they are (zero). Each base + offsets[c] points at 27
// readable floats (a RadianceSh); nothing past them is read.
void accumulate_corners_avx2(float* acc, const float* base, const std::uint32_t* offsets, const float* w, bool init);

// The whole lookup for the common cases, without the general layering: the candidates
// (indices into volumes, lookup order) that contain p and share the priority of the first one
// form the top layer (at most kMaxLayerHit volumes, each with a non-zero weight w: a valid probe
// in its cell); either the layer covers p fully (its weights sum to at least 1 and, with
// need_map, so do the fades of its volumes that have an environment map, as the environment
// layering then looks further down) or no later candidate contains p. Then find_layer_avx2 fills
// *hit (reading nothing from the probes) and returns true; otherwise false, and the caller runs the general rule.
// finish_layer_avx2 then writes out[0..26] (any alignment): the layer's validity-renormalised trilinear interpolations,
// normalised where their weights sum past 1, plus the global probe with the rest. Every step is the general path's
// operation (locate, interpolate, accumulate, add_scaled in runtime/src/world/lookup.cpp, and the same summation
// order), so the bits are the same. The world has no overrides (the caller checks). cell_valid: the lookup's mask array
// (LookupVolume::cell_valid_offset).
inline constexpr std::uint32_t kMaxLayerHit = 4;
struct LayerHit {
  alignas(16) float w[kMaxLayerHit][8];        // each volume's corner weights, times its scale k
  const float* base[kMaxLayerHit];             // each volume's cell's first probe
  const std::uint32_t* offsets[kMaxLayerHit];  // its corners' offsets from base, in floats
  std::uint32_t volume[kMaxLayerHit];          // the volumes, in lookup order
  float fade[kMaxLayerHit];                    // their fade weights f
  std::uint32_t count;                         // volumes in the layer (1..kMaxLayerHit)
  const float* global;                         // the global probe (added with global_scale, also 0)
  float global_scale;
};
bool find_layer_avx2(const LookupVolume* volumes, const std::uint32_t* candidates, std::size_t count, float x, float y,
                     float z, bool need_map, float inv_validity_fade, const std::uint8_t* cell_valid,
                     const float* global, LayerHit* hit);
void finish_layer_avx2(const LayerHit& hit, float* out);

// find_layer_avx2 for 8 points at once (structure of arrays: lane j is point j), for points
// whose only lookup candidate is the one volume v (its index: volume): the box transform, fade,
// grid cell, fractional position, corner weights with the validity renormalisation and the
// global term, each one 8-lane operation doing what find_layer_avx2 does for one point, in the
// same order, so each lane's bits are that call's. x, y, z: 8 readable floats each (lanes the
// caller does not use may hold anything finite or not; no memory is read for a lane that is not
// inside v). Returns the lanes (bit j) for which find_layer_avx2 would return true, with hits[j]
// filled as it would fill it (count 1); *outside gets the lanes not strictly inside v or of
// fade 0 (their lookup is the global probe alone). Lanes in neither set (inside, but every probe
// of the cell invalid) need the general rule. The world has no overrides (the caller checks).
unsigned find_one_volume8_avx2(const LookupVolume& v, std::uint32_t volume, const float* x, const float* y,
                               const float* z, float inv_validity_fade, const std::uint8_t* cell_valid,
                               const float* global, LayerHit* hits, unsigned* outside);

// find_one_volume8_avx2 then finish_layer_avx2 over a run of points whose only lookup candidate
// is v, 8 at a time with no LayerHit in between: point i is the Vec3 at positions + 3 idx[i] and
// its result the 27 floats at out + 27 idx[i]. status[i] says what became of it: kRunInside
// (out written, the same bits as those two calls; fade[i] is its fade in v for the environment
// blend), kRunOutside (not inside v: the global probe alone; nothing written), kRunDeclined
// (inside, but every probe of its cell invalid: the general rule; nothing written). status and
// fade hold n + 7 entries (writes run up to 7 past n). Returns the number of points not
// kRunInside. The world has no overrides.
inline constexpr std::uint8_t kRunInside = 0, kRunOutside = 1, kRunDeclined = 2;
std::size_t sample_one_volume_run_avx2(const LookupVolume& v, const float* positions, const std::uint16_t* idx,
                                       std::size_t n, float inv_validity_fade, const std::uint8_t* cell_valid,
                                       const float* global, float* out, float* fade, std::uint8_t* status);

// VolumeIndex::candidates() for the n points at positions (Vec3s: 3 floats each), 8 at a time
// by the same float operations, so the same cells: point i's list is count[i] entries of the
// index's entry array from begin[i] (count 0, begin 0 outside the grid). origin, extent: 3
// floats each (the index's origin_ and extent_f_); cells_x, cells_y: its cell counts on x and
// y; cell_lists: its (first entry, count) pair per cell. begin and count hold n entries.
void index_lists_avx2(const float* positions, std::size_t n, const float* origin, float inv_cell_size,
                      const float* extent, std::uint32_t cells_x, std::uint32_t cells_y,
                      const std::uint32_t* cell_lists, std::uint32_t* begin, std::uint32_t* count);

// For the points idx[0, n) (Vec3s at positions + 3 idx[i]) whose candidate list is list[0, count)
// (count <= kMaxRunList), by which candidates contain each (find_layer_avx2's box and fade test):
// slot[i] = q when list[q] is the only one, kSlotPair | q << 3 | r when list[q] and list[r]
// (q < r) are the only two, kSlotMulti when three or more do, kSlotOutside when none does.
// find_layer_avx2 skips the candidates that do not contain a point, so a point of slot q is
// decided as if list[q] were its only candidate (sample_one_volume_run_avx2), one of a pair as
// if list[q], list[r] were (sample_two_volumes_run_avx2), with the same bits.
inline constexpr std::size_t kMaxRunList = 8;
inline constexpr std::uint8_t kSlotPair = 0x80, kSlotMulti = 0xfe, kSlotOutside = 0xff;
void classify_run_avx2(const LookupVolume* volumes, const std::uint32_t* list, std::size_t count,
                       const float* positions, const std::uint16_t* idx, std::size_t n, std::uint8_t* slot);

// find_layer_avx2 then finish_layer_avx2 over a run of points that exactly two lookup candidates
// contain, a before b in lookup order, 8 at a time: point i is the Vec3 at positions + 3 idx[i],
// its result the 27 floats at out + 27 idx[i]. same_priority: the layer of a and b, the same
// bits as those two calls. Otherwise (a of higher priority) a alone where its light covers the
// point fully (its weight 1), the same bits as the general rule's light there (a's layer, then
// nothing: b and the global probe get weight 0); the environment may still need b (the
// caller layers it from both fades); elsewhere b's light shows through and the point is
// declined. status[i]: kRunInside (out written; fade_a[i], fade_b[i] are its fades for the
// environment blend, fade_b with same_priority or need_map) or kRunDeclined (the general rule;
// nothing written). status, fade_a and fade_b hold n + 7 entries.
void sample_two_volumes_run_avx2(const LookupVolume& a, const LookupVolume& b, bool same_priority, bool need_map,
                                 const float* positions, const std::uint16_t* idx, std::size_t n,
                                 float inv_validity_fade, const std::uint8_t* cell_valid, const float* global,
                                 float* out, float* fade_a, float* fade_b, std::uint8_t* status);

}  // namespace probekit::detail
