// probekit::bake: from a scene and its probe volumes to a baked ProbeWorld.
//
// What bake() does, in order:
//  1. Checks the settings and the volumes, estimates the memory the bake needs
//     (estimate_bake_memory) and refuses with an Error when it exceeds memory_limit_bytes.
//  2. Builds the Embree scene (tracer.h) and the light set: the scene's baked punctual lights,
//     the analytic sky's sun, the emissive triangles (lights.h).
//  3. The global probe (GlobalProbeSettings).
//  4. Captures every probe of every volume (capture.h) in parallel, one probe per task.
//  5. Classifies each probe, relocates invalid ones and recaptures them, then fills the rest
//     from their neighbours (validity.h).
//  6. Returns the world (every volume with its probes and validity flags, the global probe; with
//     no volumes the global probe alone),
//     the report, and (when keep_cubemaps) every probe's 16F cubemap for an atlas (atlas.h).
// bake() writes no files: the caller writes the world (format/probes_file.h) and the log (bake_log.h)
// when it returns, so an interrupted bake leaves nothing behind.
//
// Determinism (../shared/DESIGN.md): every random number is keyed by (seed, volume, probe,
// attempt, texel, sample) (rng.h), every probe is computed by one task from start to end, and
// all reductions run in a fixed order after the parallel parts; so the same inputs, settings and
// seed give bit-identical worlds whatever the thread count. Embree's medium-quality BVH builder
// is deterministic too. (Timings in the report of course differ.)
//
// Threads: the bake runs in a oneTBB task_arena of `threads` threads (0: all of the process's
// allowed parallelism, which tbb::global_control can lower). Embree's BVH build runs in it too.
//
// Cancellation and progress: pass a BakeControl. Another thread may set cancel at any time (a
// SIGINT handler may too: it is a lock-free atomic); bake() then stops starting probes, waits
// for those in flight, and returns cancelled_error(): ErrorKind::cancelled. The progress
// counters are updated as probes finish and may be read from any thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "probekit/bake/capture.h"
#include "probekit/bake/path_tracer.h"
#include "probekit/bake/sky.h"
#include "probekit/bake/traced_scene.h"
#include "probekit/bake/validity.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/world/probe_world.h"
#include "probekit/scene/scene.h"
#include "probekit/scene/volume_description.h"

namespace probekit::bake {

inline constexpr std::uint64_t kDefaultMemoryLimitBytes = std::uint64_t{8} << 30;  // 8 GiB
inline constexpr std::uint32_t kMaxBounces = 64;

enum class GlobalProbeSource {
  sky,        // the projection of the sky (plus the analytic sun when direct light is included)
  light_rig,  // GlobalProbeSettings::rig (light_rig.h)
  point,      // captured like any probe at GlobalProbeSettings::point
};

struct GlobalProbeSettings {
  GlobalProbeSource source = GlobalProbeSource::sky;
  RadianceSh rig{};  // light_rig: the rig's SH (read_light_rig)
  Vec3 point{};      // point: world position of the capture
};

struct BakeSettings {
  CaptureSettings capture;  // face size, samples per texel, include_direct (capture.reach is set per volume)
  PathSettings path;        // bounces, Russian roulette, emitter sampling
  ValiditySettings validity;
  GlobalProbeSettings global;
  std::uint64_t seed = 0;
  unsigned threads = 0;            // 0: all allowed
  bool keep_cubemaps = false;      // return every probe's cubemap (for atlases)
  bool keep_traced_scene = false;  // return the tracer, lights and path tracer (BakeResult)
  // Fit every usable probe's occluder planes (probe_visibility.h), so that the lookup does not
  // carry light through walls (runtime world/visibility.h): 32 bytes a probe in the world.
  bool visibility = true;
  std::uint64_t memory_limit_bytes = kDefaultMemoryLimitBytes;  // 0: no limit
};

// What the bake reads. The scene must outlive the call.
struct BakeInputs {
  const scene::Scene* scene = nullptr;
  std::vector<scene::VolumeDescription> volumes;  // the scene's own and the sidecar's, in order
  Sky sky;
  // Empty, or one key per volume: the volume index its random numbers are keyed by (probe_key).
  // Empty keys volume v by v. A shard (shard.h) bakes a subset of a world's volumes under their
  // indices in the whole list, so that every probe is computed exactly as in the single bake.
  std::vector<std::uint64_t> volume_keys;
};

// Shared with a progress reporter or signal handler; all fields are atomics.
struct BakeControl {
  std::atomic<bool> cancel{false};
  std::atomic<std::uint64_t> probes_total{0};   // set once the volumes are known
  std::atomic<std::uint64_t> probes_done{0};    // first captures finished
  std::atomic<std::uint64_t> repairs_total{0};  // invalid probes found (known after capture)
  std::atomic<std::uint64_t> repairs_done{0};
  std::atomic<std::uint64_t> rays{0};  // rays traced so far
};

struct MemoryEstimate {
  std::uint64_t world_bytes = 0;      // probes, validity flags and per-probe bookkeeping
  std::uint64_t cubemap_bytes = 0;    // kept cubemaps (keep_cubemaps), plus one atlas image
  std::uint64_t embree_bytes = 0;     // acceleration structure (Tracer::estimate_embree_bytes)
  std::uint64_t workspace_bytes = 0;  // per-thread capture scratch
  std::uint64_t scene_bytes = 0;      // the scene's meshes and decoded textures, and the sky's image
  std::uint64_t total() const { return world_bytes + cubemap_bytes + embree_bytes + workspace_bytes + scene_bytes; }
};

struct VolumeReport {
  std::string name;
  std::string source;  // where the volume was authored
  ProbeGridDims density;
  std::uint64_t probes = 0;
  float reach = 0.0f;                 // metres, the reach used for this volume
  std::uint64_t inside_geometry = 0;  // invalid probes found, by reason (validity.h)
  std::uint64_t outside_world = 0;
  std::uint64_t inside_solid = 0;
  std::uint64_t enclosed = 0;
  std::uint64_t relocated = 0;  // repaired by moving within the cell (valid again)
  std::uint64_t filled = 0;     // filled from neighbours (stay invalid in the world)
  std::uint64_t unfilled = 0;   // set to the global probe (the volume had no valid probe)
  std::uint64_t valid = 0;      // valid probes in the world (including relocated ones)
  std::uint64_t invalid_found() const { return inside_geometry + outside_world + inside_solid + enclosed; }
};

struct BakeReport {
  std::vector<VolumeReport> volumes;
  std::uint64_t probes = 0;
  std::uint64_t captures = 0;          // full captures (first ones, recaptures, global point)
  std::uint64_t surveys = 0;           // relocation candidates surveyed
  RayCounts rays;                      // every ray traced
  std::uint64_t saturated_values = 0;  // cubemap values clamped to the half range
  std::uint64_t realtime_lights_skipped = 0;
  std::uint64_t punctual_lights = 0;  // baked punctual lights (and the sun) sampled
  std::uint64_t emissive_triangles = 0;
  std::uint64_t closed_solids = 0;  // closed solids the inside-solid test looked for (closed_solids.h)
  double setup_seconds = 0.0;       // Embree build, lights, closed solids, global probe
  double capture_seconds = 0.0;     // first captures
  double repair_seconds = 0.0;      // relocation, recapture, fill
  double visibility_seconds = 0.0;  // occluder planes
  double total_seconds = 0.0;
  unsigned threads = 0;  // threads the arena used
  MemoryEstimate memory;
  std::uint64_t embree_bytes = 0;  // measured
  std::string sky;                 // Sky::description()

