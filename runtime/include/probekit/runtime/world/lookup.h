// Sampling the probe world: the lighting (L2 SH) and environment-map choice at a point.
//
// The rule, in full (docs/probe-world.md has the reasoning and pictures):
//
// 1. One volume at point p. With l the box-local point, the volume's fade weight is
//    f = prod_a smoothstep((h_a - |l_a|) / fade_a) (world/volume.h): 1 in the inner box, 0 at the
//    box. Its lighting is the trilinear interpolation of the 8 probes around p, with invalid
//    probes given no weight and the rest renormalised: L_v = sum_valid t_i L_i / V, where
//    V = sum_valid t_i is the trilinear weight the valid probes carry. The volume's weight is
//    w = f * min(1, V / validity_fade): where the valid probes carry at least validity_fade of
//    the weight (usually everywhere) the result is exactly the renormalised interpolation; as a
//    cell goes all-invalid the volume fades out in proportion instead of snapping, and where all
//    8 probes are invalid (V = 0) it contributes nothing and what lies beneath shows through.
//    In a volume with probe visibility (world/visibility.h), each valid probe's trilinear
//    weight is also multiplied by its visibility of p (1 unless one of its occluder planes lies
//    between it and p): L_v = sum_valid t_i s_i L_i / sum_valid t_i s_i, so light does not pass
//    through walls. w keeps V (visibility changes which probes light p, not how much the
//    volume covers), and where no valid probe sees p (p inside a wall) the weights are t_i.
//
// 2. Overlapping volumes. Volumes are taken by priority, highest first. The volumes of one
//    priority at p form a layer: with weights w_k summing to S, the layer's lighting is
//    sum w_k L_k / S and its coverage a = min(1, S) (equal priorities add by weight, and are
//    normalised where their weights add up to more than one). Each layer is laid over what is
//    beneath it: L = a L_layer + (1 - a) L_beneath, down to the global probe at the bottom.
//    Every volume thus ends with an effective weight e_k, the global probe with the rest
//    (1 - sum e_k), and L = sum e_k L_k + e_global L_global. All weights are continuous in p
//    (w is a product of continuous functions, min and products keep continuity, and e_k -> 0
//    wherever L_k is undefined), so moving across any volume, fade or validity boundary never
//    makes the lighting jump. At most kMaxVolumesPerLayer volumes of one priority are blended
//    at one point (the lowest indices; a world that needs more is mis-built).
//
// 3. Overrides. Every volume containing p adds f * (its override lights at p) (world/overrides.h)
//    to the result, whatever it lies on top of or under.
//
// 4. Environment maps. The same layering is run over the volumes that name an environment map,
//    with their fade weights f (probe validity is about lighting, not reflections); the rest goes
//    to the world's global map. Weights of volumes that share a map are summed into one entry,
//    so moving between overlapping volumes of the same map changes nothing. The weights sum to
//    one; when more than kMaxEnvBlend maps meet at a point the heaviest kMaxEnvBlend are kept
//    and renormalised (the only place the rule is not continuous; it needs five maps at once).
//
// A lookup is built from a WorldView (world/world_view.h): a ProbeWorld, the bytes of a .probes
// file (format/probes_view.h) or an engine's own storage. It keeps pointers to the float32 probes
// and the override lights where they lie: that storage must outlive the lookup and not change
// while it exists (rebuild the lookup after an edit). The world must pass validate_world()
// (asserted when asserts are on). Lookups are const, allocate nothing (except explain()), and
// are safe from any number of threads.
//
// The lookup's own memory, all from BuildMemory::storage (memory_bytes() reports it): 400 bytes
// a volume, the index (world/index.h), one byte per probe of each volume that has invalid probes
// (which of a cell's 8 probes are valid), one byte per probe of each volume with visibility
// (whether a plane faces into its cell), and 108 bytes per probe of volumes it cannot read in
// place (half or compact32 encodings, misaligned or float32 bytes not 4-byte aligned), which it decodes. Its
// build's temporaries come from BuildMemory::scratch. How the common cases are made fast without
// changing a bit of the result: docs/probe-world.md, "Performance".
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory_resource>
#include <span>
#include <vector>

