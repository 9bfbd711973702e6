// The demo's phases (demo_pipeline.h): library calls in order, each a function, each timed.
#include "demo_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <map>
#include <optional>
#include <thread>

#include <sys/resource.h>
#include <tbb/global_control.h>

#include "cancel_signals.h"
#include "command_registry.h"
#include "demo_report.h"
#include "probekit/bake/bake_log.h"
#include "probekit/bake/hemisphere_sky.h"
#include "probekit/bake/publish.h"
#include "probekit/bake/shard.h"
#include "probekit/bake/traced_scene.h"
#include "probekit/io/staging_folder.h"
#include "probekit/io/world_picture.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/scene/track_export.h"
#include "probekit/scene/track_map.h"

namespace probekit::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// User + system CPU time of the process so far (all threads), seconds.
double cpu_now() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(u.ru_utime) + seconds(u.ru_stime);
}

void write_bytes(const fs::path& path, std::span<const std::uint8_t> bytes) {
  if (const Status s = write_file_atomic(path, bytes); !s.ok()) throw ToolError(s.error());
}

void write_text(const fs::path& path, const std::string& text) {
  if (const Status s = write_file_atomic(path, std::string_view(text)); !s.ok()) throw ToolError(s.error());
}

void write_picture(const fs::path& path, const io::ImageRgb8& image) {
  if (const Status s = io::write_png(path, image); !s.ok()) throw ToolError(s.error());
}

std::string machine_description() {
  std::string model = "unknown CPU";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) model = line.substr(colon + 2);
      break;
    }
  }
  return model + ", " + std::to_string(std::max(1u, std::thread::hardware_concurrency())) + " hardware threads";
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

// A camera on the road at arc length s, 3 m up and 2 m left of the centreline, looking 24 m
// ahead; three car-sized spheres (radius 0.9 m, 15 cm above the asphalt) ahead of it, in both
// lanes. Cars are what a racing game lights with probes; spheres show every normal at once.
struct PlaceSetup {
  bake::PreviewCamera camera;
  std::vector<Vec3> spheres;
};

constexpr float kCarRadius = 0.9f;

PlaceSetup road_place(const scene::TrackCentreline& line, float s, float aspect) {
  const scene::TrackFrame f = line.frame(s);
  const scene::TrackFrame ahead = line.frame(s + 24.0f);
  PlaceSetup p;
  p.camera = bake::camera_look_at(f.position + f.up * 3.0f - f.right * 2.0f, ahead.position + ahead.up * 1.0f, 55.0f);
  p.camera.aspect = aspect;
  const float along[3] = {9.0f, 15.0f, 23.0f};
  const float lateral[3] = {-3.0f, 3.0f, 0.0f};
  for (int k = 0; k < 3; ++k) {
    const scene::TrackFrame g = line.frame(s + along[k]);
    p.spheres.push_back(g.position + g.right * lateral[k] + g.up * (kCarRadius + 0.15f));
  }
  return p;
}

// The four places: the start/finish gantry (emissive lights, grandstand), inside the first
// tunnel (its own probes and environment map, light from the lamps and the mouths), the
// overpass (a shadowed strip under the bridge), and the open road half a lap away.
std::vector<std::pair<DemoPlace, PlaceSetup>> choose_places(const scene::TrackWorld& track, int count, float aspect) {
  const scene::TrackCentreline& line = track.centreline;
  const float L = line.length();
  std::vector<std::pair<DemoPlace, PlaceSetup>> out;
  auto add = [&](const char* name, const char* title, float s) {
    DemoPlace place;
    place.name = name;
    place.title = title;
    place.s = line.wrap(s);
    place.picture = std::string("preview-") + name + ".png";
    out.emplace_back(place, road_place(line, place.s, aspect));
  };
  add("start-finish", "Start/finish gantry", L - 26.0f);
  const scene::TrackTunnel& t = track.tunnels.front();
  add("tunnel", "Inside the tunnel", t.s_begin + std::min(30.0f, 0.35f * (t.s_end - t.s_begin)));
  add("overpass", "Under the overpass", track.overpass.s - 18.0f);
  add("open-road", "Open road, half a lap on", 0.5f * L);
  out.resize(static_cast<std::size_t>(std::clamp(count, 0, 4)));
  return out;
}

// A region of the map around a point, `half` metres each way.
Aabb region_around(const Vec3& centre, float half) {
  return Aabb{centre - Vec3{half, 0.0f, half}, centre + Vec3{half, 0.0f, half}};
}

