// probekit bake: a glTF scene and its probe volumes to a baked .probes world (and a bake log,
// optional cubemap atlases). Thin glue over probekit::scene (import), probekit::bake (the
// baker, and publish.h, which puts the outputs in place together), probekit::runtime (the
// .probes writer); this file adds only the command line, the progress display and Ctrl-C
// handling.
#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "auto_volumes_cli.h"
#include "cancel_signals.h"
#include "cli_args.h"
#include "command_registry.h"
#include "probekit/bake/atlas.h"
#include "probekit/bake/bake.h"
#include "probekit/bake/bake_log.h"
#include "probekit/bake/env_map.h"
#include "probekit/bake/light_rig.h"
#include "probekit/bake/publish.h"
#include "probekit/bake/shard.h"
#include "probekit/bake/sky.h"
#include "probekit/io/environment_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/scene/volume_description.h"
#include "sky_option.h"

namespace probekit::cli {
namespace {

namespace fs = std::filesystem;

struct BakeOptions {
  std::string scene;
  std::string volumes;
  bool no_scene_volumes = false;
  bool lenient = false;
  std::string output;
  std::string log;
  bool no_log = false;
  std::string atlas_dir;
  std::string encoding = "float32";
  SkyOptions sky;
  std::string global = "sky";
  int face_size = bake::CaptureSettings{}.face_size;
  int samples = bake::CaptureSettings{}.samples_per_texel;
  unsigned bounces = bake::PathSettings{}.max_bounces;
  unsigned roulette = bake::PathSettings{}.russian_roulette_bounces;
  bool no_emitter_sampling = false;
  bool indirect_only = false;
  std::uint64_t seed = 0;
  float backface_threshold = bake::kDefaultBackFaceThreshold;
  float reach = 0.0f;
  float max_relocation = bake::kDefaultMaxRelocation;
  bool no_relocate = false;
  bool no_fill = false;
  bool no_visibility = false;
  unsigned threads = 0;
  std::string memory_limit = "8G";
  std::string progress = "auto";
  std::string global_envmap = "sky";
  int envmap_size = bake::kDefaultEnvMapFaceSize;
  int envmap_samples = bake::EnvMapSettings{}.samples_per_texel;
  bool no_envmaps = false;
  std::string shard;  // "I/N": bake one part of a distributed bake (shard.h)
  std::string part;   // where the part goes (default: beside the world, <stem>.shard-I-of-N.part)
  bool verbose = false;
};

// --- Parsing helpers.

std::uint64_t parse_size(const std::string& text) {
  if (text.empty()) throw UsageError("--memory-limit: empty size");
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    throw UsageError("--memory-limit: '" + text + "' is not a size (e.g. 8G, 512M, 0 for none)");
  }
  std::string unit = text.substr(used);
  std::transform(unit.begin(), unit.end(), unit.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  if (!unit.empty() && unit.back() == 'B') unit.pop_back();
  if (!unit.empty() && unit.back() == 'I') unit.pop_back();  // GiB, MiB: binary units either way
  double scale = 1.0;
  if (unit == "K")
    scale = 1024.0;
  else if (unit == "M")
    scale = 1024.0 * 1024.0;
  else if (unit == "G")
    scale = 1024.0 * 1024.0 * 1024.0;
  else if (unit == "T")
    scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
  else if (!unit.empty())
    throw UsageError("--memory-limit: unknown unit in '" + text + "' (use K, M, G or T)");
  if (!std::isfinite(value) || value < 0.0 || value * scale > 1.8e19) {
    throw UsageError("--memory-limit: '" + text + "' is out of range");
  }
  // Only 0 means "no limit": a value under one byte (0.4, 1e-30) would round to it.
  if (value != 0.0 && value * scale < 1.0) {
    throw UsageError("--memory-limit: '" + text + "' is less than one byte (0 means no limit)");
  }
  return static_cast<std::uint64_t>(value * scale);
}

ShEncoding parse_encoding(const std::string& name) {
  if (const auto e = sh_encoding_from_string(name)) return *e;
  throw UsageError("--encoding: '" + name + "' (use float32, half or compact32)");
}

std::string megabytes(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return text;
}

std::string kibibytes(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f KiB", static_cast<double>(bytes) / 1024.0);
  return text;
}

std::string duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "--:--";
  const auto s = static_cast<long long>(std::llround(seconds));
  char text[32];
  if (s >= 3600) {
    std::snprintf(text, sizeof text, "%lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  } else {
    std::snprintf(text, sizeof text, "%lld:%02lld", s / 60, s % 60);
  }
  return text;
}

// A file-name-safe version of a volume name.
std::string safe_name(const std::string& name) {
  std::string out;
  for (const char c : name) {
    out += (std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '-' || c == '_') ? c : '_';
  }
  return out.substr(0, 64);
}

// --- Progress: a bar on a terminal (probes done, rate, time left, ray rate), otherwise a plain
// line every ten seconds, both on stderr; stdout keeps the summary.
class ProgressReporter {
 public:
  ProgressReporter(const bake::BakeControl& control, bool bar, bool enabled)
      : control_(control), bar_(bar), enabled_(enabled), start_(std::chrono::steady_clock::now()) {
    if (enabled_) thread_ = std::thread([this] { loop(); });
  }
  ~ProgressReporter() { stop(); }
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  void stop() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
    if (bar_) std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
  }

