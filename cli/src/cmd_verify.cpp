// probekit verify | preview: how well a baked world lights dynamic objects, measured against
// path-traced references (a table, JSON and a figure), and a picture of the scene and a row of
// spheres lit by the world beside the same spheres path traced. Thin glue over probekit/bake
// (verify.h, preview.h) and the scene importer.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "cancel_signals.h"
#include "cli_args.h"
#include "command_registry.h"
#include "probekit/bake/bake.h"
#include "probekit/bake/bake_log.h"
#include "probekit/bake/env_map.h"
#include "probekit/bake/preview.h"
#include "probekit/bake/publish.h"
#include "probekit/bake/rng.h"
#include "probekit/bake/sky.h"
#include "probekit/bake/traced_scene.h"
#include "probekit/bake/verify.h"
#include "probekit/io/environment_io.h"
#include "probekit/io/png.h"
#include "probekit/io/world_json.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/scene/gltf_import.h"
#include "probekit/scene/volume_description.h"
#include "sky_option.h"

namespace probekit::cli {
namespace {

namespace fs = std::filesystem;

// What the scene was baked with: the verification's references must see the same light. The
// options and defaults are those of probekit bake.
struct LightOptions {
  SkyOptions sky;
  unsigned bounces = bake::PathSettings{}.max_bounces;
  unsigned roulette = bake::PathSettings{}.russian_roulette_bounces;
  bool no_emitter_sampling = false;
  bool indirect_only = false;
  bool lenient = false;
  unsigned threads = 0;
  bool no_bake_log = false;
  CLI::App* cmd = nullptr;  // to tell the options the user gave from the defaults
};

void add_light_options(CLI::App* cmd, LightOptions& o, bool world = true) {
  add_sky_options(*cmd, o.sky);
  cmd->add_option("--bounces", o.bounces, "diffuse bounces of the reference, as the bake's (default 3)")
      ->check(CLI::Range(0u, bake::kMaxBounces));
  cmd->add_option("--roulette", o.roulette, "Russian roulette after this many bounces (default 3)")
      ->check(CLI::Range(1u, 1000u));
  cmd->add_flag("--no-emitter-sampling", o.no_emitter_sampling, "as probekit bake");
  cmd->add_flag(
      "--indirect-only", o.indirect_only,
      "the world was baked with --indirect-only: leave the punctual lights' direct light out of the references");
  cmd->add_flag("--lenient", o.lenient, "repair glTF specification violations with warnings instead of failing");
  cmd->add_option("--threads", o.threads, "worker threads (default 0: all cores)")->check(CLI::Range(0u, 4096u));
  o.cmd = cmd;
  if (!world) return;
  cmd->add_flag("--no-bake-log", o.no_bake_log,
                "do not read the sky and light settings from the bake log beside the world (<world>.bake.json); by "
                "default they are, and the options above override them with a warning");
}

// --- The bake's lighting, from the log beside the world.

bool given(const LightOptions& o, const char* option) { return o.cmd != nullptr && o.cmd->count(option) > 0; }

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::equivalent(a, b, ec)) return true;
  return fs::absolute(a, ec).lexically_normal() == fs::absolute(b, ec).lexically_normal();
}

// Whether two sky descriptions give the same light (only the parameters their kind uses).
bool same_sky(const SkyOptions& a, const SkyOptions& b) {
  const std::string fa = sky_file(a), fb = sky_file(b);
  if (fa.empty() != fb.empty()) return false;
  if (!fa.empty()) return same_file(fa, fb) && a.intensity == b.intensity && a.rotation_degrees == b.rotation_degrees;
  if (a.sky != b.sky) return false;
  if (a.sky == "none") return true;
  if (a.sky == "auto") return a.intensity == b.intensity;
  const bake::AnalyticSkyParams &p = a.analytic, &q = b.analytic;
  return a.intensity == b.intensity && p.sun_elevation_degrees == q.sun_elevation_degrees &&
         p.sun_azimuth_degrees == q.sun_azimuth_degrees && p.turbidity == q.turbidity &&
         p.sun_illuminance == q.sun_illuminance;
}