std::vector<DemoValidity> validity_by_kind(const scene::VolumePlacement& placement, const bake::BakeReport& report,
                                           const ProbeWorld& world) {
  std::map<std::string, DemoValidity> by_kind;
  std::vector<std::string> order;
  for (std::size_t v = 0; v < placement.volumes.size(); ++v) {
    const std::string kind = scene::to_string(placement.kinds[v]);
    if (!by_kind.count(kind)) order.push_back(kind);
    DemoValidity& d = by_kind[kind];
    d.kind = kind;
    const bake::VolumeReport& r = report.volumes[v];
    const ProbeVolume& pv = world.volumes[v];
    d.volumes += 1;
    d.probes += r.probes;
    d.invalid_found += r.invalid_found();
    d.relocated += r.relocated;
    d.filled += r.filled + r.unfilled;
    const bool chain =
        placement.kinds[v] == scene::PlacedVolumeKind::road || placement.kinds[v] == scene::PlacedVolumeKind::tunnel;
    if (chain && d.invalid_by_layer.size() < pv.density.y) {
      d.invalid_by_layer.resize(pv.density.y, 0);
      d.probes_by_layer.resize(pv.density.y, 0);
    }
    for (std::uint32_t k = 0; k < pv.density.z; ++k) {
      for (std::uint32_t j = 0; j < pv.density.y; ++j) {
        for (std::uint32_t i = 0; i < pv.density.x; ++i) {
          const bool valid = pv.is_valid(pv.probe_index(i, j, k));
          if (!valid) d.invalid_in_world += 1;
          if (chain) {
            d.probes_by_layer[j] += 1;
            if (!valid) d.invalid_by_layer[j] += 1;
          }
        }
      }
    }
  }
  std::vector<DemoValidity> out;
  for (const std::string& k : order) out.push_back(by_kind[k]);
  return out;
}

// What the phases share: the inputs, what each phase makes for the next ones, and the
// publication that puts the bake's outputs (maps, world, log) in place together.
struct DemoRun {
  DemoRun(const DemoSettings& s, fs::path folder, DemoResult& r) : settings(s), dir(std::move(folder)), result(r) {}
  const DemoSettings& settings;
  const fs::path dir;
  DemoResult& result;
  std::optional<scene::TrackWorld> track;
  scene::VolumePlacement placement;
  bake::BakeInputs inputs;
  bake::BakeSettings bake_settings;
  bake::BakeResult baked;
  std::unique_ptr<bake::TracedScene> traced;
  bake::EnvMapBakeSettings env;
  bake::Publication publication{"world"};
  bake::BakeControl control;  // its cancel flag is raised by Ctrl-C, SIGTERM or SIGHUP
  fs::path published;  // where dir's files go when the run is complete (the output folder)
  fs::path world_path() const { return dir / "world.probes"; }
};

// Times each phase (wall clock and process CPU time) and reports it as one progress line.
class PhaseTimer {
 public:
  PhaseTimer(DemoResult& result, const std::function<void(const std::string&)>& progress,
             const std::atomic<bool>& cancel)
      : result_(result),
        progress_(progress),
        cancel_(cancel),
        start_(Clock::now()),
        cpu_start_(cpu_now()),
        cpu_mark_(cpu_start_) {}

  // A cancelled run stops before its next phase (the bake and the maps also stop inside theirs).
  template <class F>
  void run(const char* name, F&& phase) {
    if (cancel_.load()) throw ToolError("", "cancelled", ErrorKind::cancelled);
    const auto t0 = Clock::now();
    const std::string what = phase();
    record(name, t0);
    report(name, what);
  }
  // The last phase: recorded, with the total, before `finish` runs, so what it writes has
  // every phase.
  template <class F>
  void run_last(const char* name, F&& phase, const std::function<void()>& finish) {
    if (cancel_.load()) throw ToolError("", "cancelled", ErrorKind::cancelled);
    const auto t0 = Clock::now();
    const std::string what = phase();
    record(name, t0);
    result_.phases.push_back({"total", since(start_), cpu_mark_ - cpu_start_});
    finish();
    report(name, what);
  }

 private:
  void record(const char* name, Clock::time_point t0) {
    const double cpu = cpu_now();
    result_.phases.push_back({name, since(t0), cpu - cpu_mark_});
    cpu_mark_ = cpu;
  }
  void report(const char* name, const std::string& what) {
    const DemoPhase* phase = nullptr;
    for (const DemoPhase& p : result_.phases) {
      if (p.name == name) phase = &p;
    }
    char line[256];
    std::snprintf(line, sizeof line, "%-9s %6.1f s  %s", name, phase->seconds, what.c_str());
    progress_(line);
  }

