// The bake: settings checks, memory planning, parallel deterministic capture, invalid-probe
// repair and world assembly (bake.h).
#include "probekit/bake/bake.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <new>
#include <optional>
#include <string>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "ftz_guard.h"
#include "probekit/bake/probe_visibility.h"
#include "probekit/bake/rng.h"
#include "probekit/bake/traced_scene.h"
#include "probekit/runtime/sh/lights.h"
#include "probekit/runtime/sh/storage.h"
#include "probekit/scene/volume_description.h"

namespace probekit::bake {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Flush-to-zero and denormals-are-zero while a capture traces (ftz_guard.h says why); every
// capture sets the same mode, so results stay identical whichever thread computes them.
using DenormalsAreZero = detail::FtzGuard;

enum class ProbeStatus : std::uint8_t { valid, relocated, filled, unfilled, invalid_kept };

struct ProbeRecord {
  RadianceSh sh{};
  CaptureStats stats;
  RayCounts rays;
  InvalidReason reason = InvalidReason::none;
  ProbeStatus status = ProbeStatus::valid;
  std::uint32_t surveys = 0;
  std::uint32_t captures = 0;
  std::uint32_t saturated = 0;
  Vec3 eye{};  // where its light was captured: the grid point, or where relocation moved it
  std::array<std::uint32_t, kOctantsPerProbe> planes{};  // occluder planes (BakeSettings::visibility)
};

unsigned resolve_threads(unsigned requested) {
  const auto allowed = static_cast<unsigned>(
      std::max<std::size_t>(1, tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
  const unsigned available = std::min(allowed, static_cast<unsigned>(std::max(1, tbb::info::default_concurrency())));
  return requested == 0 ? available : std::min(requested, std::max(available, 1u));
}

Error setting_error(const std::string& element, const std::string& message) {
  return Error{"", element, message, ErrorKind::invalid_argument};
}

}  // namespace

std::uint64_t probe_key(std::uint64_t seed, std::uint64_t volume, std::uint64_t probe, std::uint64_t attempt) {
  return hash_key({seed, volume, probe, attempt});
}

Error cancelled_error(std::string file, std::string element) {
  return Error{std::move(file), std::move(element), "cancelled", ErrorKind::cancelled};
}

Status validate_bake_settings(const BakeSettings& s) {
  if (s.capture.face_size < 1 || s.capture.face_size > kMaxCaptureFaceSize) {
    return setting_error("face size", "must be between 1 and " + std::to_string(kMaxCaptureFaceSize));
  }
  if (s.capture.samples_per_texel < 1 || s.capture.samples_per_texel > kMaxSamplesPerTexel) {
    return setting_error("samples", "must be between 1 and " + std::to_string(kMaxSamplesPerTexel));
  }
  if (s.path.max_bounces > kMaxBounces)
    return setting_error("bounces", "must be at most " + std::to_string(kMaxBounces));
  if (s.path.russian_roulette_bounces < 1)
    return setting_error("russian roulette", "must start after at least 1 bounce");
  const ValiditySettings& v = s.validity;
  if (!(v.back_face_threshold > 0.0f && v.back_face_threshold <= 1.0f)) {
    return setting_error("back-face threshold", "must be in (0, 1]");
  }
  if (!(v.max_relocation >= 0.0f && v.max_relocation < 0.5f)) {
    return setting_error("relocation", "must be in [0, 0.5) of the cell (a probe must stay in its own cell)");
  }
  if (!(v.reach >= 0.0f) || !std::isfinite(v.reach)) return setting_error("reach", "must be a finite distance >= 0");
  if (v.survey_face_size < 1 || v.survey_face_size > 256) return setting_error("survey face size", "must be 1..256");
  if (!(v.solid_threshold >= 0.0f && v.solid_threshold < 1.0f))
    return setting_error("solid threshold", "must be in [0, 1)");
  if (!(v.enclosure_cells >= 0.0f && v.enclosure_cells <= 4.0f)) {
    return setting_error("enclosure", "must be in [0, 4] cells (0 turns the enclosure test off)");
  }
  if (!(v.enclosed_share > 0.0f && v.enclosed_share <= 1.0f))
    return setting_error("enclosed share", "must be in (0, 1]");
  if (s.global.source == GlobalProbeSource::point && !scene::within_world_limit(s.global.point)) {
    return setting_error("global probe point", "must be finite and within 1e6 m of the origin");
  }
  if (s.global.source == GlobalProbeSource::light_rig && !sh_all_finite(s.global.rig)) {
    return setting_error("light rig", "must be finite");
  }
  return Ok{};
}

MemoryEstimate estimate_bake_memory(const BakeInputs& inputs, const BakeSettings& settings) {
  MemoryEstimate m;
  std::uint64_t probes = 0, largest = 0;
  for (const auto& d : inputs.volumes) {
    probes += d.density.count();
    largest = std::max(largest, d.density.count());
  }
  m.world_bytes = probes * (sizeof(RadianceSh) + 1 + sizeof(ProbeRecord) +
                            (settings.visibility ? kOctantsPerProbe * sizeof(std::uint32_t) : 0));
  if (settings.keep_cubemaps) {
    const std::uint64_t values = cubemap_value_count(settings.capture.face_size);
    m.cubemap_bytes = probes * values * sizeof(std::uint16_t) + largest * values * sizeof(float);
  }
  if (inputs.scene != nullptr) {
    m.embree_bytes = Tracer::estimate_embree_bytes(*inputs.scene);
    m.scene_bytes = inputs.scene->memory_bytes();
  }
  m.scene_bytes += inputs.sky.memory_bytes();
  m.workspace_bytes =
      static_cast<std::uint64_t>(resolve_threads(settings.threads)) * CaptureWorkspace::max_bytes(settings.capture);
  return m;
}

namespace {

struct VolumeSetup {
  ProbeVolume volume;
  std::uint64_t index = 0;  // in BakeInputs::volumes
  float reach = 0.0f;
  float enclosure = 0.0f;   // metres (validity.h)
  std::uint64_t first = 0;  // index of its first probe in the flat list
};

// Grid indices of a probe from its index in the volume (x fastest, then y, then z).
void grid_indices(const ProbeVolume& vol, std::uint64_t local, std::uint32_t& i, std::uint32_t& j, std::uint32_t& k) {
  const auto nx = static_cast<std::uint64_t>(vol.density.x);
  const auto ny = static_cast<std::uint64_t>(vol.density.y);
  i = static_cast<std::uint32_t>(local % nx);
  j = static_cast<std::uint32_t>((local / nx) % ny);
  k = static_cast<std::uint32_t>(local / (nx * ny));
}

// Where a probe of the flat list lives: its volume, its index there, and its cubemap values
// (when the bake keeps them).
class ProbeLocator {
 public:
  ProbeLocator(std::span<const VolumeSetup> volumes, std::vector<VolumeCubemaps>& cubemaps, int face_size)
      : volumes_(volumes), cubemaps_(cubemaps), cube_values_(cubemap_value_count(face_size)) {}

  void locate(std::uint64_t flat, std::size_t& v, std::uint64_t& local) const {
    // The last volume whose first probe is at or before flat.
    const auto it = std::upper_bound(volumes_.begin(), volumes_.end(), flat,
                                     [](std::uint64_t f, const VolumeSetup& s) { return f < s.first; });
    v = static_cast<std::size_t>(it - volumes_.begin()) - 1;
    local = flat - volumes_[v].first;
  }
  std::span<std::uint16_t> cubemap(std::size_t v, std::uint64_t local) const {
    if (cubemaps_.empty()) return {};
    return std::span<std::uint16_t>(cubemaps_[v].values).subspan(local * cube_values_, cube_values_);
  }

 private:
  std::span<const VolumeSetup> volumes_;
  std::vector<VolumeCubemaps>& cubemaps_;
  std::size_t cube_values_;
};

using Workspaces = tbb::enumerable_thread_specific<CaptureWorkspace>;

// Everything bake() does inside the task arena.
class Baker {
 public:
  Baker(const BakeInputs& inputs, const BakeSettings& settings, BakeControl* control)
      : inputs_(inputs), settings_(settings), control_(control) {}

  Result<BakeResult> run(std::vector<VolumeSetup>& volumes, std::uint64_t total_probes, const MemoryEstimate& estimate,
                         Clock::time_point start);

 private:
  bool cancelled() const { return control_ != nullptr && control_->cancel.load(std::memory_order_relaxed); }
  void add_rays(const RayCounts& r) const {
    if (control_ != nullptr) control_->rays.fetch_add(r.total(), std::memory_order_relaxed);
  }
  Result<std::unique_ptr<TracedScene>> trace_scene(const MemoryEstimate& estimate, BakeReport& report) const;
  std::vector<VolumeCubemaps> empty_cubemaps(std::span<const VolumeSetup> volumes) const;
  Status capture_all(const PathTracer& tracer, std::span<const VolumeSetup> volumes, const ProbeLocator& locator,
                     std::vector<ProbeRecord>& records, Workspaces& workspaces) const;
  Status repair_all(const PathTracer& tracer, std::span<const VolumeSetup> volumes, const ProbeLocator& locator,
                    std::vector<ProbeRecord>& records, Workspaces& workspaces) const;
  Status fit_visibility_all(const Tracer& tracer, std::span<const VolumeSetup> volumes, const ProbeLocator& locator,
                            std::vector<ProbeRecord>& records) const;
  VolumeReport assemble_volume(VolumeSetup& setup, std::size_t v, std::span<const ProbeRecord> records,
                               const RadianceSh& global, BakeReport& report) const;
  RadianceSh global_probe(const PathTracer& tracer, BakeReport& report) const;
  void capture(const PathTracer& tracer, const VolumeSetup& setup, std::uint64_t local, ProbeRecord& record,
               CaptureWorkspace& ws, std::span<std::uint16_t> cubemap) const;
  void repair(const PathTracer& tracer, const VolumeSetup& setup, std::uint64_t local, ProbeRecord& record,
              CaptureWorkspace& ws, std::span<std::uint16_t> cubemap) const;
  // The closed-solid survey at p (closed_solids.h), into stats (when the test is on).
  void survey_solids_at(const Tracer& tracer, const Vec3& p, std::uint64_t key, CaptureStats& stats,
                        RayCounts& rays) const;

  const BakeInputs& inputs_;
  const BakeSettings& settings_;
  BakeControl* control_;
  ClosedSolids solids_;
};

RadianceSh Baker::global_probe(const PathTracer& tracer, BakeReport& report) const {
  switch (settings_.global.source) {
    case GlobalProbeSource::light_rig: return settings_.global.rig;
    case GlobalProbeSource::point: {
      CaptureWorkspace ws;
      const DenormalsAreZero ftz;
      CaptureSettings cs = settings_.capture;
      cs.reach = kInfinity;
      ProbeCapture c =
          capture_probe(tracer, settings_.global.point, cs, probe_key(settings_.seed, kGlobalProbeVolume, 0, 0), ws);
      ++report.captures;
      report.rays += c.rays;
      report.saturated_values += c.stats.saturated_values;
      add_rays(c.rays);
      return c.sh;
    }
    case GlobalProbeSource::sky: break;
  }
  // The sky's light, and the distant (directional) lights: what an object far from every
  // volume receives, unshadowed.
  RadianceSh sh = inputs_.sky.radiance_sh();
  if (settings_.capture.include_direct) {
    for (const PunctualLight& light : tracer.lights().punctual()) {
      if (light.type == scene::LightType::directional) sh += sh_directional_light(light.to_light, light.intensity);
    }
  }
  return sh;
}

void Baker::survey_solids_at(const Tracer& tracer, const Vec3& p, std::uint64_t key, CaptureStats& stats,
                             RayCounts& rays) const {
  if (settings_.validity.detect_solids) survey_solids(tracer, solids_, p, hash_key({key, 2}), stats, rays);
}

void Baker::capture(const PathTracer& tracer, const VolumeSetup& setup, std::uint64_t local, ProbeRecord& record,
                    CaptureWorkspace& ws, std::span<std::uint16_t> cubemap) const {
  std::uint32_t i = 0, j = 0, k = 0;
  grid_indices(setup.volume, local, i, j, k);
  CaptureSettings cs = settings_.capture;
  cs.reach = setup.reach;
  cs.enclosure = setup.enclosure;
  record.eye = setup.volume.probe_position(i, j, k);
  const std::uint64_t key = probe_key(settings_.seed, setup.index, local, 0);
  const ProbeCapture c = capture_probe(tracer, record.eye, cs, key, ws, cubemap);
  record.sh = c.sh;
  record.stats = c.stats;
  record.rays = c.rays;
  survey_solids_at(tracer.tracer(), record.eye, key, record.stats, record.rays);
  record.captures = 1;
  record.saturated = c.stats.saturated_values;
  record.reason = classify_probe(record.stats, settings_.validity);
  record.status = record.reason == InvalidReason::none ? ProbeStatus::valid : ProbeStatus::invalid_kept;
  add_rays(record.rays);
}

void Baker::repair(const PathTracer& tracer, const VolumeSetup& setup, std::uint64_t local, ProbeRecord& record,
                   CaptureWorkspace& ws, std::span<std::uint16_t> cubemap) const {
  const ProbeVolume& vol = setup.volume;
  std::uint32_t i = 0, j = 0, k = 0;
  grid_indices(vol, local, i, j, k);
  const Vec3 origin = vol.probe_position(i, j, k);
  RayCounts plan_rays;
  const std::vector<Vec3> candidates = plan_relocation(tracer.tracer(), origin, record.stats, record.reason, vol.box,
                                                       cell_spacing(vol), settings_.validity, plan_rays, solids_);
  record.rays += plan_rays;
  add_rays(plan_rays);
  CaptureSettings cs = settings_.capture;
  cs.reach = setup.reach;
  cs.enclosure = setup.enclosure;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    if (cancelled()) return;
    const Vec3 p = origin + candidates[c];
    const std::uint64_t key = probe_key(settings_.seed, setup.index, local, 1 + c);
    RayCounts survey_rays;
    CaptureStats survey = survey_probe(tracer.tracer(), p, settings_.validity.survey_face_size, setup.reach,
                                       hash_key({key, 1}), survey_rays, setup.enclosure);
    survey_solids_at(tracer.tracer(), p, key, survey, survey_rays);
    ++record.surveys;
    record.rays += survey_rays;
    add_rays(survey_rays);
    if (classify_probe(survey, settings_.validity) != InvalidReason::none) continue;
    ProbeCapture full = capture_probe(tracer, p, cs, key, ws, cubemap);
    ++record.captures;
    record.rays += full.rays;
    add_rays(full.rays);
    // The same point: the survey's closed-solid rays hold for the capture too.
    full.stats.solid_rays = survey.solid_rays;
    full.stats.solid_back_hits = survey.solid_back_hits;
    full.stats.nearest_solid_back = survey.nearest_solid_back;
    full.stats.nearest_solid_back_direction = survey.nearest_solid_back_direction;
    if (classify_probe(full.stats, settings_.validity) != InvalidReason::none) continue;
    record.sh = full.sh;
    record.saturated = full.stats.saturated_values;
    record.status = ProbeStatus::relocated;
    record.eye = p;
    return;
  }
}

// The tracer, the lights (the scene's baked lights plus the sky's sun) and the path tracer,
// built as every tool after the bake builds them (traced_scene.h).
Result<std::unique_ptr<TracedScene>> Baker::trace_scene(const MemoryEstimate& estimate, BakeReport& report) const {
  TracerOptions topts;
  if (settings_.memory_limit_bytes != 0) {
    // Embree may use what the rest of the estimate leaves of the limit.
    const std::uint64_t others = estimate.total() - estimate.embree_bytes;
    topts.memory_limit_bytes = settings_.memory_limit_bytes > others ? settings_.memory_limit_bytes - others : 1;
  }
  auto traced = TracedScene::create(*inputs_.scene, inputs_.sky, settings_.path, topts);
  if (!traced.ok()) return traced.error();
  const LightSet& lights = (*traced)->lights();
  report.realtime_lights_skipped = lights.realtime_lights_skipped();
  report.punctual_lights = lights.punctual().size();
  report.emissive_triangles = lights.emitter_count();
  return traced;
}

std::vector<VolumeCubemaps> Baker::empty_cubemaps(std::span<const VolumeSetup> volumes) const {
  std::vector<VolumeCubemaps> cubemaps;
  if (!settings_.keep_cubemaps) return cubemaps;
  cubemaps.resize(volumes.size());
  for (std::size_t v = 0; v < volumes.size(); ++v) {
    VolumeCubemaps& vc = cubemaps[v];
    vc.face_size = settings_.capture.face_size;
    vc.density = volumes[v].volume.density;
    vc.values.assign(volumes[v].volume.density.count() * cubemap_value_count(vc.face_size), 0);
  }
  return cubemaps;
}

// Capture: every probe in parallel, each writing its own record.
Status Baker::capture_all(const PathTracer& tracer, std::span<const VolumeSetup> volumes, const ProbeLocator& locator,
                          std::vector<ProbeRecord>& records, Workspaces& workspaces) const {
  tbb::parallel_for(
      tbb::blocked_range<std::uint64_t>(0, records.size(), 1),
      [&](const tbb::blocked_range<std::uint64_t>& range) {
        const DenormalsAreZero ftz;
        CaptureWorkspace& ws = workspaces.local();
        for (std::uint64_t flat = range.begin(); flat != range.end(); ++flat) {
          if (cancelled()) return;
          std::size_t v = 0;
          std::uint64_t local = 0;
          locator.locate(flat, v, local);
          capture(tracer, volumes[v], local, records[flat], ws, locator.cubemap(v, local));
          if (control_ != nullptr) control_->probes_done.fetch_add(1, std::memory_order_relaxed);
        }
      },
      tbb::simple_partitioner());
  if (cancelled()) return cancelled_error(inputs_.scene->source, "bake");
  return Ok{};
}

// Repair: relocation in parallel, over the invalid probes in flat order.
Status Baker::repair_all(const PathTracer& tracer, std::span<const VolumeSetup> volumes, const ProbeLocator& locator,
                         std::vector<ProbeRecord>& records, Workspaces& workspaces) const {
  std::vector<std::uint64_t> invalid;
  for (std::uint64_t flat = 0; flat < records.size(); ++flat) {
    if (records[flat].reason != InvalidReason::none) invalid.push_back(flat);
  }
  if (control_ != nullptr) control_->repairs_total.store(invalid.size());
  if (!settings_.validity.relocate || invalid.empty()) return Ok{};
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, invalid.size(), 1),
      [&](const tbb::blocked_range<std::size_t>& range) {
        const DenormalsAreZero ftz;
        CaptureWorkspace& ws = workspaces.local();
        for (std::size_t r = range.begin(); r != range.end(); ++r) {
          if (cancelled()) return;
          std::size_t v = 0;
          std::uint64_t local = 0;
          locator.locate(invalid[r], v, local);
          repair(tracer, volumes[v], local, records[invalid[r]], ws, locator.cubemap(v, local));
          if (control_ != nullptr) control_->repairs_done.fetch_add(1, std::memory_order_relaxed);
        }
      },
      tbb::simple_partitioner());
  if (cancelled()) return cancelled_error(inputs_.scene->source, "bake");
  return Ok{};
}