// The sky options a log's lighting record describes.
SkyOptions baked_sky(const bake::BakeLighting& l) {
  SkyOptions s;
  s.sky = l.sky == "file" ? l.sky_file : l.sky;
  s.intensity = l.sky_intensity;
  s.rotation_degrees = l.sky_rotation_degrees;
  s.analytic = l.analytic;
  return s;
}

// Each sky option the user left out takes the bake's value; a sky that then differs from the
// bake's is warned about, naming both.
bool sky_given(const LightOptions& o) {
  return given(o, "--sky") || given(o, "--sky-intensity") || given(o, "--sky-rotation") ||
         given(o, "--sun-elevation") || given(o, "--sun-azimuth") || given(o, "--turbidity") ||
         given(o, "--sun-illuminance");
}

void adopt_sky(LightOptions& o, const SkyOptions& baked, const std::string& log) {
  if (!sky_given(o)) {
    o.sky = baked;
    return;
  }
  SkyOptions& s = o.sky;
  if (!given(o, "--sky")) s.sky = baked.sky;
  if (!given(o, "--sky-intensity")) s.intensity = baked.intensity;
  if (!given(o, "--sky-rotation")) s.rotation_degrees = baked.rotation_degrees;
  if (!given(o, "--sun-elevation")) s.analytic.sun_elevation_degrees = baked.analytic.sun_elevation_degrees;
  if (!given(o, "--sun-azimuth")) s.analytic.sun_azimuth_degrees = baked.analytic.sun_azimuth_degrees;
  if (!given(o, "--turbidity")) s.analytic.turbidity = baked.analytic.turbidity;
  if (!given(o, "--sun-illuminance")) s.analytic.sun_illuminance = baked.analytic.sun_illuminance;
  if (same_sky(s, baked)) return;
  std::fprintf(stderr,
               "probekit: warning: the sky given, %s, differs from the sky the world was baked with, %s (%s): the "
               "references see other light than the probes\n",
               describe_sky(s).c_str(), describe_sky(baked).c_str(), log.c_str());
}

// One light-transport setting: the bake's unless given; given differently, a warning.
template <class T>
void adopt_setting(const LightOptions& o, const char* option, T& value, T baked, const std::string& log) {
  if (!given(o, option)) {
    value = baked;
  } else if (value != baked) {
    std::fprintf(stderr, "probekit: warning: %s differs from the bake's setting (%s): the references see other light\n",
                 option, log.c_str());
  }
}

// The sky and light settings of the bake log beside the world, for the options the user left
// out (a note says so when there is no log to read).
void adopt_bake_lighting(LightOptions& o, const std::string& world) {
  if (o.no_bake_log) return;
  const fs::path log_path = bake::bake_log_path(world);
  const std::string log = log_path.string();
  std::error_code ec;
  if (!fs::is_regular_file(log_path, ec)) {
    if (sky_given(o)) return;  // the user said which sky: nothing is missing
    std::fprintf(stderr,
                 "probekit: note: no bake log beside the world (%s): the sky the bake used was not found; using %s "
                 "(give the bake's --sky if it differs)\n",
                 log.c_str(), describe_sky(o.sky).c_str());
    return;
  }
  auto lighting = bake::read_bake_lighting(log_path);
  if (!lighting.ok()) {
    if (sky_given(o)) return;
    std::fprintf(stderr, "probekit: note: %s; the sky the bake used was not found; using %s\n",
                 lighting.error().to_string().c_str(), describe_sky(o.sky).c_str());
    return;
  }
  const bake::BakeLighting& l = *lighting;
  adopt_sky(o, baked_sky(l), log);
  adopt_setting(o, "--bounces", o.bounces, l.bounces, log);
  adopt_setting(o, "--roulette", o.roulette, l.russian_roulette_bounces, log);
  adopt_setting(o, "--no-emitter-sampling", o.no_emitter_sampling, !l.sample_emitters, log);
  adopt_setting(o, "--indirect-only", o.indirect_only, !l.include_direct, log);
  std::fprintf(stderr, "probekit: note: the bake's light (%s): sky %s, %u bounces%s\n", log.c_str(),
               describe_sky(o.sky).c_str(), o.bounces, o.indirect_only ? ", indirect only" : "");
}

