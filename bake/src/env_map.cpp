// Environment-map probes: capture, prefilter, mip-mapped OpenEXR cube files and the world's
// references (env_map.h).
#include "probekit/bake/env_map.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "ftz_guard.h"
#include "preview_text.h"
#include "probekit/bake/bake.h"
#include "probekit/bake/capture.h"
#include "probekit/bake/rng.h"
#include "probekit/bake/sampling.h"
#include "probekit/hdr/tonemap.h"
#include "probekit/io/cube_layout.h"
#include "probekit/io/exr_mip.h"
#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/sh/latlong.h"
#include "probekit/scene/volume_description.h"

namespace probekit::bake {

namespace {

constexpr float kHalfMax = 65504.0f;
constexpr std::uint64_t kEnvMapKeyTag = 0x656e766d6170ull;  // "envmap"
constexpr std::uint64_t kJitterTag = 0x6a177e5ull;

int stratum_side(int samples) {
  const int k = static_cast<int>(std::lround(std::sqrt(static_cast<double>(samples))));
  return k * k == samples ? k : 0;
}

// The jittered position of sample s inside a texel: stratified on a k x k grid when spp = k^2.
void texel_jitter(std::uint64_t path_key, int s, int strata, float& jx, float& jy) {
  Rng jitter(hash_key({path_key, kJitterTag}));
  jx = jitter.next_float();
  jy = jitter.next_float();
  if (strata > 0) {
    jx = (static_cast<float>(s % strata) + jx) / static_cast<float>(strata);
    jy = (static_cast<float>(s / strata) + jy) / static_cast<float>(strata);
  }
}

io::EnvironmentImage make_cube(int n) {
  io::EnvironmentImage cube;
  cube.layout = io::EnvironmentLayout::cube;
  cube.image = io::ImageRgb(n, 6 * n);
  return cube;
}

struct CaptureScratch {
  PathWorkspace paths;
  std::vector<CameraRay> rays;
  std::vector<Vec3> radiance;
};

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

Status validate_env_map_settings(const EnvMapSettings& s) {
  if (s.face_size < 1 || s.face_size > kMaxEnvMapFaceSize || !is_power_of_two(s.face_size)) {
    return Error{"", "environment map face size",
                 "must be a power of two between 1 and " + std::to_string(kMaxEnvMapFaceSize),
                 ErrorKind::invalid_argument};
  }
  if (s.samples_per_texel < 1 || s.samples_per_texel > kMaxSamplesPerTexel) {
    return Error{"", "environment map samples", "must be between 1 and " + std::to_string(kMaxSamplesPerTexel),
                 ErrorKind::invalid_argument};
  }
  if (s.prefilter.samples < 1 || s.prefilter.samples > kMaxPrefilterSamples) {
    return Error{"", "prefilter samples", "must be between 1 and " + std::to_string(kMaxPrefilterSamples),
                 ErrorKind::invalid_argument};
  }
  if (!std::isfinite(s.prefilter.lod_bias)) {
    return Error{"", "prefilter lod bias", "must be finite", ErrorKind::invalid_argument};
  }
  if (s.pixel_type == io::ExrPixelType::uint32) {
    return Error{"", "environment map pixels", "must be half or float32", ErrorKind::invalid_argument};
  }
  return Ok{};
}

io::EnvironmentImage capture_radiance_cube(const PathTracer& tracer, const Vec3& p, int n, int spp, std::uint64_t key,
                                           RayCounts& counts) {
  PROBEKIT_ASSERT(n >= 1 && spp >= 1, "face size and samples must be positive");
  io::EnvironmentImage cube = make_cube(n);
  const int rows = 6 * n;
  const int strata = stratum_side(spp);
  // About one wavefront chunk of paths per task.
  const int grain = std::max(1, static_cast<int>(kPathChunk) / std::max(1, n * spp));
  tbb::enumerable_thread_specific<CaptureScratch> scratch;
  std::vector<RayCounts> chunk_counts(static_cast<std::size_t>(rows));
  tbb::parallel_for(
      tbb::blocked_range<int>(0, rows, static_cast<std::size_t>(grain)),
      [&](const tbb::blocked_range<int>& range) {
        const detail::FtzGuard ftz;
        CaptureScratch& s = scratch.local();
        const std::size_t count =
            static_cast<std::size_t>(range.size()) * static_cast<std::size_t>(n) * static_cast<std::size_t>(spp);
        s.rays.resize(count);
        s.radiance.resize(count);
        std::size_t r = 0;
        for (int row = range.begin(); row != range.end(); ++row) {
          const int face = row / n;
          const int y = row % n;
          for (int x = 0; x < n; ++x) {
            const auto texel =
                static_cast<std::uint64_t>(row) * static_cast<std::uint64_t>(n) + static_cast<std::uint64_t>(x);
            for (int sample = 0; sample < spp; ++sample, ++r) {
              const std::uint64_t path_key = hash_key({key, texel, static_cast<std::uint64_t>(sample)});
              float jx = 0.0f, jy = 0.0f;
              texel_jitter(path_key, sample, strata, jx, jy);
              CameraRay& ray = s.rays[r];
              ray.origin = p;
              ray.direction = cube_sample_direction(face, static_cast<float>(x) + jx, static_cast<float>(y) + jy, n);
              ray.key = path_key;
            }
          }
        }
        RayCounts c;
        tracer.trace(s.rays, s.radiance, {}, s.paths, c, RayCoherence::coherent);
        chunk_counts[static_cast<std::size_t>(range.begin())] = c;
        // Texel means in sample order: reproducible whatever the chunking.
        const float inv = 1.0f / static_cast<float>(spp);
        std::size_t i = 0;
        for (int row = range.begin(); row != range.end(); ++row) {
          for (int x = 0; x < n; ++x) {
            Vec3 sum{};
            for (int sample = 0; sample < spp; ++sample, ++i) sum += s.radiance[i];
            cube.image.set(x, row, sum * inv);
          }
        }
      },
      tbb::simple_partitioner());
  for (const RayCounts& c : chunk_counts) counts += c;
  return cube;
}

io::EnvironmentImage render_sky_cube(const Sky& sky, int n, int spp, std::uint64_t key) {
  PROBEKIT_ASSERT(n >= 1 && spp >= 1, "face size and samples must be positive");
  io::EnvironmentImage cube = make_cube(n);
  const int strata = stratum_side(spp);
  tbb::parallel_for(tbb::blocked_range<int>(0, 6 * n), [&](const tbb::blocked_range<int>& range) {
    for (int row = range.begin(); row != range.end(); ++row) {
      const int face = row / n;
      const int y = row % n;
      for (int x = 0; x < n; ++x) {
        const auto texel =
            static_cast<std::uint64_t>(row) * static_cast<std::uint64_t>(n) + static_cast<std::uint64_t>(x);
        Vec3 sum{};
        for (int sample = 0; sample < spp; ++sample) {
          float jx = 0.0f, jy = 0.0f;
          texel_jitter(hash_key({key, texel, static_cast<std::uint64_t>(sample)}), sample, strata, jx, jy);
          sum += sky.radiance(cube_sample_direction(face, static_cast<float>(x) + jx, static_cast<float>(y) + jy, n));
        }
        cube.image.set(x, row, sum * (1.0f / static_cast<float>(spp)));
      }
    }
  });
  return cube;
}

Result<EnvMapWriteInfo> write_environment_map_exr(const std::filesystem::path& path,
                                                  std::span<const io::EnvironmentImage> prefiltered,
                                                  const EnvMapSettings& settings) {
  const std::string file = path.string();
  if (prefiltered.empty() || prefiltered[0].layout != io::EnvironmentLayout::cube || !prefiltered[0].valid() ||
      !is_power_of_two(prefiltered[0].face_size())) {
    return Error{file, "", "an environment map needs a cube with a power-of-two face size"};
  }
  const int n = prefiltered[0].face_size();
  const int cube_levels = cube_mip_count(n);
  if (static_cast<int>(prefiltered.size()) != cube_levels) {
    return Error{file, "",
                 "a " + std::to_string(n) + "-texel cube has " + std::to_string(cube_levels) + " prefiltered levels, " +
                     std::to_string(prefiltered.size()) + " were given"};
  }
  EnvMapWriteInfo info;
  std::vector<io::ImageRgb> levels;
  levels.reserve(static_cast<std::size_t>(cube_levels) + 2);
  for (int k = 0; k < cube_levels; ++k) {
    const io::EnvironmentImage& level = prefiltered[static_cast<std::size_t>(k)];
    if (level.layout != io::EnvironmentLayout::cube || !level.valid() || level.face_size() != (n >> k)) {
      return Error{file, "level " + std::to_string(k), "must be a cube of face size " + std::to_string(n >> k)};
    }
    levels.push_back(io::cube_to_openexr_layout(level.image));
  }
  // OpenEXR's level rule continues below the 1 x 6 cube: 1 x 3 (pairs of faces) and 1 x 1.
  const io::ImageRgb& last = levels.back();
  io::ImageRgb pairs(1, 3);
  for (int y = 0; y < 3; ++y) pairs.set(0, y, (last.at(0, 2 * y) + last.at(0, 2 * y + 1)) * 0.5f);
  io::ImageRgb mean(1, 1);
  mean.set(0, 0, (pairs.at(0, 0) + pairs.at(0, 1) + pairs.at(0, 2)) * (1.0f / 3.0f));
  levels.push_back(std::move(pairs));
  levels.push_back(std::move(mean));

  if (settings.pixel_type == io::ExrPixelType::half) {
    for (io::ImageRgb& level : levels) {
      for (float& v : level.pixels) {
        if (v > kHalfMax || v < -kHalfMax) {
          v = std::clamp(v, -kHalfMax, kHalfMax);
          ++info.saturated_values;
        }
      }
    }
  }
  io::ExrWriteOptions options;
  options.pixel_type = settings.pixel_type;
  options.compression = settings.compression;
  options.envmap = io::ExrEnvmap::cube;
  options.comments = "probekit environment map: GGX split-sum prefiltered radiance (Karis 2013), " +
                     std::to_string(cube_levels) + " cube levels, level k at roughness k / " +
                     std::to_string(cube_levels - 1) + " (lod = roughness * " + std::to_string(cube_levels - 1) +
                     "), level 0 the mirror; the last two levels are not cube maps";
  auto bytes = io::encode_exr_mipmapped(levels, options);
  if (!bytes.ok()) return Error{file, bytes.error().element, bytes.error().message, bytes.error().kind};
  info.bytes = bytes->size();
  if (Status s = write_file_atomic(path, *bytes); !s.ok()) return s.error();
  return info;
}

Result<std::vector<io::EnvironmentImage>> read_environment_map_exr(const std::filesystem::path& path) {
  const std::string file = path.string();
  auto chain = io::read_exr_mip_levels(path);
  if (!chain.ok()) return chain.error();
  if (chain->info.envmap != io::ExrEnvmap::cube)
    return Error{file, "envmap", "not an OpenEXR cube map (envmap attribute)"};
  const io::ImageRgb& first = chain->levels[0];
  const int n = first.width;
  if (static_cast<long long>(first.height) != 6LL * n || !is_power_of_two(n)) {
    return Error{file, "",
                 "a cube map with a power-of-two face size must be N x 6N, this is " + std::to_string(first.width) +
                     " x " + std::to_string(first.height)};
  }
  const int cube_levels = cube_mip_count(n);
  if (static_cast<int>(chain->levels.size()) < cube_levels) {
    return Error{file, "",
                 "not mip-mapped down to 1 x 1 faces (" + std::to_string(chain->levels.size()) + " levels, " +
                     std::to_string(cube_levels) + " needed)"};
  }
  std::vector<io::EnvironmentImage> out;
  out.reserve(static_cast<std::size_t>(cube_levels));
  for (int k = 0; k < cube_levels; ++k) {
    const io::ImageRgb& level = chain->levels[static_cast<std::size_t>(k)];
    const int m = n >> k;
    if (level.width != m || level.height != 6 * m)
      return Error{file, "level " + std::to_string(k), "is not a cube map"};
    io::EnvironmentImage cube;
    cube.layout = io::EnvironmentLayout::cube;
    cube.image = io::cube_from_openexr_layout(level);
    out.push_back(std::move(cube));
  }
  return out;
}

io::ImageRgb8 render_environment_map_levels(std::span<const io::EnvironmentImage> levels, int width, float exposure) {
  width = std::clamp(width, 256, 4096);
  const int columns = 2;
  const int gap = 8;
  const int pano_w = (width - (columns + 1) * gap) / columns;
  const int pano_h = pano_w / 2;
  const int label_h = detail::text_height(1) + 8;
  const int rows = static_cast<int>((levels.size() + columns - 1) / columns);
  io::ImageRgb8 image(width, std::max(1, rows * (pano_h + label_h + gap) + gap));
  detail::fill_rect(image, 0, 0, image.width, image.height, {28, 28, 30});
  if (levels.empty()) return image;
  if (!(exposure > 0.0f)) {
    double sum = 0.0;
    const auto& px = levels[0].image.pixels;
    for (std::size_t i = 0; i + 2 < px.size(); i += 3)
      sum += static_cast<double>(bake::luminance(Vec3{px[i], px[i + 1], px[i + 2]}));
    const double mean = px.empty() ? 0.0 : sum / static_cast<double>(px.size() / 3);
    exposure = mean > 1e-12 ? static_cast<float>(0.18 / mean) : 1.0f;
  }
  const TonemapSettings tonemap;
  const int count = static_cast<int>(levels.size());
  for (int k = 0; k < count; ++k) {
    const io::EnvironmentImage& level = levels[static_cast<std::size_t>(k)];
    const int x0 = gap + (k % columns) * (pano_w + gap);
    const int y0 = gap + (k / columns) * (pano_h + label_h + gap);
    char label[96];
    std::snprintf(label, sizeof label, "LEVEL %d: %d X %d FACES, ROUGHNESS %.2f", k, level.face_size(),
                  level.face_size(), static_cast<double>(prefilter_roughness(k, count)));
    detail::draw_text(image, x0, y0, label, {230, 230, 230}, 1);
    if (level.layout != io::EnvironmentLayout::cube || !level.valid()) continue;
    for (int y = 0; y < pano_h; ++y) {
      for (int x = 0; x < pano_w; ++x) {
        const Vec3 d = latlong_pixel_direction(x, y, pano_w, pano_h);
        const std::uint32_t c = tonemap_to_srgb8(sample_cube_bilinear(level, d), exposure, tonemap);
        const std::size_t o = (static_cast<std::size_t>(y0 + label_h + y) * static_cast<std::size_t>(image.width) +
                               static_cast<std::size_t>(x0 + x)) *
                              3;
        image.pixels[o] = static_cast<std::uint8_t>(c & 0xFFu);
        image.pixels[o + 1] = static_cast<std::uint8_t>((c >> 8u) & 0xFFu);
        image.pixels[o + 2] = static_cast<std::uint8_t>((c >> 16u) & 0xFFu);
      }
    }
  }
  return image;
}

Result<EnvMapWriteInfo> bake_environment_map(const PathTracer& tracer, const Vec3& p, const EnvMapSettings& settings,
                                             std::uint64_t key, const std::filesystem::path& path, RayCounts& counts) {
  if (Status s = validate_env_map_settings(settings); !s.ok()) return s.error();
  if (!scene::within_world_limit(p)) {
    return Error{path.string(), "capture point", "must be finite and within 1e6 m of the origin",
                 ErrorKind::invalid_argument};
  }
  const io::EnvironmentImage cube =
      capture_radiance_cube(tracer, p, settings.face_size, settings.samples_per_texel, key, counts);
  if (auto error = tracer.tracer().first_error()) {
    return Error{path.string(), error->element, error->message, error->kind};
  }
  auto chain = prefilter_ggx(cube, settings.prefilter);
  if (!chain.ok()) return Error{path.string(), chain.error().element, chain.error().message, chain.error().kind};
  return write_environment_map_exr(path, *chain, settings);
}

std::string environment_map_file_name(const std::filesystem::path& world_file, std::int32_t index,
                                      std::string_view tag) {
  const std::string tagged = tag.empty() ? std::string() : "." + std::string(tag);
  return world_file.stem().string() + ".env" + std::to_string(index) + tagged + ".exr";
}

bool is_environment_map_file_name(std::string_view name, std::string_view stem) {
  const auto take = [&](std::string_view prefix) {
    if (name.substr(0, prefix.size()) != prefix) return false;
    name.remove_prefix(prefix.size());
    return true;
  };
  const auto digits = [&](bool hex) {
    std::size_t n = 0;
    while (n < name.size() && (std::isdigit(static_cast<unsigned char>(name[n])) ||
                               (hex && std::isxdigit(static_cast<unsigned char>(name[n]))))) {
      ++n;
    }
    name.remove_prefix(n);
    return n > 0;
  };
  if (!take(stem) || !take(".env") || !digits(false)) return false;
  if (name == ".exr") return true;
  return take(".") && digits(true) && name == ".exr";
}

Result<std::vector<EnvMapPlanEntry>> plan_environment_maps(std::span<const scene::VolumeDescription> volumes,
                                                           const std::filesystem::path& world_file,
                                                           const EnvMapBakeSettings& settings,
                                                           std::size_t first_index) {
  const std::string file = world_file.string();
  if (Status s = validate_env_map_settings(settings.map); !s.ok()) {
    return Error{file, s.error().element, s.error().message, s.error().kind};
  }
  if (settings.global == GlobalEnvMapSource::point && !scene::within_world_limit(settings.global_point)) {
    return Error{file, "global environment map", "the capture point must be finite and within 1e6 m of the origin",
                 ErrorKind::invalid_argument};
  }
  std::vector<EnvMapPlanEntry> plan;
  for (std::size_t v = 0; v < volumes.size(); ++v) {
    if (!volumes[v].environment_map) continue;
    if (!scene::within_world_limit(volumes[v].environment_capture_point)) {
      return Error{file, volumes[v].source.empty() ? "volumes[" + std::to_string(v) + "]" : volumes[v].source,
                   "the environment capture point must be finite and within 1e6 m of the origin"};
    }
    plan.push_back({static_cast<std::int64_t>(v), 0, volumes[v].environment_capture_point, {}});
  }
  if (settings.global != GlobalEnvMapSource::none) plan.push_back({-1, 0, settings.global_point, {}});
  if (first_index + plan.size() > kMaxEnvironmentMaps) {
    return Error{file, "environment maps", "more than " + std::to_string(kMaxEnvironmentMaps) + " maps",
                 ErrorKind::limit};
  }
  for (std::size_t k = 0; k < plan.size(); ++k) {
    plan[k].index = static_cast<std::int32_t>(first_index + k);
    plan[k].reference = environment_map_file_name(world_file, plan[k].index, settings.name_tag);
  }
  return plan;
}

namespace {
Result<EnvMapBakeReport> write_maps_in_arena(const PathTracer& tracer, std::span<const EnvMapPlanEntry> maps,
                                             const std::filesystem::path& folder, const EnvMapBakeSettings& settings,
                                             const std::atomic<bool>* cancel);
}  // namespace

Result<EnvMapBakeReport> write_environment_maps(const PathTracer& tracer, std::span<const EnvMapPlanEntry> maps,
                                                const std::filesystem::path& folder, const EnvMapBakeSettings& settings,
                                                const std::atomic<bool>* cancel) {
  const auto start = std::chrono::steady_clock::now();
  if (Status s = validate_env_map_settings(settings.map); !s.ok()) {
    return Error{folder.string(), s.error().element, s.error().message, s.error().kind};
  }
  // The captures and the prefilter run in an arena of the bake's thread count.
  tbb::task_arena arena(settings.threads == 0 ? tbb::task_arena::automatic : static_cast<int>(settings.threads));
  std::optional<Result<EnvMapBakeReport>> out;
  arena.execute([&] { out.emplace(write_maps_in_arena(tracer, maps, folder, settings, cancel)); });
  if (out->ok()) (*out)->seconds = seconds_since(start);
  return std::move(*out);
}

namespace {

Result<EnvMapBakeReport> write_maps_in_arena(const PathTracer& tracer, std::span<const EnvMapPlanEntry> maps,
                                             const std::filesystem::path& folder, const EnvMapBakeSettings& settings,
                                             const std::atomic<bool>* cancel) {
  EnvMapBakeReport report;
  for (const EnvMapPlanEntry& entry : maps) {
    if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) {
      return cancelled_error(folder.string(), "environment maps");
    }
    const auto map_start = std::chrono::steady_clock::now();
    EnvMapRecord record;
    record.volume = entry.volume;
    record.index = entry.index;
    record.reference = entry.reference;
    record.file = folder / entry.reference;
    record.capture_position = entry.position;
    const std::uint64_t key =
        hash_key({settings.seed, kEnvMapKeyTag,
                  record.volume < 0 ? kGlobalProbeVolume : static_cast<std::uint64_t>(record.volume)});
    Result<EnvMapWriteInfo> written = EnvMapWriteInfo{};
    if (record.volume < 0 && settings.global == GlobalEnvMapSource::sky) {
      // The sky is the same from everywhere: no capture, no parallax (global_point is recorded).
      const io::EnvironmentImage cube =
          render_sky_cube(tracer.sky(), settings.map.face_size, settings.map.samples_per_texel, key);
      auto chain = prefilter_ggx(cube, settings.map.prefilter);
      if (!chain.ok())
        return Error{record.file.string(), chain.error().element, chain.error().message, chain.error().kind};
      written = write_environment_map_exr(record.file, *chain, settings.map);
    } else {
      written = bake_environment_map(tracer, record.capture_position, settings.map, key, record.file, record.rays);
    }
    if (!written.ok()) return written.error();
    record.write = *written;
    record.seconds = seconds_since(map_start);
    report.rays += record.rays;
    report.maps.push_back(std::move(record));
  }
  return report;
}

}  // namespace

Result<EnvMapBakeReport> capture_environment_maps(const PathTracer& tracer,
                                                  std::span<const scene::VolumeDescription> volumes, ProbeWorld& world,
                                                  const std::filesystem::path& world_file,
                                                  const EnvMapBakeSettings& settings, const std::atomic<bool>* cancel) {
  const auto start = std::chrono::steady_clock::now();
  const std::string file = world_file.string();
  if (volumes.size() != world.volumes.size()) {
    return Error{file, "environment maps",
                 "the world has " + std::to_string(world.volumes.size()) + " volumes but " +
                     std::to_string(volumes.size()) + " descriptions were given"};
  }
  // Plan every map first, so the indices (and file names) do not depend on what fails.
  auto plan = plan_environment_maps(volumes, world_file, settings, world.environment_maps.size());
  if (!plan.ok()) return plan.error();
  auto report = write_environment_maps(tracer, *plan, world_file.parent_path(), settings, cancel);
  if (!report.ok()) {
    if (report.error().kind == ErrorKind::cancelled) return cancelled_error(file, "environment maps");
    return report.error();
  }
  // Only now touch the world: a failure above leaves it as it was.
  for (const EnvMapRecord& r : report->maps) {
    world.environment_maps.push_back(EnvironmentMap{r.reference, r.capture_position});
    if (r.volume >= 0) {
      world.volumes[static_cast<std::size_t>(r.volume)].environment_map = r.index;
    } else {
      world.settings.global_environment_map = r.index;
    }
  }
  report->seconds = seconds_since(start);
  return report;
}

}  // namespace probekit::bake
