// Environment-map probes: reflection cubemaps captured in the scene, GGX-prefiltered for rough
// reflections, written as mip-mapped OpenEXR cube maps and referenced from the probe world.
//
// Capture (capture_radiance_cube): a float RGB cube of the radiance arriving at a point, faces
// and orientation of ../shared/DESIGN.md. Each texel is the mean of samples_per_texel path-traced
// estimates (path_tracer.h, the bake's own estimator) through points jittered inside the texel,
// stratified on a k x k grid when samples_per_texel = k^2; the stream of each path is keyed by
// (key, texel, sample), so a capture is a pure function of (scene, point, settings, key),
// whatever the thread count. Unlike a probe capture (capture.h) the cube stays float (no half
// rounding before the prefilter) and holds no punctual lights: a delta light has no extent to
// reflect, so renderers add the highlights of punctual lights (and the sun) analytically; the
// light those lights put on surfaces is in the cube.
//
// Prefilter: ggx_prefilter.h (Karis 2013 split sum). Level k of a face size N = 2^m map is the
// GGX average at roughness r = k / m on faces of N / 2^k, level 0 the mirror.
//
// File (write_environment_map_exr): one EXR per map, a tiled single-part file with
// envmap = cube (OpenEXR's cube-map layout, re-laid out from ours by io/cube_layout.h, so
// OpenEXR-aware tools such as exrenvmap and the readers of environment_io.h recognise it) and
// mip levels (MIPMAP_LEVELS, ROUND_DOWN, io/exr_mip.h). Levels 0..m are the prefiltered cubes;
// the two smaller levels OpenEXR's level rule adds below the 1 x 1 faces (1 x 3 and 1 x 1 pixels)
// are not cube maps: they hold the mean of the level above (pairs of its rows), and a renderer
// uses levels 0..m only. The comments attribute records the roughness mapping. Half pixels by
// default; values beyond the half range are saturated to 65504 (never written as Inf) and counted.
//
// Pipeline (capture_environment_maps): after bake() and before the world is written, capture a
// map for every volume whose description asks for one (VolumeDescription::environment_map, at
// environment_capture_point) and for the global map, write the files beside the world file
// (temporary file + rename each) and add their references to the world
// (ProbeWorld::environment_maps, ProbeVolume::environment_map, WorldSettings::global_environment_map).
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "probekit/bake/ggx_prefilter.h"
#include "probekit/bake/path_tracer.h"
#include "probekit/bake/sky.h"
#include "probekit/io/environment.h"
#include "probekit/io/exr.h"
#include "probekit/io/png.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/world/probe_world.h"
#include "probekit/scene/volume_description.h"