// A world from .json (by extension) or .probes (anything else: the reader names what is wrong).
ProbeWorld load_world(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".json") return value_or_throw(io::read_world_json(path));
  return value_or_throw(read_probes_file(path));
}

// The scene, world and tracer a command works on.
struct Loaded {
  scene::Scene scene;
  ProbeWorld world;
  std::unique_ptr<bake::TracedScene> traced;
  std::optional<tbb::global_control> threads;
};

// The light options are completed from the bake log once the inputs have been read (an input's
// error comes first).
std::unique_ptr<Loaded> load(const std::string& scene_path, const std::string& world_path, LightOptions& o) {
  auto out = std::make_unique<Loaded>();
  if (o.threads > 0) out->threads.emplace(tbb::global_control::max_allowed_parallelism, o.threads);
  scene::ImportOptions import_options;
  import_options.strict = !o.lenient;
  out->scene = value_or_throw(scene::import_gltf(scene_path, import_options));
  out->world = load_world(world_path);
  adopt_bake_lighting(o, world_path);
  bake::PathSettings ps;
  ps.max_bounces = o.bounces;
  ps.russian_roulette_bounces = o.roulette;
  ps.sample_emitters = !o.no_emitter_sampling;
  out->traced = value_or_throw(bake::TracedScene::create(out->scene, load_sky(o.sky, out->scene), ps));
  return out;
}

void require_png(const std::string& path, const std::string& option) {
  const std::string ext = lower_extension(path);
  if (ext != ".png") throw UsageError(option + " " + path + ": the picture is written as PNG (use a .png name)");
}

// ---------------------------------------------------------------------------------------------
// verify

struct VerifyOptions {
  std::string scene, world;
  LightOptions light;
  bake::VerifySettings settings;
  bool json = false;
  std::string json_file;
  std::string figure;
  double max_p95 = -1.0;
  std::string region;       // MINX,MINY,MINZ,MAXX,MAXY,MAXZ
  std::string height_band;  // LO,HI
};

// --region and --height-band into the settings.
void parse_limits(VerifyOptions& o) {
  if (!o.region.empty()) {
    const std::vector<float> v = parse_numbers(o.region, 6, "--region", "MINX,MINY,MINZ,MAXX,MAXY,MAXZ");
    const Aabb box{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
    if (!(box.min.x <= box.max.x && box.min.y <= box.max.y && box.min.z <= box.max.z))
      throw UsageError("--region: each minimum must be at most its maximum (MINX,MINY,MINZ,MAXX,MAXY,MAXZ)");
    if (!scene::within_world_limit(box.min) || !scene::within_world_limit(box.max))
      throw UsageError(std::string("--region: ") + kOutsideWorld);
    o.settings.region = box;
  }
  if (!o.height_band.empty()) {
    const std::vector<float> v = parse_numbers(o.height_band, 2, "--height-band", "LO,HI");
    if (!(v[0] >= 0.0f && v[0] <= v[1])) throw UsageError("--height-band: needs 0 <= LO <= HI (metres)");
    o.settings.height_band = std::array<float, 2>{v[0], v[1]};
  }
}

void run_verify(VerifyOptions& o) {
  parse_limits(o);
  if (const auto s = bake::validate_verify_settings(o.settings); !s.ok())
    throw UsageError(s.error().element + ": " + s.error().message);
  if (!o.figure.empty()) require_png(o.figure, "--figure");
  check_outputs({{"--json-file", o.json_file}, {"--figure", o.figure}},
                {{"the scene", o.scene}, {"the world", o.world}, {"--sky", sky_file(o.light.sky)}});
  const auto loaded = load(o.scene, o.world, o.light);
  bake::VerifySettings settings = o.settings;
  settings.include_direct = !o.light.indirect_only;
  auto report = bake::verify_world(loaded->traced->paths(), loaded->world, settings);
  if (!report.ok()) {
    Error e = report.error();
    if (e.file.empty()) e.file = o.world;
    throw ToolError(e);
  }
  const std::string json = bake::verify_report_json(*report);
  if (!o.json_file.empty()) {
    value_or_throw(
        write_file_atomic(o.json_file, std::span(reinterpret_cast<const std::uint8_t*>(json.data()), json.size())));
  }
  if (!o.figure.empty()) value_or_throw(io::write_png(o.figure, bake::render_verify_figure(*report)));
  if (o.json) {
    std::fputs(json.c_str(), stdout);
  } else {
    std::printf("verify %s with %s\n%s", o.world.c_str(), o.scene.c_str(), bake::format_verify_table(*report).c_str());
    if (!o.figure.empty()) std::printf("wrote %s\n", o.figure.c_str());
    if (!o.json_file.empty()) std::printf("wrote %s\n", o.json_file.c_str());
  }
  if (o.max_p95 >= 0.0 && report->world.p95 > o.max_p95) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the world's 95th-percentile error %.2f%% is above --max-p95 %.2f%%",
                  100.0 * report->world.p95, 100.0 * o.max_p95);
    throw ToolError(o.world, buf);
  }
}