// Visibility: the occluder planes of every probe with good light, in parallel (the others get
// no weight in the lookup, so their planes would never be read).
Status Baker::fit_visibility_all(const Tracer& tracer, std::span<const VolumeSetup> volumes,
                                 const ProbeLocator& locator, std::vector<ProbeRecord>& records) const {
  if (!settings_.visibility) return Ok{};
  tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, records.size(), 64),
                    [&](const tbb::blocked_range<std::uint64_t>& range) {
                      const DenormalsAreZero ftz;
                      for (std::uint64_t flat = range.begin(); flat != range.end(); ++flat) {
                        if (cancelled()) return;
                        ProbeRecord& rec = records[flat];
                        if (rec.status != ProbeStatus::valid && rec.status != ProbeStatus::relocated) continue;
                        std::size_t v = 0;
                        std::uint64_t local = 0;
                        locator.locate(flat, v, local);
                        const ProbeVolume& vol = volumes[v].volume;
                        std::uint32_t i = 0, j = 0, k = 0;
                        grid_indices(vol, local, i, j, k);
                        RayCounts rays;
                        rec.planes = fit_occluder_planes(tracer, rec.eye, vol.probe_position(i, j, k), vol.box,
                                                         octant_cell_extent(vol), cell_diagonal(vol), rays);
                        rec.rays += rays;
                        add_rays(rays);
                      }
                    });
  if (cancelled()) return cancelled_error(inputs_.scene->source, "bake");
  return Ok{};
}