  DemoResult& result_;
  const std::function<void(const std::string&)>& progress_;
  const std::atomic<bool>& cancel_;
  Clock::time_point start_;
  double cpu_start_;
  double cpu_mark_;
};

std::string printf_string(const char* pattern, auto... values) {
  char line[256];
  std::snprintf(line, sizeof line, pattern, values...);
  return line;
}

// --- generate: the track, its volumes, the .glb.
std::string generate_phase(DemoRun& run) {
  scene::TrackSettings ts;
  ts.length_m = run.settings.length_m;
  ts.seed = run.settings.seed;
  run.track.emplace(value_or_throw(scene::generate_track(ts)));
  const scene::TrackWorld& track = *run.track;
  run.placement = value_or_throw(scene::place_volumes(track));
  write_bytes(run.dir / "track.glb", value_or_throw(scene::export_track_glb(track, run.placement)));
  DemoResult& result = run.result;
  result.track = track.stats;
  result.track_length_3d = track.centreline.length_3d();
  result.triangles = track.scene.triangle_count();
  result.volume_count = run.placement.volumes.size();
  for (const scene::PlacedVolumeKind kind :
       {scene::PlacedVolumeKind::road, scene::PlacedVolumeKind::tunnel, scene::PlacedVolumeKind::overpass_line,
        scene::PlacedVolumeKind::paddock_sheet, scene::PlacedVolumeKind::garage_point}) {
    result.volumes_by_kind.emplace_back(scene::to_string(kind), run.placement.count(kind));
  }
  return printf_string("%.0f m track, %zu triangles, %zu volumes, %llu probes -> track.glb",
                       static_cast<double>(run.settings.length_m), result.triangles, result.volume_count,
                       static_cast<unsigned long long>(run.placement.probe_count()));
}

// --- bake.
std::string bake_phase(DemoRun& run) {
  run.inputs.scene = &run.track->scene;
  run.inputs.volumes = run.placement.volumes;
  run.inputs.sky = bake::track_sky(run.track->sky);
  bake::BakeSettings& bs = run.bake_settings;
  bs.capture.face_size = run.settings.face_size;
  bs.capture.samples_per_texel = run.settings.samples_per_texel;
  bs.path.max_bounces = run.settings.bounces;
  bs.seed = run.settings.seed;
  bs.threads = run.settings.threads;
  bs.keep_traced_scene = true;  // the maps, verify and previews trace the bake's own scene
  // The global probe: the placement's analytic sky (hemisphere plus sun, no occlusion), what an
  // object far from every volume sees.
  bs.global.source = bake::GlobalProbeSource::light_rig;
  bs.global.rig = run.placement.global_probe;
  run.baked = value_or_throw(bake::bake(run.inputs, bs, &run.control));
  run.result.bake = run.baked.report;
  run.traced = std::move(run.baked.traced_scene);
  if (!run.traced) throw ToolError("the bake returned no traced scene");
  const bake::BakeReport& report = run.baked.report;
  return printf_string("%llu probes, %.0f probes/s, %.1f Mrays/s, %u threads",
                       static_cast<unsigned long long>(report.probes), report.probes_per_second(),
                       report.rays_per_second() * 1e-6, report.threads);
}

// --- environment maps, staged before the world (it names them).
std::string envmaps_phase(DemoRun& run) {
  run.env.seed = run.settings.seed;
  run.env.global = bake::GlobalEnvMapSource::sky;
  run.env.map.face_size = run.settings.envmap_size;
  run.env.map.samples_per_texel = run.settings.envmap_samples;
  run.env.name_tag = bake::environment_map_tag(
      bake::fingerprint_bake(run.inputs, run.bake_settings, &run.env, ShEncoding::float32, "world.probes"));
  run.result.envmaps = value_or_throw(run.publication.capture_environment_maps(
      run.traced->paths(), run.inputs.volumes, run.baked.world, run.world_path(), run.env, &run.control.cancel));
  return printf_string("%zu maps of %d^2 texels a face", run.result.envmaps.maps.size(), run.settings.envmap_size);
}