namespace probekit::bake {

inline constexpr int kDefaultEnvMapFaceSize = 128;
inline constexpr int kMaxEnvMapFaceSize = 2048;

struct EnvMapSettings {
  int face_size = kDefaultEnvMapFaceSize;  // a power of two, 1..kMaxEnvMapFaceSize
  int samples_per_texel = 16;              // paths per texel of level 0 (4 x 4 strata), 1..65536
  GgxPrefilterSettings prefilter;
  io::ExrPixelType pixel_type = io::ExrPixelType::half;  // half or float32
  io::ExrCompression compression = io::ExrCompression::zip;
};

// Checks the ranges above; the Error names the setting.
Status validate_env_map_settings(const EnvMapSettings& settings);

// The radiance cube at p (see "Capture"). face_size >= 1 and samples_per_texel >= 1 (asserted).
// Runs texel rows in parallel (oneTBB); counts receives the rays traced. p should be within the
// world limit (scene::within_world_limit); a p the tracer cannot take gives a meaningless cube
// and sets tracer.tracer().first_error(), which a caller checks (bake_environment_map does).
io::EnvironmentImage capture_radiance_cube(const PathTracer& tracer, const Vec3& p, int face_size,
                                           int samples_per_texel, std::uint64_t key, RayCounts& counts);

// The sky alone as a cube (no geometry, no sun): each texel the mean of Sky::radiance over
// samples_per_texel jittered directions. For a global map when the global lighting is the sky.
io::EnvironmentImage render_sky_cube(const Sky& sky, int face_size, int samples_per_texel, std::uint64_t key);

// What writing a map did.
struct EnvMapWriteInfo {
  std::uint64_t saturated_values = 0;  // channel values clamped to the half range (half output)
  std::uint64_t bytes = 0;             // file size
};

// Writes a prefiltered chain (prefilter_ggx's output: cube_mip_count(N) cubes, face sizes N, N/2,
// .., 1) as described under "File". Errors: a chain of the wrong shape, encoding or write
// failures (naming path).
Result<EnvMapWriteInfo> write_environment_map_exr(const std::filesystem::path& path,
                                                  std::span<const io::EnvironmentImage> prefiltered,
                                                  const EnvMapSettings& settings = {});

// Reads a map written by write_environment_map_exr (or any mip-mapped OpenEXR cube map with a
// power-of-two face size) back into our layout: the cube levels only, level 0 first. Safe on
// untrusted files: every problem is an Error naming the file.
Result<std::vector<io::EnvironmentImage>> read_environment_map_exr(const std::filesystem::path& path);

// A picture of a prefiltered chain for people and docs: every cube level as a lat-long panorama
// (sh/latlong.h mapping: +Y at the top, +X in the middle), two per row, each labelled with its level,
// face size and roughness; bilinear lookups, one exposure for all (0: automatic, the mean
// luminance of level 0 at 0.18), ACES tone mapping, 8-bit sRGB. width is clamped to 256..4096.
io::ImageRgb8 render_environment_map_levels(std::span<const io::EnvironmentImage> levels, int width = 1024,
                                            float exposure = 0.0f);

// Captures, prefilters and writes one map at p: the convenience the pipeline below repeats.
Result<EnvMapWriteInfo> bake_environment_map(const PathTracer& tracer, const Vec3& p, const EnvMapSettings& settings,
                                             std::uint64_t key, const std::filesystem::path& path, RayCounts& counts);

enum class GlobalEnvMapSource {
  none,   // no global map: outside every mapped volume the renderer has no reflection map
  sky,    // the sky alone (render_sky_cube): right for open worlds lit by their sky
  point,  // captured in the scene at EnvMapBakeSettings::global_point
};

struct EnvMapBakeSettings {
  EnvMapSettings map;
  GlobalEnvMapSource global = GlobalEnvMapSource::sky;
  Vec3 global_point{};
  std::uint64_t seed = 0;  // the bake's seed: maps are keyed by (seed, volume)
  unsigned threads = 0;    // worker threads for write_environment_maps (0: all allowed); no effect on the bytes
  // When not empty, part of every map's file name (environment_map_file_name): a bake whose
  // inputs differ gets other names, so publishing its maps never replaces the ones the previous
  // world names (environment_map_tag gives one from the bake's fingerprint). Not hashed into
  // the fingerprint.
  std::string name_tag;
};

struct EnvMapRecord {
  std::string reference;       // the path stored in the world (relative to the world's folder)
  std::filesystem::path file;  // where it was written
  Vec3 capture_position{};
  std::int64_t volume = -1;  // the volume index, or -1 for the global map
  std::int32_t index = 0;    // in ProbeWorld::environment_maps
  EnvMapWriteInfo write;
  RayCounts rays;
  double seconds = 0.0;
};

struct EnvMapBakeReport {
  std::vector<EnvMapRecord> maps;
  RayCounts rays;
  double seconds = 0.0;
};

// The file name of map `index` of a world written to world_file: "<stem>.env<index>.exr", or
// "<stem>.env<index>.<tag>.exr" with a tag (EnvMapBakeSettings::name_tag).
std::string environment_map_file_name(const std::filesystem::path& world_file, std::int32_t index,
                                      std::string_view tag = {});

// Whether a file name is one environment_map_file_name gives for this world stem (any index, any
// tag or none): what a publication may remove once the world no longer names it.
bool is_environment_map_file_name(std::string_view file_name, std::string_view world_stem);

// One map of a bake's plan: which volume (or -1: the global map), its index in the world's list
// (ProbeWorld::environment_maps), where it is captured, and its file name relative to the world's
// folder (environment_map_file_name).
struct EnvMapPlanEntry {
  std::int64_t volume = -1;
  std::int32_t index = 0;
  Vec3 position{};
  std::string reference;
};

// The maps a bake of `volumes` writes beside world_file, in world order: the volumes that ask for
// one (in volume order), then the global map (unless GlobalEnvMapSource::none); indices start at
// first_index (the maps the world already has). A pure function of its arguments, so every
// process of a sharded bake (shard.h) plans the same maps under the same names. Errors: bad
// settings, a non-finite capture point, more than kMaxEnvironmentMaps maps.
Result<std::vector<EnvMapPlanEntry>> plan_environment_maps(std::span<const scene::VolumeDescription> volumes,
                                                           const std::filesystem::path& world_file,
                                                           const EnvMapBakeSettings& settings,
                                                           std::size_t first_index = 0);

// Captures, prefilters and writes the given maps (any subset of a plan, in any order) to
// folder / reference, each through a temporary file and a rename. Touches no world. cancel as
// for capture_environment_maps (checked before each map). A map's numbers are keyed by (seed,
// volume), so a map is the same bytes whoever writes it.
Result<EnvMapBakeReport> write_environment_maps(const PathTracer& tracer, std::span<const EnvMapPlanEntry> maps,
                                                const std::filesystem::path& folder, const EnvMapBakeSettings& settings,
                                                const std::atomic<bool>* cancel = nullptr);

// The pipeline step (see "Pipeline"): plan_environment_maps, write_environment_maps, then the
// references added to the world. volumes are the descriptions the bake used, in its order
// (world.volumes[i] was baked from volumes[i]; a size mismatch is an Error). The maps are
// written to world_file's folder; world gains their references (maps it already had are kept,
// new ones appended). Volume maps come first in volume order, the global map last. cancel, when
// set by another thread, stops before the next map with cancelled_error() (bake.h); maps written before stay complete
// on disk, and the world is not changed. sky is used by GlobalEnvMapSource::sky.
Result<EnvMapBakeReport> capture_environment_maps(const PathTracer& tracer,
                                                  std::span<const scene::VolumeDescription> volumes, ProbeWorld& world,
                                                  const std::filesystem::path& world_file,
                                                  const EnvMapBakeSettings& settings,
                                                  const std::atomic<bool>* cancel = nullptr);

}  // namespace probekit::bake