// One volume of the world from its records, with what relocation could not save filled from
// valid neighbours; the totals go into report.
VolumeReport Baker::assemble_volume(VolumeSetup& setup, std::size_t v, std::span<const ProbeRecord> records,
                                    const RadianceSh& global, BakeReport& report) const {
  ProbeVolume& vol = setup.volume;
  const std::uint64_t count = vol.density.count();
  VolumeReport vr;
  vr.name = vol.name;
  vr.source = inputs_.volumes[v].source;
  vr.density = vol.density;
  vr.probes = count;
  vr.reach = setup.reach;
  std::vector<std::uint8_t> usable(count, 0);
  if (settings_.visibility) vol.visibility.assign(count * kOctantsPerProbe, kClearOctant);
  for (std::uint64_t p = 0; p < count; ++p) {
    const ProbeRecord& rec = records[setup.first + p];
    vol.probes[p] = rec.sh;
    if (settings_.visibility)
      std::copy(rec.planes.begin(), rec.planes.end(), vol.visibility.data() + p * kOctantsPerProbe);
    if (rec.reason == InvalidReason::inside_geometry) ++vr.inside_geometry;
    if (rec.reason == InvalidReason::outside_world) ++vr.outside_world;
    if (rec.reason == InvalidReason::inside_solid) ++vr.inside_solid;
    if (rec.reason == InvalidReason::enclosed) ++vr.enclosed;
    if (rec.status == ProbeStatus::relocated) ++vr.relocated;
    usable[p] = rec.status == ProbeStatus::valid || rec.status == ProbeStatus::relocated ? 1 : 0;
    vol.validity[p] = usable[p];
    vr.valid += usable[p];
    report.rays += rec.rays;
    report.captures += rec.captures;
    report.surveys += rec.surveys;
    report.saturated_values += rec.saturated;
  }
  if (settings_.validity.fill && vr.valid < count) {
    std::size_t unfilled = 0;
    vr.filled = fill_invalid_probes(vol, vol.probes, usable, global, &unfilled);
    vr.unfilled = unfilled;
  }
  return vr;
}