// ---------------------------------------------------------------------------------------------
// preview

struct PreviewOptions {
  std::string scene, world, output;
  LightOptions light;
  bake::PreviewSettings settings;
  std::vector<float> camera;  // X Y Z TX TY TZ
  float fov = 0.0f;
  std::vector<std::string> spheres_at;
};

void run_preview(PreviewOptions& o) {
  require_png(o.output, "-o");
  check_outputs({{"-o", o.output}}, {{"the scene", o.scene}, {"the world", o.world}, {"--sky", sky_file(o.light.sky)}});
  for (const std::string& s : o.spheres_at) o.settings.sphere_centres.push_back(parse_point(s, "--sphere"));
  if (const auto s = bake::validate_preview_settings(o.settings); !s.ok())
    throw UsageError(s.error().element + ": " + s.error().message);
  if (o.fov < 0.0f || o.fov >= 180.0f) throw UsageError("--fov must be between 0 and 180 degrees");
  // A bad --camera is a usage error, found before the inputs are read.
  std::optional<bake::PreviewCamera> given_camera;
  if (!o.camera.empty()) {
    const Vec3 position{o.camera[0], o.camera[1], o.camera[2]};
    const Vec3 target{o.camera[3], o.camera[4], o.camera[5]};
    if (!is_finite(position) || !is_finite(target) || !(length(target - position) > 0.0f)) {
      throw UsageError("--camera needs a finite position and a different finite target");
    }
    if (!scene::within_world_limit(position) || !scene::within_world_limit(target)) {
      throw UsageError(std::string("--camera: ") + kOutsideWorld);
    }
    given_camera = bake::camera_look_at(position, target, o.fov > 0.0f ? o.fov : 45.0f);
    given_camera->description = "--camera";
  }
  const auto loaded = load(o.scene, o.world, o.light);
  o.settings.include_direct = !o.light.indirect_only;
  const float aspect =
      o.settings.height > 0 ? static_cast<float>(o.settings.width) / static_cast<float>(o.settings.height) : 0.0f;
  bake::PreviewCamera camera;
  if (given_camera) {
    camera = *given_camera;
  } else {
    camera = bake::preview_camera(loaded->scene, aspect > 0.0f ? aspect : 4.0f / 3.0f);
    if (o.fov > 0.0f) camera.vertical_fov = o.fov * kPi / 180.0f;
  }
  auto result = bake::render_preview(loaded->traced->paths(), loaded->world, camera, o.settings);
  if (!result.ok()) {
    Error e = result.error();
    if (e.file.empty()) e.file = o.world;
    throw ToolError(e);
  }
  value_or_throw(io::write_png(o.output, result->image));
  std::printf("wrote %s (%d x %d): %s, exposure %.3g, %zu spheres\n", o.output.c_str(), result->image.width,
              result->image.height, camera.description.c_str(), static_cast<double>(result->exposure),
              result->spheres.size());
  for (std::size_t k = 0; k < result->spheres.size(); ++k) {
    const bake::PreviewSphere& s = result->spheres[k];
    std::printf("  sphere %zu at (%.3f, %.3f, %.3f), radius %.3g: probe error %.1f%%, exact L2 error %.1f%%%s\n", k + 1,
                static_cast<double>(s.centre.x), static_cast<double>(s.centre.y), static_cast<double>(s.centre.z),
                static_cast<double>(s.radius), 100.0 * static_cast<double>(s.probe_error),
                100.0 * static_cast<double>(s.exact_l2_error), s.on_screen ? "" : " (not in view)");
  }
}