// --- write: the world (measuring the other encodings) and the log, published with the maps.
std::string write_phase(DemoRun& run) {
  for (const ShEncoding e : {ShEncoding::float32, ShEncoding::half, ShEncoding::compact32}) {
    ProbesWriteOptions options;
    options.encoding = e;
    const std::vector<std::uint8_t> bytes = value_or_throw(write_probes(run.baked.world, options));
    run.result.encodings.push_back({to_string(e), bytes.size(), static_cast<std::uint32_t>(sh_encoded_size(e))});
    if (e == ShEncoding::float32) {
      value_or_throw(
          run.publication.stage(run.world_path(), [&](const fs::path& p) { return write_file_atomic(p, bytes); }));
    }
  }
  bake::BakeLogContext context;
  context.scene = (run.published / "track.glb").string();
  context.world = (run.published / "world.probes").string();  // where it will be, not the staging copy
  context.environment_maps = &run.result.envmaps;
  context.environment_map_settings = run.env;
  value_or_throw(run.publication.stage_text(run.dir / "world.bake.json",
                                            bake::bake_log_json(run.baked.report, run.bake_settings, context)));
  value_or_throw(run.publication.commit());
  run.result.validity = validity_by_kind(run.placement, run.baked.report, run.baked.world);
  return "world.probes, world.bake.json";
}

// --- verify.
std::string verify_phase(DemoRun& run) {
  bake::VerifySettings vs;
  vs.points = run.settings.verify_points;
  vs.normals = run.settings.verify_normals;
  vs.reference_samples = run.settings.verify_samples;
  vs.floor_face_size = run.settings.face_size;
  vs.reject_outside_world = true;  // where a player can be
  vs.seed = run.settings.seed;
  const bake::VerifyReport& verify = run.result.verify =
      value_or_throw(bake::verify_world(run.traced->paths(), run.baked.world, vs));
  write_picture(run.dir / "verify.png", bake::render_verify_figure(verify));
  write_text(run.dir / "verify.json", bake::verify_report_json(verify));
  return printf_string("world error median %.1f%%, p95 %.1f%% (L2 floor median %.1f%%), %u points",
                       100.0 * verify.world.median, 100.0 * verify.world.p95, 100.0 * verify.floor.median,
                       verify.points_used);
}

// --- previews.
std::string previews_phase(DemoRun& run) {
  constexpr float kAspect = 16.0f / 9.0f;
  const int width = run.settings.preview_width;
  const auto places = choose_places(*run.track, run.settings.preview_places, kAspect);
  for (std::size_t i = 0; i < places.size(); ++i) {
    DemoPlace place = places[i].first;
    bake::PreviewSettings ps;
    ps.width = width;
    ps.height = static_cast<int>(std::lround(static_cast<float>(width) / kAspect));
    ps.sphere_centres = places[i].second.spheres;
    ps.sphere_radius = kCarRadius;
    ps.closeup_size = std::clamp(width / 6, 32, 160);
    ps.reference_face_size = 24;
    ps.reference_samples_per_texel = 8;
    ps.seed = run.settings.seed + i;
    const bake::PreviewResult preview =
        value_or_throw(bake::render_preview(run.traced->paths(), run.baked.world, places[i].second.camera, ps));
    write_picture(run.dir / place.picture, preview.image);
    place.spheres = preview.spheres;
    place.exposure = preview.exposure;
    run.result.places.push_back(std::move(place));
  }
  return printf_string("%zu places", run.result.places.size());
}

// --- render: the race on the real-time renderer.
std::string render_phase(DemoRun& run) {
  DemoRender& r = run.result.race =
      render_demo_race(run.track->scene, run.baked.world, run.dir, run.settings.render);
  if (!r.done) return "skipped: " + r.skipped_because;
  const DemoPassTime& frame = r.passes.back();
  return printf_string("%d frames of 4 players at %dx%d, %.0f ms a frame%s", r.frames, r.width, r.height,
                       frame.cpu_mean_ms, r.video.empty() ? " (no video)" : ", race.webm");
}

// --- report: the maps (the HTML and JSON are written once every phase is timed).
std::string maps_phase(DemoRun& run) {
  const scene::TrackWorld& track = *run.track;
  io::WorldPictureSettings overview;
  overview.max_size = run.settings.map_size;
  const io::WorldPicture pic = scene::render_track_map(track, run.baked.world, overview);
  write_picture(run.dir / "map.png", io::to_rgb8(pic.image));
  run.result.maps.push_back({"overview", "map.png", pic.probes_drawn, pic.metres_per_pixel});
  for (const DemoPlace& place : run.result.places) {
    io::WorldPictureSettings zoom;
    zoom.max_size = 480;
    zoom.margin = 0.0f;
    zoom.region = region_around(track.centreline.frame(place.s + 14.0f).position, 40.0f);
    const io::WorldPicture z = scene::render_track_map(track, run.baked.world, zoom);
    const std::string name = "map-" + place.name + ".png";
    write_picture(run.dir / name, io::to_rgb8(z.image));
    run.result.maps.push_back({place.name, name, z.probes_drawn, z.metres_per_pixel});
  }
  return "index.html, demo.json, maps";
}