Result<BakeResult> Baker::run(std::vector<VolumeSetup>& volumes, std::uint64_t total_probes,
                              const MemoryEstimate& estimate, Clock::time_point start) {
  BakeResult result;
  BakeReport& report = result.report;
  report.memory = estimate;
  report.sky = inputs_.sky.description();
  report.threads = static_cast<unsigned>(tbb::this_task_arena::max_concurrency());
  report.probes = total_probes;
  auto traced = trace_scene(estimate, report);
  if (!traced.ok()) return traced.error();
  if (settings_.validity.detect_solids) solids_ = ClosedSolids::find(*inputs_.scene);
  report.closed_solids = solids_.count();
  const Tracer& tracer = (*traced)->tracer();
  const PathTracer& path_tracer = (*traced)->paths();
  const RadianceSh global = global_probe(path_tracer, report);
  report.setup_seconds = seconds_since(start);

  // Per-probe results in the flat order: the parallel phases write disjoint records, the
  // sequential ones below read them in order.
  std::vector<ProbeRecord> records(total_probes);
  result.cubemaps = empty_cubemaps(volumes);
  const ProbeLocator locator(volumes, result.cubemaps, settings_.capture.face_size);
  Workspaces workspaces;
  const auto capture_start = Clock::now();
  if (Status s = capture_all(path_tracer, volumes, locator, records, workspaces); !s.ok()) return s.error();
  report.capture_seconds = seconds_since(capture_start);
  const auto repair_start = Clock::now();
  if (Status s = repair_all(path_tracer, volumes, locator, records, workspaces); !s.ok()) return s.error();
  report.repair_seconds = seconds_since(repair_start);
  const auto visibility_start = Clock::now();
  if (Status s = fit_visibility_all(tracer, volumes, locator, records); !s.ok()) return s.error();
  report.visibility_seconds = seconds_since(visibility_start);
  const auto assemble_start = Clock::now();

  result.world.global_probe = global;
  result.world.volumes.reserve(volumes.size());
  for (std::size_t v = 0; v < volumes.size(); ++v) {
    report.volumes.push_back(assemble_volume(volumes[v], v, records, global, report));
    result.world.volumes.push_back(std::move(volumes[v].volume));
  }
  report.repair_seconds += seconds_since(assemble_start);
  if (auto embree_error = tracer.first_error()) return *embree_error;
  report.embree_bytes = tracer.embree_bytes();
  if (settings_.keep_traced_scene) result.traced_scene = std::move(*traced);
  report.total_seconds = seconds_since(start);
  if (auto status = validate_world(result.world, inputs_.scene->source); !status.ok()) return status.error();
  return result;
}