 private:
  void loop() {
    const auto period = bar_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(10000);
    std::unique_lock<std::mutex> lock(mutex_);
    while (!wake_.wait_for(lock, period, [this] { return done_; })) print();
  }

  void print() const {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const std::uint64_t total = control_.probes_total.load();
    const std::uint64_t done = control_.probes_done.load();
    const std::uint64_t rtotal = control_.repairs_total.load();
    const std::uint64_t rdone = control_.repairs_done.load();
    const double rays = static_cast<double>(control_.rays.load());
    const double rate = t > 0.0 ? static_cast<double>(done) / t : 0.0;
    const double left = rate > 0.0 ? static_cast<double>(total - std::min(done, total)) / rate : -1.0;
    char line[256];
    if (done >= total && total > 0 && rtotal > 0) {
      std::snprintf(line, sizeof line, "repairing invalid probes %llu/%llu  %.1f Mrays/s  %s elapsed",
                    static_cast<unsigned long long>(rdone), static_cast<unsigned long long>(rtotal),
                    t > 0.0 ? rays / t * 1e-6 : 0.0, duration(t).c_str());
    } else {
      constexpr int kWidth = 30;
      const double frac = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 0.0;
      const int filled = static_cast<int>(frac * kWidth);
      std::string bar = bar_ ? "[" + std::string(static_cast<std::size_t>(filled), '#') +
                                   std::string(static_cast<std::size_t>(kWidth - filled), '.') + "] "
                             : "";
      std::snprintf(line, sizeof line, "%sprobes %llu/%llu (%.0f%%)  %.1f probes/s  %.1f Mrays/s  %s left", bar.c_str(),
                    static_cast<unsigned long long>(done), static_cast<unsigned long long>(total), frac * 100.0, rate,
                    t > 0.0 ? rays / t * 1e-6 : 0.0, duration(left).c_str());
    }
    if (bar_) {
      std::fprintf(stderr, "\r\033[K%s", line);
    } else {
      std::fprintf(stderr, "probekit bake: %s\n", line);
    }
    std::fflush(stderr);
  }