#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/sh/types.h"
#include "probekit/runtime/world/index.h"
#include "probekit/runtime/world/probe_world.h"
#include "probekit/runtime/world/world_view.h"

namespace probekit {

inline constexpr int kMaxEnvBlend = 4;
inline constexpr int kMaxVolumesPerLayer = 32;

struct EnvMapWeight {
  std::int32_t map = kNoEnvironmentMap;  // index into ProbeWorld::environment_maps, or none
  float weight = 0.0f;
  friend constexpr bool operator==(const EnvMapWeight&, const EnvMapWeight&) = default;
};

// The environment maps to blend at a point: `count` entries, heaviest first (ties: lower map
// index first), weights in (0, 1] summing to one. kNoEnvironmentMap appears as an entry when
// the world has no global map and part of the weight falls outside every mapped volume.
struct EnvBlend {
  std::uint32_t count = 0;
  std::array<EnvMapWeight, kMaxEnvBlend> maps{};

  std::span<const EnvMapWeight> entries() const { return {maps.data(), count}; }
  // The weight of one map (0 when absent).
  float weight_of(std::int32_t map) const {
    for (std::uint32_t k = 0; k < count; ++k)
      if (maps[k].map == map) return maps[k].weight;
    return 0.0f;
  }
  friend constexpr bool operator==(const EnvBlend&, const EnvBlend&) = default;
};

struct LightingSample {
  RadianceSh sh{};       // probes blended by the rule above, plus the overrides
  EnvBlend environment;  // which reflection maps to use, with weights
};

// What sample() did at a point, for tools (probekit sample) and tests.
struct VolumeContribution {
  std::uint32_t volume = 0;
  float fade = 0.0f;         // f: the volume's fade weight
  float validity = 0.0f;     // V: trilinear weight carried by valid probes (1 when all are valid)
  float weight = 0.0f;       // w = f * min(1, V / validity_fade)
  float effective = 0.0f;    // e: its share of the final lighting after layering
  float environment = 0.0f;  // its share of the environment-map blend (0 without a map)
};
struct SampleBreakdown {
  LightingSample sample;
  std::vector<VolumeContribution> volumes;  // every volume with f > 0 at the point, lookup order
  float global_weight = 0.0f;               // the global probe's share
  RadianceSh probes_sh{};                   // the blended probes alone
  RadianceSh overrides_sh{};                // the overrides alone (sample.sh = probes + overrides)
};

class WorldLookup {
 public:
  // kernels: whether sample_batch may use its AVX2 path (core/cpu_features.h); same results.
  // memory: where the lookup and its build allocate (world/index.h).
  explicit WorldLookup(const WorldView& world, const VolumeIndexSettings& index_settings = {},
                       KernelChoice kernels = KernelChoice::automatic, const BuildMemory& memory = {});
  explicit WorldLookup(const ProbeWorld& world, const VolumeIndexSettings& index_settings = {},
                       KernelChoice kernels = KernelChoice::automatic, const BuildMemory& memory = {});
  // A lookup keeps pointers into its world: a temporary one would be gone before the first sample.
  explicit WorldLookup(const ProbeWorld&& world, const VolumeIndexSettings& index_settings = {},
                       KernelChoice kernels = KernelChoice::automatic, const BuildMemory& memory = {}) = delete;
  ~WorldLookup();
  // A copy allocates from the original's storage resource.
  WorldLookup(const WorldLookup&);
  WorldLookup& operator=(const WorldLookup&);
  WorldLookup(WorldLookup&&) noexcept;
  WorldLookup& operator=(WorldLookup&&);