// Adds volume v's probe count to total, refusing a volume or a world beyond the limits.
Status count_probes(const scene::VolumeDescription& d, std::size_t v, const std::string& file, std::uint64_t& total) {
  const std::uint64_t count = d.density.count();
  const std::string element = d.source.empty() ? "volumes[" + std::to_string(v) + "]" : d.source;
  if (count == 0 || count > kMaxProbesPerVolume) {
    return Error{file, element, "a volume must have between 1 and " + std::to_string(kMaxProbesPerVolume) + " probes"};
  }
  total += count;
  if (total > kMaxWorldProbes) {
    return Error{file, element, "the world would exceed " + std::to_string(kMaxWorldProbes) + " probes"};
  }
  return Ok{};
}

Status check_memory_limit(const MemoryEstimate& estimate, const BakeSettings& settings, const std::string& file) {
  if (settings.memory_limit_bytes == 0 || estimate.total() <= settings.memory_limit_bytes) return Ok{};
  return Error{file, "memory",
               "the bake needs about " + format_bytes(estimate.total()) + " (probes " +
                   format_bytes(estimate.world_bytes) + ", cubemaps " + format_bytes(estimate.cubemap_bytes) +
                   ", ray-tracing structure " + format_bytes(estimate.embree_bytes) + ", per-thread scratch " +
                   format_bytes(estimate.workspace_bytes) + ", scene " + format_bytes(estimate.scene_bytes) +
                   "), more than the limit of " + format_bytes(settings.memory_limit_bytes) +
                   "; raise it with --memory-limit or lower the face size, the probe count or the threads",
               ErrorKind::limit};
}

}  // namespace