// ---------------------------------------------------------------------------------------------
// envmap

struct EnvMapOptions {
  std::string scene, output, at, picture;
  LightOptions light;
  bake::EnvMapSettings settings;
  bool float32 = false;
  std::uint64_t seed = 0;
};

// The map and its picture are published together (publish.h); Ctrl-C during the capture stops
// the command after it, with nothing written.
int run_envmap(EnvMapOptions& o) {
  const Vec3 at = parse_point(o.at, "--at");
  if (!o.picture.empty()) require_png(o.picture, "--picture");
  check_outputs({{"-o", o.output}, {"--picture", o.picture}},
                {{"the scene", o.scene}, {"--sky", sky_file(o.light.sky)}});
  const bake::OutputLock lock = value_or_throw(bake::OutputLock::acquire(o.output));
  std::atomic<bool> cancel{false};
  const CancelSignalGuard cancel_signals(cancel);
  if (o.float32) o.settings.pixel_type = io::ExrPixelType::float32;
  if (const auto s = bake::validate_env_map_settings(o.settings); !s.ok())
    throw UsageError(s.error().element + ": " + s.error().message);
  auto out = std::make_unique<Loaded>();
  if (o.light.threads > 0) out->threads.emplace(tbb::global_control::max_allowed_parallelism, o.light.threads);
  scene::ImportOptions import_options;
  import_options.strict = !o.light.lenient;
  out->scene = value_or_throw(scene::import_gltf(o.scene, import_options));
  bake::PathSettings ps;
  ps.max_bounces = o.light.bounces;
  ps.russian_roulette_bounces = o.light.roulette;
  ps.sample_emitters = !o.light.no_emitter_sampling;
  out->traced = value_or_throw(bake::TracedScene::create(out->scene, load_sky(o.light.sky, out->scene), ps));
  bake::RayCounts rays;
  const io::EnvironmentImage cube = bake::capture_radiance_cube(
      out->traced->paths(), at, o.settings.face_size, o.settings.samples_per_texel, bake::hash_key({o.seed, 1}), rays);
  if (auto error = out->traced->tracer().first_error()) throw ToolError(*error);
  const auto chain = value_or_throw(bake::prefilter_ggx(cube, o.settings.prefilter));
  bake::Publication publication(std::filesystem::path(o.output).stem().string());
  bake::EnvMapWriteInfo info;
  value_or_throw(publication.stage(o.output, [&](const std::filesystem::path& staged) -> Status {
    auto written = bake::write_environment_map_exr(staged, chain, o.settings);
    if (!written.ok()) return written.error();
    info = *written;
    return Ok{};
  }));
  if (!o.picture.empty()) {
    value_or_throw(publication.stage(o.picture, [&](const std::filesystem::path& staged) {
      return io::write_png(staged, bake::render_environment_map_levels(chain));
    }));
  }
  if (cancel.load()) return report_cancelled("envmap", o.output);
  value_or_throw(publication.commit());
  std::printf(
      "wrote %s (%llu bytes): %d x %d x 6 at (%g, %g, %g), %zu prefiltered levels (roughness k / %zu), %llu rays%s\n",
      o.output.c_str(), static_cast<unsigned long long>(info.bytes), o.settings.face_size, o.settings.face_size,
      static_cast<double>(at.x), static_cast<double>(at.y), static_cast<double>(at.z), chain.size(), chain.size() - 1,
      static_cast<unsigned long long>(rays.total()),
      info.saturated_values > 0
          ? (", " + std::to_string(info.saturated_values) + " values saturated to the half range").c_str()
          : "");
  if (!o.picture.empty()) std::printf("wrote %s\n", o.picture.c_str());
  return 0;
}