fs::path make_output_folder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw ToolError(dir.string(), "cannot create the output folder");
  return dir;
}

// Every phase in order; the last writes the report and moves the run's files into the output
// folder.
void run_phases(DemoRun& run, PhaseTimer& timer, io::StagingFolder& staging) {
  timer.run("generate", [&] { return generate_phase(run); });
  timer.run("bake", [&] { return bake_phase(run); });
  timer.run("envmaps", [&] { return envmaps_phase(run); });
  timer.run("write", [&] { return write_phase(run); });
  timer.run("verify", [&] { return verify_phase(run); });
  timer.run("previews", [&] { return previews_phase(run); });
  if (run.settings.render_race) timer.run("render", [&] { return render_phase(run); });
  timer.run_last(
      "report", [&] { return maps_phase(run); },
      [&] {
        write_text(run.dir / "index.html", demo_report_html(run.result));
        write_text(run.dir / "demo.json", demo_report_json(run.result));
        value_or_throw(staging.publish());
        bake::remove_unreferenced_maps(run.published / "world.probes", run.baked.world);
      });
}

}  // namespace

void validate_demo_settings(const DemoSettings& s) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw UsageError(what);
  };
  need(std::isfinite(s.length_m) && s.length_m >= scene::kMinTrackLength && s.length_m <= scene::kMaxTrackLength,
       "--length: the track length must be between " + std::to_string(static_cast<int>(scene::kMinTrackLength)) +
           " and " + std::to_string(static_cast<int>(scene::kMaxTrackLength)) + " metres");
  need(s.envmap_size >= 1 && s.envmap_size <= bake::kMaxEnvMapFaceSize && (s.envmap_size & (s.envmap_size - 1)) == 0,
       "--envmap-size: a power of two from 1 to " + std::to_string(bake::kMaxEnvMapFaceSize));
  need(s.envmap_samples >= 1 && s.envmap_samples <= 65536, "--envmap-samples: 1..65536");
  need(s.verify_points >= 1 && s.verify_points <= bake::kMaxVerifyPoints, "--verify-points: out of range");
  need(s.verify_normals >= 1 && s.verify_normals <= bake::kMaxVerifyNormals, "--verify-normals: out of range");
  need(s.verify_samples >= 1 && s.verify_samples <= 1 << 20, "--verify-samples: 1..1048576");
  need(s.preview_width >= 64 && s.preview_width <= bake::kMaxPreviewSize, "--preview-width: 64..8192");
  need(s.preview_places >= 0 && s.preview_places <= 4, "--previews: 0..4");
  need(s.map_size >= 64 && s.map_size <= 8192, "map size: 64..8192 pixels");
  bake::BakeSettings b;
  b.capture.face_size = s.face_size;
  b.capture.samples_per_texel = s.samples_per_texel;
  b.path.max_bounces = s.bounces;
  if (const Status st = bake::validate_bake_settings(b); !st.ok()) {
    throw UsageError(st.error().element + ": " + st.error().message);
  }
}

DemoResult run_demo(const DemoSettings& settings, const std::function<void(const std::string&)>& progress) {
  validate_demo_settings(settings);
  // --threads bounds every phase (the maps, verify and previews run on oneTBB's default arena).
  std::optional<tbb::global_control> threads;
  if (settings.threads > 0) threads.emplace(tbb::global_control::max_allowed_parallelism, settings.threads);
  DemoResult result;
  result.settings = settings;
  result.machine = machine_description();
  result.date = utc_now();
  const fs::path out = make_output_folder(settings.out_dir);
  const bake::OutputLock lock = value_or_throw(bake::OutputLock::acquire_folder(out));
  // Every file goes into a staging folder first and into out at the end (staging_folder.h): an
  // interrupted or failed demo leaves out as the last complete run left it.
  io::StagingFolder staging = value_or_throw(io::StagingFolder::create(out));
  DemoRun run(settings, staging.path(), result);
  run.published = out;
  const CancelSignalGuard cancel_signals(run.control.cancel);
  PhaseTimer timer(result, progress, run.control.cancel);
  try {
    run_phases(run, timer, staging);
  } catch (const ToolError& e) {
    if (e.kind() != ErrorKind::cancelled) throw;
    throw ToolError(out.string(), "the demo was cancelled; nothing was written (the folder holds the last complete run)",
                    ErrorKind::cancelled);
  }
  return result;
}

}  // namespace probekit::cli