Status validate_bake_inputs(const BakeInputs& inputs, const BakeSettings& settings) {
  if (inputs.scene == nullptr) return Error{"", "bake", "no scene"};
  const std::string& file = inputs.scene->source;
  if (auto status = validate_bake_settings(settings); !status.ok()) {
    Error e = status.error();
    e.file = file;
    return e;
  }
  if (inputs.volumes.size() > kMaxVolumes)
    return Error{file, "volumes", "more than " + std::to_string(kMaxVolumes) + " volumes"};
  if (!inputs.volume_keys.empty() && inputs.volume_keys.size() != inputs.volumes.size()) {
    return Error{file, "volumes", "volume_keys must be empty or hold one key per volume"};
  }
  return Ok{};
}

Result<BakeResult> bake(const BakeInputs& inputs, const BakeSettings& settings, BakeControl* control) {
  const auto start = Clock::now();
  if (Status s = validate_bake_inputs(inputs, settings); !s.ok()) return s.error();
  const std::string& file = inputs.scene->source;

  // Counts and the memory estimate come first: a volume's probes are allocated when it is set
  // up, so a bake over the limit must be refused before that.
  std::uint64_t total = 0;
  for (std::size_t v = 0; v < inputs.volumes.size(); ++v) {
    if (Status s = count_probes(inputs.volumes[v], v, file, total); !s.ok()) return s.error();
  }
  if (control != nullptr) control->probes_total.store(total);
  const MemoryEstimate estimate = estimate_bake_memory(inputs, settings);
  if (Status s = check_memory_limit(estimate, settings, file); !s.ok()) return s.error();

  std::vector<VolumeSetup> volumes;
  volumes.reserve(inputs.volumes.size());
  std::uint64_t first = 0;
  for (std::size_t v = 0; v < inputs.volumes.size(); ++v) {
    VolumeSetup setup;
    setup.volume = scene::to_probe_volume(inputs.volumes[v]);
    setup.index = inputs.volume_keys.empty() ? v : inputs.volume_keys[v];
    setup.first = first;
    setup.reach = volume_reach(setup.volume, settings.validity);
    setup.enclosure = volume_enclosure(setup.volume, settings.validity);
    first += inputs.volumes[v].density.count();
    volumes.push_back(std::move(setup));
  }

  tbb::task_arena arena(static_cast<int>(resolve_threads(settings.threads)));
  std::optional<Result<BakeResult>> out;
  try {
    arena.execute([&] {
      Baker baker(inputs, settings, control);
      out.emplace(baker.run(volumes, total, estimate, start));
    });
  } catch (const std::bad_alloc&) {
    return Error{file, "memory", "out of memory during the bake (lower --memory-limit to be warned before allocating)",
                 ErrorKind::out_of_memory};
  } catch (const std::exception& e) {
    return Error{file, "bake", std::string("internal error: ") + e.what(), ErrorKind::internal};
  }
  return std::move(*out);
}

}  // namespace probekit::bake