void add_verify_command(CLI::App& app, int& exit_code) {
  auto v = std::make_shared<VerifyOptions>();
  CLI::App* verify = app.add_subcommand(
      "verify",
      "Measure a baked world against path-traced irradiance at random points of its volumes (median, 95th "
      "percentile and max relative error, and the error L2 SH alone imposes)");
  verify->add_option("scene", v->scene, "the glTF scene the world was baked from")->required();
  verify->add_option("world", v->world, "the world: .probes or .json")->required();
  verify->add_option("--points", v->settings.points, "random points in valid space (default 64)")
      ->check(CLI::Range(1, bake::kMaxVerifyPoints));
  verify->add_option("--normals", v->settings.normals, "surface normals per point (default 6)")
      ->check(CLI::Range(1, bake::kMaxVerifyNormals));
  verify->add_option("--samples", v->settings.reference_samples, "reference paths per point and normal (default 4096)")
      ->check(CLI::Range(1, bake::kMaxSamplesPerTexel * 64));
  verify->add_option("--floor-face-size", v->settings.floor_face_size, "face size of the SH-floor capture (default 16)")
      ->check(CLI::Range(1, bake::kMaxCaptureFaceSize));
  verify
      ->add_option("--floor-samples", v->settings.floor_samples_per_texel,
                   "paths per texel of the SH-floor capture (default 16)")
      ->check(CLI::Range(1, bake::kMaxSamplesPerTexel));
  verify->add_option("--backface-threshold", v->settings.back_face_threshold,
                     "share of back-face hits that puts a candidate point inside geometry (default 0.25)");
  verify->add_flag("--reject-outside-world", v->settings.reject_outside_world,
                   "also redraw points with no front-facing surface within the bake's reach (the void behind walls)");
  verify->add_option("--seed", v->settings.seed, "random seed (default 1)");
  verify->add_option("--region", v->region,
                     "MINX,MINY,MINZ,MAXX,MAXY,MAXZ: place points only inside this world box (default: the whole "
                     "volumes)");
  verify->add_option("--height-band", v->height_band,
                     "LO,HI: place points only LO to HI metres above the surface below them (a ray cast down); "
                     "others are redrawn (default: any height)");
  verify
      ->add_option("--leak-ratio", v->settings.leak_ratio,
                   "a sample is a leak when its world error is above this times its floor error (default 3)")
      ->check(finite_range(1e-3, 1e6));
  verify->add_flag("--json", v->json, "print the report (every sample) as JSON instead of the table");
  verify->add_option("--json-file", v->json_file, "also write the JSON report to this file");
  verify->add_option("--figure", v->figure, "write the error distributions as a PNG figure");
  verify
      ->add_option("--max-p95", v->max_p95,
                   "fail (exit 1) when the world's 95th-percentile error is above this (0.1 = 10%)")
      ->check(finite_range(0.0, 1e9));
  add_light_options(verify, v->light);
  verify->callback([v, &exit_code]() {
    run_verify(*v);
    exit_code = 0;
  });
}