  double rays_per_second() const {
    const double t = capture_seconds + repair_seconds;
    return t > 0.0 ? static_cast<double>(rays.total()) / t : 0.0;
  }
  double probes_per_second() const {
    return capture_seconds > 0.0 ? static_cast<double>(probes) / capture_seconds : 0.0;
  }
};

// One volume's cubemaps, probe after probe in the volume's order, each cubemap_value_count()
// halves (capture.h layout).
struct VolumeCubemaps {
  int face_size = 0;
  ProbeGridDims density;
  std::vector<std::uint16_t> values;
};

struct BakeResult {
  ProbeWorld world;
  BakeReport report;
  std::vector<VolumeCubemaps> cubemaps;  // one per volume when keep_cubemaps, else empty
  // When keep_traced_scene: the scene as the bake traced it (Embree BVH, lights, path tracer),
  // for the steps after the bake (environment maps) without building the BVH again.
  std::unique_ptr<TracedScene> traced_scene;
};

// Checks ranges (face size, samples, bounces, thresholds ...); the Error names the setting.
Status validate_bake_settings(const BakeSettings& settings);

// What bake() checks before any work: a scene, valid settings (validate_bake_settings, the
// Error then naming the scene's file), at most kMaxVolumes volumes, and volume_keys empty or one
// per volume. bake_shard() makes the same checks, also for a shard that bakes no volume.
Status validate_bake_inputs(const BakeInputs& inputs, const BakeSettings& settings);

// The memory bake() will need at most, before it allocates anything.
MemoryEstimate estimate_bake_memory(const BakeInputs& inputs, const BakeSettings& settings);

// The bake. Errors: bad settings or volumes, the memory limit, Embree failures, cancellation.
Result<BakeResult> bake(const BakeInputs& inputs, const BakeSettings& settings, BakeControl* control = nullptr);

// The Error every cancelled step of the bake returns (bake(), the environment maps, a shard):
// kind ErrorKind::cancelled, which is what callers test; the message is only for people.
Error cancelled_error(std::string file, std::string element);

// The probe key of (seed, volume, probe, attempt): attempt 0 is the first capture, k > 0 the
// k-th relocation candidate. The global probe uses volume = kGlobalProbeVolume.
inline constexpr std::uint64_t kGlobalProbeVolume = ~std::uint64_t{0};
std::uint64_t probe_key(std::uint64_t seed, std::uint64_t volume, std::uint64_t probe, std::uint64_t attempt);

}  // namespace probekit::bake