  // The lighting and environment-map blend at p. Non-finite p gives the global probe.
  LightingSample sample(const Vec3& p) const;
  // Only the SH (skips the environment-map layering; same SH as sample()).
  RadianceSh sample_sh(const Vec3& p) const;
  // sample() and sample_sh() written into the caller's storage (the same values, bit for bit),
  // for loops that fill arrays: no temporary is built and copied.
  void sample_to(const Vec3& p, RadianceSh& sh, EnvBlend& environment) const;
  void sample_sh_to(const Vec3& p, RadianceSh& sh) const;
  // Many points at once: sh_out[k] (and env_out[k] when env_out is not empty) as sample_to /
  // sample_sh_to of positions[k], bit for bit, but faster per point: the points are taken in
  // small groups, all decided before any is summed, so their probe reads overlap; with AVX2 the
  // groups are formed from points of the same index cell (each chunk of 1024 points is sorted by
  // candidate list), so callers need not sort their objects. sh_out.size() == positions.size();
  // env_out.size() is that or 0 (asserted). Allocates nothing; fits a 16 KiB job-thread stack
  // (world.h states what was measured).
  // world/batch_lighting.h builds on it.
  void sample_batch(std::span<const Vec3> positions, std::span<RadianceSh> sh_out,
                    std::span<EnvBlend> env_out = {}) const;
  // The same bits, with caller memory for the batch's chunks: given kSampleBatchScratchBytes or
  // more (any alignment), the AVX2 path takes the points 1024 at a time instead of 128 on its own
  // stack, which groups scattered objects of one cell better (docs/benchmarks.md, "Probe world").
  // A smaller span is not used. One scratch per thread: calls must not share it.
  static constexpr std::size_t kSampleBatchScratchBytes = 32 * 1024;
  void sample_batch(std::span<const Vec3> positions, std::span<RadianceSh> sh_out, std::span<EnvBlend> env_out,
                    std::span<std::byte> scratch) const;
  // The same result as sample(), bit for bit, from a loop over every volume instead of the index
  // (O(volumes); for tests and tools).
  LightingSample sample_without_index(const Vec3& p) const;
  // sample() with a record of what contributed. Allocates.
  SampleBreakdown explain(const Vec3& p) const;

  const VolumeIndex& index() const { return index_; }
  std::size_t volume_count() const { return overrides_.size(); }
  // Bytes the lookup holds (index included), all from BuildMemory::storage.
  std::size_t memory_bytes() const;

  // Per-volume lookup data; opaque (defined in runtime/src/world/lookup.cpp).
  struct Prepared;

 private:
  friend struct WorldLookupImpl;
  void point_into_own_arrays();

  VolumeIndex index_;
  std::pmr::vector<Prepared> prepared_;
  std::pmr::vector<RadianceSh> constant_overrides_;       // per volume: constant_override_sh()
  std::pmr::vector<const LightingOverrides*> overrides_;  // per volume: its lights where they lie, or null
  std::pmr::vector<std::uint32_t> all_in_order_;          // every volume in lookup order (sample_without_index)
  std::pmr::vector<std::uint8_t> cell_valid_;  // per probe of volumes with invalid probes: its cell's validity bits
  // per probe of volumes with visibility: 1 when its cell needs the per-corner visibility test
  std::pmr::vector<std::uint8_t> cell_occluded_;
  // Probes of the volumes not read in place, decoded; decoded_at_[v] is volume v's first probe in
  // it, or kInPlace.
  std::pmr::vector<RadianceSh> decoded_;
  std::pmr::vector<std::size_t> decoded_at_;
  static constexpr std::size_t kInPlace = ~std::size_t{0};
  RadianceSh global_probe_{};
  std::int32_t global_environment_map_ = kNoEnvironmentMap;
  float inv_validity_fade_ = 10.0f;
  bool any_overrides_ = false;
  bool use_avx2_ = false;  // kernel_features(kernels).avx2 when the lookup was built
};

}  // namespace probekit