void add_preview_command(CLI::App& app, int& exit_code) {
  auto p = std::make_shared<PreviewOptions>();
  CLI::App* preview = app.add_subcommand(
      "preview",
      "Render the scene lit by a baked world, with a row of probe-lit spheres beside the same spheres path traced");
  preview->add_option("scene", p->scene, "the glTF scene the world was baked from")->required();
  preview->add_option("world", p->world, "the world: .probes or .json")->required();
  preview->add_option("-o,--output", p->output, "picture to write (.png)")->required();
  preview
      ->add_option("--camera", p->camera,
                   "X Y Z TX TY TZ: camera position and the point it looks at (default: the "
                   "scene's camera, else an automatic view)")
      ->expected(6);
  preview->add_option("--fov", p->fov, "vertical field of view, degrees (default: the scene camera's, else 45)");
  preview->add_option("--width", p->settings.width, "picture width (default 960)")
      ->check(CLI::Range(64, bake::kMaxPreviewSize));
  preview->add_option("--height", p->settings.height, "main view height (default: from the camera's aspect, else 4:3)")
      ->check(CLI::Range(0, bake::kMaxPreviewSize));
  preview->add_option("--spheres", p->settings.spheres, "spheres placed automatically (default 5)")
      ->check(CLI::Range(0, bake::kMaxPreviewSpheres));
  preview->add_option("--sphere", p->spheres_at, "X,Y,Z: a sphere here instead (repeat for more)");
  preview->add_option("--radius", p->settings.sphere_radius, "sphere radius, metres (default: automatic)");
  preview->add_flag("--probes", p->settings.draw_probes, "draw every probe as a small sphere (invalid ones red)");
  preview
      ->add_option("--exposure", p->settings.exposure,
                   "multiplies the automatic exposure (default 1; 2 is one stop brighter, 0.5 one darker)")
      ->check(finite_range(1e-6, 1e6));
  preview->add_option("--antialias", p->settings.antialias, "rays per pixel side (default 2)")->check(CLI::Range(1, 8));
  preview
      ->add_option("--reference-face-size", p->settings.reference_face_size,
                   "face size of the path-traced cube at each sphere (default 32)")
      ->check(CLI::Range(1, 512));
  preview
      ->add_option("--reference-samples", p->settings.reference_samples_per_texel,
                   "paths per texel of that cube (default 16)")
      ->check(CLI::Range(1, 65536));
  preview->add_option("--seed", p->settings.seed, "random seed (default 1)");
  add_light_options(preview, p->light);
  preview->callback([p, &exit_code]() {
    run_preview(*p);
    exit_code = 0;
  });
}

void add_envmap_command(CLI::App& app, int& exit_code) {
  auto e = std::make_shared<EnvMapOptions>();
  CLI::App* envmap = app.add_subcommand(
      "envmap",
      "Capture a reflection cubemap at a point and write it GGX-prefiltered as a mip-mapped OpenEXR cube map");
  envmap->add_option("scene", e->scene, "glTF 2.0 scene (.gltf or .glb)")->required();
  envmap->add_option("-o,--output", e->output, "cube map to write (.exr)")->required();
  envmap->add_option("--at", e->at, "X,Y,Z: the capture point (world frame, metres)")->required();
  envmap->add_option("--face-size", e->settings.face_size,
                     "texels per face edge of level 0, a power of two (default 128)");
  envmap->add_option("--samples", e->settings.samples_per_texel,
                     "paths per texel (default 16; a square number is stratified)");
  envmap->add_option("--prefilter-samples", e->settings.prefilter.samples,
                     "GGX samples per prefiltered texel (default 128)");
  envmap->add_flag("--float", e->float32, "write 32-bit float pixels (default half)");
  envmap->add_option("--picture", e->picture, "also write the prefiltered levels as a PNG picture");
  envmap->add_option("--seed", e->seed, "random seed (default 0)");
  add_light_options(envmap, e->light, false);
  envmap->callback([e, &exit_code]() { exit_code = run_envmap(*e); });
}

void add_verify_commands(CLI::App& app, int& exit_code) {
  add_verify_command(app, exit_code);
  add_preview_command(app, exit_code);
  add_envmap_command(app, exit_code);
}

const CommandRegistration kVerifyCommands(60, add_verify_commands);

}  // namespace
}  // namespace probekit::cli