  const bake::BakeControl& control_;
  bool bar_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
};

bake::GlobalProbeSettings parse_global(const std::string& text) {
  bake::GlobalProbeSettings g;
  if (text == "sky") return g;
  if (text.rfind("rig:", 0) == 0) {
    g.source = bake::GlobalProbeSource::light_rig;
    g.rig = value_or_throw(bake::read_light_rig(text.substr(4)));
    return g;
  }
  if (text.rfind("point:", 0) == 0) {
    g.source = bake::GlobalProbeSource::point;
    g.point = parse_point(text.substr(6), "--global point");
    return g;
  }
  throw UsageError("--global: '" + text + "' (use sky, rig:FILE.json or point:X,Y,Z)");
}

void parse_global_envmap(const std::string& text, bake::EnvMapBakeSettings& env) {
  if (text == "none") {
    env.global = bake::GlobalEnvMapSource::none;
  } else if (text == "sky") {
    env.global = bake::GlobalEnvMapSource::sky;
  } else if (text.rfind("point:", 0) == 0) {
    env.global = bake::GlobalEnvMapSource::point;
    env.global_point = parse_point(text.substr(6), "--global-envmap point");
  } else {
    throw UsageError("--global-envmap: '" + text + "' (use none, sky or point:X,Y,Z)");
  }
}

// Whether a step was cancelled (Ctrl-C), by the flag or by its error's kind; then says so, naming
// the output left untouched.
template <class T>
bool cancelled(const bake::BakeControl& control, const Result<T>& r, const std::string& untouched) {
  if (!control.cancel.load() && (r.ok() || r.error().kind != ErrorKind::cancelled)) return false;
  report_cancelled("bake", untouched);
  return true;
}

bool progress_bar(const BakeOptions& o) {
  return o.progress == "bar" || (o.progress == "auto" && isatty(fileno(stderr)) != 0);
}

// Runs a long step with the progress display on stderr (when `show`).
template <class F>
auto with_progress(const BakeOptions& o, const bake::BakeControl& control, bool show, F&& step) {
  ProgressReporter progress(control, progress_bar(o), show);
  auto result = step();
  progress.stop();
  return result;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

fs::path folder_of(const fs::path& file) { return file.has_parent_path() ? file.parent_path() : fs::path("."); }

// Where the outputs go, checked before the (long) bake.
struct OutputPaths {
  fs::path world;
  fs::path folder;  // the world's
  fs::path log;     // empty: --no-log (a shard's log is named after its part, below)
  std::optional<bake::ShardSpec> shard;
  fs::path part;  // with --shard
};

void require_folder(const fs::path& file) {
  const fs::path folder = folder_of(file);
  if (!fs::is_directory(folder)) throw ToolError(file.string(), "the folder " + folder.string() + " does not exist");
}

void resolve_shard_paths(const BakeOptions& o, OutputPaths& p) {
  auto spec = bake::parse_shard_spec(o.shard);
  if (!spec.ok()) throw UsageError("--shard: " + spec.error().message);
  p.shard = *spec;
  p.part = !o.part.empty() ? fs::path(o.part)
                           : p.folder / (p.world.stem().string() + ".shard-" + std::to_string(p.shard->index) + "-of-" +
                                         std::to_string(p.shard->count) + ".part");
  require_folder(p.part);
  if (!o.atlas_dir.empty()) throw UsageError("--atlas cannot be combined with --shard");
  if (!o.no_log) p.log = o.log.empty() ? fs::path(p.part).replace_extension(".bake.json") : fs::path(o.log);
}

OutputPaths output_paths(const BakeOptions& o) {
  OutputPaths p;
  p.world = o.output;
  p.folder = folder_of(p.world);
  if (!fs::is_directory(p.folder)) throw ToolError(o.output, "the folder " + p.folder.string() + " does not exist");
  if (fs::is_directory(p.world)) throw ToolError(o.output, "is a folder, not a world file");
  if (!o.shard.empty()) {
    resolve_shard_paths(o, p);
  } else if (!o.part.empty()) {
    throw UsageError("--part needs --shard I/N");
  }
  if (!o.no_log && !p.shard) {
    p.log = o.log.empty() ? fs::path(p.world).replace_extension(".bake.json") : fs::path(o.log);
    require_folder(p.log);
  }
  if (!o.atlas_dir.empty() && !fs::is_directory(o.atlas_dir)) {
    throw ToolError(o.atlas_dir, "the atlas folder does not exist");
  }
  const std::string rig = o.global.rfind("rig:", 0) == 0 ? o.global.substr(4) : std::string();
  check_outputs({{"-o", p.world.string()}, {"--log", p.log.string()}, {"--part", p.part.string()}},
                {{"the scene", o.scene},
                 {"--volumes", o.volumes == "auto" ? "" : o.volumes},
                 {"--sky", sky_file(o.sky)},
                 {"--global rig", rig}});
  return p;
}

bake::BakeSettings bake_settings(const BakeOptions& o) {
  bake::BakeSettings settings;
  settings.capture.face_size = o.face_size;
  settings.capture.samples_per_texel = o.samples;
  settings.capture.include_direct = !o.indirect_only;
  settings.path.max_bounces = o.bounces;
  settings.path.russian_roulette_bounces = o.roulette;
  settings.path.sample_emitters = !o.no_emitter_sampling;
  settings.validity.back_face_threshold = o.backface_threshold;
  settings.validity.reach = o.reach;
  settings.validity.max_relocation = o.max_relocation;
  settings.validity.relocate = !o.no_relocate;
  settings.validity.fill = !o.no_fill;
  settings.visibility = !o.no_visibility;
  settings.seed = o.seed;
  settings.threads = o.threads;
  settings.memory_limit_bytes = parse_size(o.memory_limit);
  settings.keep_cubemaps = !o.atlas_dir.empty();
  return settings;
}

void throw_if_invalid(const Status& status) {
  if (!status.ok()) throw UsageError(status.error().element + ": " + status.error().message);
}

bake::EnvMapBakeSettings env_map_settings(const BakeOptions& o, const bake::BakeSettings& settings) {
  bake::EnvMapBakeSettings env;
  env.map.face_size = o.envmap_size;
  env.map.samples_per_texel = o.envmap_samples;
  env.seed = settings.seed;
  env.threads = settings.threads;
  parse_global_envmap(o.global_envmap, env);
  throw_if_invalid(bake::validate_env_map_settings(env.map));
  return env;
}

// The decoded textures count against --memory-limit as they are imported (the bake's estimate
// then counts them with the rest).
scene::Scene load_scene(const BakeOptions& o, std::uint64_t memory_limit_bytes) {
  scene::ImportOptions import_options;
  import_options.strict = !o.lenient;
  import_options.max_texture_bytes = memory_limit_bytes;
  return value_or_throw(scene::import_gltf(o.scene, import_options));
}

// "3,537": counts people read.
std::string grouped(std::uint64_t n) {
  std::string digits = std::to_string(n);
  for (int i = static_cast<int>(digits.size()) - 3; i > 0; i -= 3) digits.insert(static_cast<std::size_t>(i), ",");
  return digits;
}

// One line on stderr that the import warned; with --verbose every warning, naming the mesh it
// became where there is one (the kinds go into the summary, every warning into the log).
void warn_about_import(const BakeOptions& o, const scene::Scene& scene) {
  const scene::ImportReport& report = scene.report;
  if (report.warning_count() == 0) return;
  std::fprintf(stderr, "probekit: warning: %s: %zu import warnings (%s; all in the bake log)\n", o.scene.c_str(),
               report.warning_count(), o.verbose ? "each below" : "by kind in the summary; each with --verbose");
  if (!o.verbose) return;
  for (const scene::ImportWarning& w : report.warnings) {
    const std::string mesh = bake::mesh_of_warning(scene, w);
    std::fprintf(stderr, "  %s%s: %s\n", w.element.c_str(), mesh.empty() ? "" : (" (mesh '" + mesh + "')").c_str(),
                 w.message.c_str());
  }
  if (report.dropped_warnings > 0) std::fprintf(stderr, "  and %zu more not kept\n", report.dropped_warnings);
}

// The import warnings by kind: how many of each, and the sum of what they count.
void print_import_kinds(const scene::ImportReport& report) {
  if (report.warning_count() == 0) return;
  std::printf("import warnings: %zu\n", report.warning_count());
  for (const bake::ImportWarningKind& k : bake::import_warning_kinds(report)) {
    const bool counted = k.kind.find('#') != std::string::npos;
    std::printf("  %zu x %s%s\n", k.warnings, k.kind.c_str(),
                counted && k.warnings > 1 ? (" (# = " + grouped(k.total) + " in all)").c_str() : "");
  }
  if (report.dropped_warnings > 0) std::printf("  %zu more not kept\n", report.dropped_warnings);
}

bool has_emissive_surface(const scene::Scene& scene) {
  for (const scene::Mesh& m : scene.meshes) {
    if (m.material < scene.materials.size() && scene.materials[m.material].emissive()) return true;
  }
  return false;
}

bool has_light(const scene::Scene& scene) {
  for (const scene::Light& l : scene.lights) {
    if (l.intensity > 0.0f && (l.color.x > 0.0f || l.color.y > 0.0f || l.color.z > 0.0f)) return true;
  }
  return false;
}

// A scene that nothing lights would bake a black world: refused, naming the ways to light it.
// An artist light rig (--global rig:) lights the global probe, so it counts as light.
void refuse_a_scene_without_light(const BakeOptions& o, const scene::Scene& scene, const bake::Sky& sky) {
  if (sky.kind() != bake::SkyKind::none || has_light(scene) || has_emissive_surface(scene)) return;
  if (o.global.rfind("rig:", 0) == 0) return;
  throw ToolError(o.scene, std::string("nothing lights the scene: it has no lights and no emissive surfaces, and ") +
                               (o.sky.sky == "auto" ? "--sky auto (the default) found no sky in it" : "--sky is none") +
                               "; give a sky: --sky analytic (a daylight sky and sun), or --sky FILE.exr|FILE.hdr "
                               "(an environment image)");
}

// The scene's volumes (unless --no-scene-volumes), then those of --volumes, and the sky.
bake::BakeInputs bake_inputs(const BakeOptions& o, const scene::Scene& scene) {
  bake::BakeInputs inputs;
  inputs.scene = &scene;
  if (!o.no_scene_volumes) inputs.volumes = scene.volumes;
  if (o.volumes == "auto") {
    std::vector<scene::VolumeDescription> placed = run_auto_placement(scene, {}).volumes;
    inputs.volumes.insert(inputs.volumes.end(), placed.begin(), placed.end());
  } else if (!o.volumes.empty()) {
    std::vector<scene::VolumeDescription> extra = value_or_throw(scene::read_volumes_json(o.volumes));
    inputs.volumes.insert(inputs.volumes.end(), extra.begin(), extra.end());
  }
  inputs.sky = load_sky(o.sky, scene, parse_size(o.memory_limit));
  refuse_a_scene_without_light(o, scene, inputs.sky);
  return inputs;
}

bool wants_maps(const BakeOptions& o, const bake::BakeInputs& inputs, const bake::EnvMapBakeSettings& env) {
  bool any_volume_map = false;
  for (const auto& v : inputs.volumes) any_volume_map = any_volume_map || v.environment_map;
  return !o.no_envmaps && (any_volume_map || env.global != bake::GlobalEnvMapSource::none);
}

bake::BakeLogContext log_context(const BakeOptions& o, const fs::path& world, ShEncoding encoding) {
  bake::BakeLogContext context;
  context.scene = o.scene;
  if (!o.volumes.empty()) context.volumes_file = o.volumes;
  context.world = world.string();
  context.encoding = to_string(encoding);
  return context;
}

// Everything a bake needs, prepared and checked before it starts.
struct BakeJob {
  OutputPaths paths;
  bake::BakeSettings settings;
  ShEncoding encoding = ShEncoding::float32;
  bake::EnvMapBakeSettings env;
  bool make_maps = false;
  std::optional<bake::OutputLock> lock;  // the world's (a shard: its part's), held to the end
  bake::BakeLighting lighting;           // the sky options, for the log
  const scene::Scene* scene = nullptr;   // the imported scene, whose warnings the log lists
  const bake::EnvMapBakeSettings* maps() const { return make_maps ? &env : nullptr; }
};

void print_rates(const bake::BakeReport& report) {
  std::printf("baked %llu probes in %.2f s (%.1f probes/s, %.2f Mrays/s, %u threads); %llu rays\n",
              static_cast<unsigned long long>(report.probes), report.total_seconds, report.probes_per_second(),
              report.rays_per_second() * 1e-6, report.threads, static_cast<unsigned long long>(report.rays.total()));
}

// --- One shard of a distributed bake (--shard I/N): its volumes, its environment maps (beside
// the final world, under the single bake's names), and its part file plus its own log; `probekit
// merge` joins the parts (docs/distributed.md).

std::size_t print_shard_plan(const bake::ShardSpec& spec, const bake::BakeInputs& inputs, const BakeJob& job) {
  const bake::ShardAssignment assignment =
      bake::assign_shards(inputs.volumes, spec.count, bake::shard_cost_model(job.settings, job.maps()));
  const std::vector<std::uint32_t>& mine = assignment.volumes[spec.index];
  std::uint64_t probes = 0;
  for (const std::uint32_t v : mine) probes += inputs.volumes[v].density.count();
  std::printf(
      "shard %u of %u: %zu of %zu volumes, %llu probes%s\n", spec.index, spec.count, mine.size(), inputs.volumes.size(),
      static_cast<unsigned long long>(probes),
      assignment.global_map_shard == static_cast<std::int64_t>(spec.index) ? ", the global environment map" : "");
  std::fflush(stdout);
  return mine.size();
}

// The part, its log and its maps, published together.
void publish_shard(const BakeOptions& o, const BakeJob& job, bake::Publication& publication,
                   bake::ShardBakeResult& result) {
  publication.stage_maps(result.maps, job.paths.folder);
  bake::BakeLogContext context = log_context(o, job.paths.world, job.encoding);
  context.lighting = &job.lighting;
  context.imported = job.scene;
  context.volume_indices.assign(result.part.volumes.begin(), result.part.volumes.end());
  if (job.make_maps) {
    context.environment_maps = &result.maps;
    context.environment_map_settings = job.env;
  }
  result.part.log_json = bake::bake_log_json(result.report, job.settings, context);
  value_or_throw(publication.stage(job.paths.part,
                                   [&](const fs::path& p) { return bake::write_shard_part_file(p, result.part); }));
  // The shard's own log is the text its part carries.
  if (!job.paths.log.empty()) value_or_throw(publication.stage_text(job.paths.log, result.part.log_json));
  value_or_throw(publication.commit());
}

void print_shard_summary(const BakeJob& job, const bake::ShardBakeResult& result, bool baked_volumes,
                         std::chrono::steady_clock::time_point start) {
  if (baked_volumes) print_rates(result.report);
  for (const bake::EnvMapRecord& m : result.maps.maps) {
    std::printf("  %s: %s, %llu rays, %.2f s\n", m.file.string().c_str(),
                m.volume < 0 ? "global" : ("volume " + std::to_string(m.volume)).c_str(),
                static_cast<unsigned long long>(m.rays.total()), m.seconds);
  }
  std::printf("wrote part %s (%s)", job.paths.part.string().c_str(), megabytes(fs::file_size(job.paths.part)).c_str());
  if (!job.paths.log.empty()) std::printf(", log %s", job.paths.log.string().c_str());
  std::printf(" in %.2f s in all; join the parts with probekit merge\n", seconds_since(start));
}

int run_shard(const BakeOptions& o, const BakeJob& job, const bake::BakeInputs& inputs, bake::BakeControl& control,
              std::chrono::steady_clock::time_point start) {
  const bake::ShardSpec& spec = *job.paths.shard;
  const std::size_t volumes = print_shard_plan(spec, inputs, job);
  bake::Publication publication(job.paths.world.stem().string());
  bake::ShardBakeOptions options;
  options.shard = spec;
  options.env = job.maps();
  options.encoding = job.encoding;
  options.world_file = job.paths.world;
  options.map_folder = value_or_throw(publication.staging_folder(job.paths.folder));
  auto baked = with_progress(o, control, o.progress != "none" && volumes > 0,
                             [&] { return bake::bake_shard(inputs, job.settings, options, &control); });
  if (cancelled(control, baked, job.paths.part.string())) return kExitCancelled;
  if (!baked.ok()) {
    Error e = baked.error();
    if (e.file.rfind(options.map_folder.string(), 0) == 0)
      e.file = (job.paths.folder / fs::path(e.file).filename()).string();
    throw ToolError(e);
  }
  publish_shard(o, job, publication, *baked);
  print_shard_summary(job, *baked, volumes > 0, start);
  return 0;
}

// --- The single bake.

void print_bake_plan(const BakeOptions& o, const scene::Scene& scene, const bake::BakeInputs& inputs,
                     const bake::BakeSettings& settings) {
  const bake::MemoryEstimate estimate = bake::estimate_bake_memory(inputs, settings);
  std::uint64_t probe_count = 0;
  for (const auto& v : inputs.volumes) probe_count += v.density.count();
  std::printf("baking %s: %zu triangles, %zu lights, %zu volumes, %llu probes; sky %s\n", o.scene.c_str(),
              scene.triangle_count(), scene.lights.size(), inputs.volumes.size(),
              static_cast<unsigned long long>(probe_count), inputs.sky.description().c_str());
  if (inputs.volumes.empty()) {
    std::printf(
        "no probe volumes: the world holds the global probe only (author volumes in the scene's node extras or "
        "pass --volumes FILE.json)\n");
  }
  std::printf("memory estimate %s (limit %s)\n", megabytes(estimate.total()).c_str(),
              settings.memory_limit_bytes == 0 ? "none" : megabytes(settings.memory_limit_bytes).c_str());
  std::fflush(stdout);
}

// Environment maps, into the publication before the world: Ctrl-C (checked before each map)
// leaves everything as it was.
std::optional<bake::EnvMapBakeReport> capture_maps(const BakeOptions& o, const BakeJob& job,
                                                   const bake::BakeInputs& inputs, bake::BakeResult& result,
                                                   bake::Publication& publication, bake::BakeControl& control) {
  if (o.progress != "none") {
    std::fprintf(stderr, "probekit bake: capturing environment maps (%d x %d faces, %d paths a texel)\n",
                 job.env.map.face_size, job.env.map.face_size, job.env.map.samples_per_texel);
  }
  auto captured = publication.capture_environment_maps(result.traced_scene->paths(), inputs.volumes, result.world,
                                                       job.paths.world, job.env, &control.cancel);
  if (cancelled(control, captured, o.output)) return std::nullopt;
  return value_or_throw(std::move(captured));
}

// Atlases, the world, then the log, staged after the maps and published together.
bake::BakeLogContext publish_bake(const BakeOptions& o, const BakeJob& job, const bake::BakeResult& result,
                                  const std::optional<bake::EnvMapBakeReport>& maps, bake::Publication& publication) {
  const auto write_start = std::chrono::steady_clock::now();
  bake::BakeLogContext context = log_context(o, job.paths.world, job.encoding);
  context.lighting = &job.lighting;
  context.imported = job.scene;
  for (std::size_t v = 0; v < result.cubemaps.size() && !o.atlas_dir.empty(); ++v) {
    const std::string name = result.world.volumes[v].name;
    const fs::path path = fs::path(o.atlas_dir) / (job.paths.world.stem().string() + "." + std::to_string(v) +
                                                   (name.empty() ? "" : "-" + safe_name(name)) + ".atlas.exr");
    value_or_throw(
        publication.stage(path, [&](const fs::path& p) { return bake::write_cubemap_atlas(p, result.cubemaps[v]); }));
    context.atlases.push_back(path.string());
  }
  ProbesWriteOptions write_options;
  write_options.encoding = job.encoding;
  value_or_throw(publication.stage(
      job.paths.world, [&](const fs::path& p) { return write_probes_file(p, result.world, write_options); }));
  context.write_seconds = seconds_since(write_start);
  if (maps) {
    context.environment_maps = &*maps;
    context.environment_map_settings = job.env;
  }
  if (!job.paths.log.empty()) {
    value_or_throw(publication.stage_text(job.paths.log, bake::bake_log_json(result.report, job.settings, context)));
  }
  value_or_throw(publication.commit());
  bake::remove_unreferenced_maps(job.paths.world, result.world);
  return context;
}

void print_volumes(const bake::BakeReport& report) {
  std::uint64_t found = 0, relocated = 0, filled = 0;
  for (const bake::VolumeReport& v : report.volumes) {
    found += v.invalid_found();
    relocated += v.relocated;
    filled += v.filled + v.unfilled;
  }
  std::printf("invalid probes: %llu found, %llu relocated, %llu filled from neighbours\n",
              static_cast<unsigned long long>(found), static_cast<unsigned long long>(relocated),
              static_cast<unsigned long long>(filled));
  for (std::size_t v = 0; v < report.volumes.size(); ++v) {
    const bake::VolumeReport& r = report.volumes[v];
    std::printf(
        "  volume %zu%s%s%s: %ux%ux%u, %llu invalid (%llu inside geometry, %llu inside solids, %llu enclosed, %llu "
        "outside the world), %llu relocated, %llu filled\n",
        v, r.name.empty() ? "" : " '", r.name.c_str(), r.name.empty() ? "" : "'", r.density.x, r.density.y, r.density.z,
        static_cast<unsigned long long>(r.invalid_found()), static_cast<unsigned long long>(r.inside_geometry),
        static_cast<unsigned long long>(r.inside_solid), static_cast<unsigned long long>(r.enclosed),
        static_cast<unsigned long long>(r.outside_world), static_cast<unsigned long long>(r.relocated),
        static_cast<unsigned long long>(r.filled + r.unfilled));
  }
  if (report.saturated_values > 0) {
    std::fprintf(stderr, "probekit: warning: %llu cubemap values exceeded the 16F range and were clamped to 65504\n",
                 static_cast<unsigned long long>(report.saturated_values));
  }
}

void print_maps(const BakeJob& job, const bake::BakeReport& report, const bake::EnvMapBakeReport& maps) {
  std::printf("environment maps: %zu in %.2f s, %llu rays (%d x %d faces, %d paths a texel)\n", maps.maps.size(),
              maps.seconds, static_cast<unsigned long long>(maps.rays.total()), job.env.map.face_size,
              job.env.map.face_size, job.env.map.samples_per_texel);
  for (const bake::EnvMapRecord& m : maps.maps) {
    std::string what = "global (sky)";
    if (m.volume >= 0) {
      const std::string& name = report.volumes[static_cast<std::size_t>(m.volume)].name;
      what = "volume " + std::to_string(m.volume) + (name.empty() ? "" : " '" + name + "'");
    } else if (job.env.global == bake::GlobalEnvMapSource::point) {
      what = "global";
    }
    std::printf("  %s: %s at (%g, %g, %g), %llu rays, %.2f s, %s\n", m.file.string().c_str(), what.c_str(),
                static_cast<double>(m.capture_position.x), static_cast<double>(m.capture_position.y),
                static_cast<double>(m.capture_position.z), static_cast<unsigned long long>(m.rays.total()), m.seconds,
                kibibytes(m.write.bytes).c_str());
  }
}

void print_bake_summary(const BakeOptions& o, const BakeJob& job, const bake::BakeReport& report,
                        const std::optional<bake::EnvMapBakeReport>& maps, const bake::BakeLogContext& context,
                        std::chrono::steady_clock::time_point start) {
  print_rates(report);
  if (job.scene != nullptr) print_import_kinds(job.scene->report);
  print_volumes(report);
  if (maps) print_maps(job, report, *maps);
  std::printf("wrote %s (%s, %s)", o.output.c_str(), context.encoding.c_str(),
              megabytes(fs::file_size(job.paths.world)).c_str());
  if (!job.paths.log.empty()) std::printf(", log %s", job.paths.log.string().c_str());
  for (const auto& a : context.atlases) std::printf(", atlas %s", a.c_str());
  std::printf(" in %.2f s in all\n", seconds_since(start));
}

int run_single_bake(const BakeOptions& o, const BakeJob& job, const scene::Scene& scene, const bake::BakeInputs& inputs,
                    bake::BakeControl& control, std::chrono::steady_clock::time_point start) {
  print_bake_plan(o, scene, inputs, job.settings);
  auto baked =
      with_progress(o, control, o.progress != "none", [&] { return bake::bake(inputs, job.settings, &control); });
  if (cancelled(control, baked, o.output)) return kExitCancelled;
  bake::BakeResult result = value_or_throw(std::move(baked));
  bake::Publication publication(job.paths.world.stem().string());
  std::optional<bake::EnvMapBakeReport> maps;
  if (job.make_maps) {
    maps = capture_maps(o, job, inputs, result, publication, control);
    if (!maps) return kExitCancelled;
  }
  result.traced_scene.reset();  // the ray-tracing structure is no longer needed
  const bake::BakeLogContext context = publish_bake(o, job, result, maps, publication);
  print_bake_summary(o, job, result.report, maps, context, start);
  return 0;
}

// Everything that can be checked before the (long) bake is checked first.
BakeJob prepare_bake(const BakeOptions& o) {
  BakeJob job;
  job.settings = bake_settings(o);
  job.encoding = parse_encoding(o.encoding);
  throw_if_invalid(bake::validate_bake_settings(job.settings));
  job.paths = output_paths(o);
  job.lock = value_or_throw(bake::OutputLock::acquire(job.paths.shard ? job.paths.part : job.paths.world));
  job.settings.global = parse_global(o.global);
  job.env = env_map_settings(o, job.settings);
  return job;
}

int run_bake(const BakeOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  BakeJob job = prepare_bake(o);
  const scene::Scene scene = load_scene(o, job.settings.memory_limit_bytes);
  warn_about_import(o, scene);
  const bake::BakeInputs inputs = bake_inputs(o, scene);
  job.lighting = sky_lighting(o.sky);
  job.scene = &scene;
  job.make_maps = wants_maps(o, inputs, job.env);
  job.settings.keep_traced_scene = job.make_maps;  // the maps reuse the bake's ray-tracing structure
  if (job.make_maps) {
    // Names of this bake's own, so that the world at -o always finds its maps (publish.h).
    job.env.name_tag = bake::environment_map_tag(
        bake::fingerprint_bake(inputs, job.settings, &job.env, job.encoding, job.paths.world.filename().string()));
  }

  // Ctrl-C from here on cancels the bake instead of killing the process (the plan is printed
  // once the handler is in place). Once the bake is done, the short final writes finish
  // whatever happens: the outputs are published together (publish.h).
  bake::BakeControl control;
  const CancelSignalGuard cancel_signals(control.cancel);
  if (job.paths.shard) return run_shard(o, job, inputs, control, start);
  return run_single_bake(o, job, scene, inputs, control, start);
}

// --- The command line, one group of options at a time.

void add_input_options(CLI::App& cmd, BakeOptions& o) {
  cmd.add_option("scene", o.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
  cmd.add_option("-o,--output", o.output, "world file to write (.probes)")->required();
  cmd.add_option("--volumes", o.volumes,
                 "JSON sidecar of probe volumes, added after the scene's own, or 'auto': placed automatically "
                 "(probekit volumes auto with its defaults; a file named auto: ./auto) (default: none)");
  cmd.add_flag("--no-scene-volumes", o.no_scene_volumes, "ignore the volumes authored in the scene");
  cmd.add_flag("--lenient", o.lenient, "repair glTF specification violations with warnings instead of failing");
  cmd.add_flag("-v,--verbose", o.verbose,
               "print every import warning with what was repaired or dropped (default: counted by kind in the "
               "summary; the bake log lists them all)");

  add_sky_options(cmd, o.sky);
  cmd.add_option(
      "--global", o.global,
      "the global probe (lighting outside every volume): sky (default: the sky and the distant lights), "
      "rig:FILE.json (an artist light rig: directional, ambient, hemisphere), or point:X,Y,Z (captured there)");
}

void add_quality_options(CLI::App& cmd, BakeOptions& o) {
  cmd.add_option("--face-size", o.face_size,
                 "cubemap face size per probe capture, texels (default 16; see docs/baking.md for the accuracy study)")
      ->check(CLI::Range(1, bake::kMaxCaptureFaceSize));
  cmd.add_option("--samples", o.samples, "paths per cubemap texel (default 4; a square number is stratified)")
      ->check(CLI::Range(1, bake::kMaxSamplesPerTexel));
  cmd.add_option("--bounces", o.bounces, "diffuse bounces of light gathered, 0 = only what the probe sees (default 3)")
      ->check(CLI::Range(0u, bake::kMaxBounces));
  cmd.add_option("--roulette", o.roulette, "Russian roulette ends long paths after this many bounces (default 3)")
      ->check(CLI::Range(1u, bake::kMaxBounces + 1));
  cmd.add_flag("--no-emitter-sampling", o.no_emitter_sampling,
               "do not aim shadow rays at emissive triangles (slower to converge; for comparison)");
  cmd.add_flag("--indirect-only", o.indirect_only,
               "leave the direct light of the punctual lights and the sun out of the probes (the renderer draws it)");
  cmd.add_option("--seed", o.seed, "random seed: the same seed gives the same bytes on any thread count (default 0)");
}

void add_validity_options(CLI::App& cmd, BakeOptions& o) {
  cmd.add_option("--backface-threshold", o.backface_threshold,
                 "a probe whose capture rays hit back faces more often than this is inside geometry (default 0.25)")
      ->check(finite_range(0.001f, 1.0f));
  cmd.add_option("--reach", o.reach,
                 "metres within which a probe must see a front face, else it is outside the world; 0: 4 cell "
                 "diagonals of its volume (default 0)")
      ->check(finite_range(0.0f, 1e6f));
  cmd.add_option("--max-relocation", o.max_relocation,
                 "how far an invalid probe may move to a valid spot, as a fraction of the cell (default 0.45)")
      ->check(finite_range(0.0f, 0.499f));
  cmd.add_flag("--no-relocate", o.no_relocate, "do not move invalid probes");
  cmd.add_flag("--no-fill", o.no_fill, "keep the captured light of invalid probes instead of filling from neighbours");
  cmd.add_flag("--no-visibility", o.no_visibility,
               "store no occluder planes: the lookup then interpolates through walls (32 bytes a probe less)");
}

void add_envmap_options(CLI::App& cmd, BakeOptions& o) {
  cmd.add_option("--global-envmap", o.global_envmap,
                 "the global reflection map (outside every volume that has its own): sky (default: the sky alone), "
                 "point:X,Y,Z (captured in the scene there), or none")
      ->type_name("SOURCE");
  cmd.add_option("--envmap-size", o.envmap_size,
                 "environment-map face size of the sharpest level, a power of two (default 128)")
      ->check(CLI::Range(1, bake::kMaxEnvMapFaceSize));
  cmd.add_option("--envmap-samples", o.envmap_samples,
                 "paths per environment-map texel (default 16; a square number is stratified)")
      ->check(CLI::Range(1, bake::kMaxSamplesPerTexel));
  cmd.add_flag("--no-envmaps", o.no_envmaps, "capture no environment maps (neither the volumes' nor the global one)");
}

void add_output_options(CLI::App& cmd, BakeOptions& o) {
  cmd.add_option(
         "--shard", o.shard,
         "I/N: bake only part I (0..N-1) of N, whole volumes balanced by cost, and write a part file for "
         "probekit merge (docs/distributed.md); maps of its volumes go beside the world (default: the whole bake)")
      ->type_name("I/N");
  cmd.add_option("--part", o.part,
                 "with --shard: the part file to write (default: beside -o, <stem>.shard-I-of-N.part; its log "
                 "<stem>.shard-I-of-N.bake.json)");
  cmd.add_option("--encoding", o.encoding,
                 "probe encoding in the world file: float32 (default, 108 bytes), half (54), compact32 (32)")
      ->check(CLI::IsMember({"float32", "half", "compact32"}));
  cmd.add_option("--atlas", o.atlas_dir,
                 "folder to write every volume's probe cubemaps to, one EXR atlas per volume (default: none)");
  cmd.add_option("--log", o.log, "bake log JSON to write (default: the output with the extension .bake.json)");
  cmd.add_flag("--no-log", o.no_log, "write no bake log");
}

void add_run_options(CLI::App& cmd, BakeOptions& o) {
  cmd.add_option("--threads", o.threads, "worker threads (default 0: all cores)")->check(CLI::Range(0u, 4096u));
  cmd.add_option(
      "--memory-limit", o.memory_limit,
      "refuse a bake whose memory estimate exceeds this: a size like 8G or 512M, 0 for no limit (default 8G)");
  cmd.add_option("--progress", o.progress,
                 "progress on stderr: auto (default: a bar on a terminal, else a line every 10 s), bar, lines, none")
      ->check(CLI::IsMember({"auto", "bar", "lines", "none"}));
}

void add_bake_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<BakeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bake",
      "Bake the probe volumes of a glTF scene into a probe world (.probes): path-traced L2 SH per probe, "
      "invalid probes found and repaired, a JSON bake log beside it");
  cmd->footer(
      "Volumes come from the scene (glTF node extras) and from --volumes (docs/authoring-volumes.md).\n"
      "Environment maps (reflection cubemaps, GGX-prefiltered mip-mapped OpenEXR) are written beside the world as\n"
      "<world>.env<k>.exr: one per volume whose description sets environment_map, then the global one.\n"
      "Ctrl-C stops the bake cleanly: nothing is written and existing files are left as they were.\n"
      "Light units, quality settings and the invalid-probe rules: docs/baking.md.");
  add_input_options(*cmd, *o);
  add_quality_options(*cmd, *o);
  add_validity_options(*cmd, *o);
  add_envmap_options(*cmd, *o);
  add_output_options(*cmd, *o);
  add_run_options(*cmd, *o);
  cmd->callback([o, &exit_code]() { exit_code = run_bake(*o); });
}

const CommandRegistration kBakeCommand(50, add_bake_command);

}  // namespace
}  // namespace probekit::cli
