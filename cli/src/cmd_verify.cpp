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
};

void add_light_options(CLI::App* cmd, LightOptions& o) {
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

std::unique_ptr<Loaded> load(const std::string& scene_path, const std::string& world_path, const LightOptions& o) {
  auto out = std::make_unique<Loaded>();
  if (o.threads > 0) out->threads.emplace(tbb::global_control::max_allowed_parallelism, o.threads);
  scene::ImportOptions import_options;
  import_options.strict = !o.lenient;
  out->scene = value_or_throw(scene::import_gltf(scene_path, import_options));
  out->world = load_world(world_path);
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
};

void run_verify(const VerifyOptions& o) {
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
  o.settings.include_direct = !o.light.indirect_only;
  for (const std::string& s : o.spheres_at) o.settings.sphere_centres.push_back(parse_point(s, "--sphere"));
  if (const auto s = bake::validate_preview_settings(o.settings); !s.ok())
    throw UsageError(s.error().element + ": " + s.error().message);
  if (o.fov < 0.0f || o.fov >= 180.0f) throw UsageError("--fov must be between 0 and 180 degrees");
  const auto loaded = load(o.scene, o.world, o.light);
  const float aspect =
      o.settings.height > 0 ? static_cast<float>(o.settings.width) / static_cast<float>(o.settings.height) : 0.0f;
  bake::PreviewCamera camera;
  if (!o.camera.empty()) {
    const Vec3 position{o.camera[0], o.camera[1], o.camera[2]};
    const Vec3 target{o.camera[3], o.camera[4], o.camera[5]};
    if (!is_finite(position) || !is_finite(target) || !(length(target - position) > 0.0f)) {
      throw UsageError("--camera needs a finite position and a different finite target");
    }
    if (!scene::within_world_limit(position) || !scene::within_world_limit(target)) {
      throw UsageError(std::string("--camera: ") + kOutsideWorld);
    }
    camera = bake::camera_look_at(position, target, o.fov > 0.0f ? o.fov : 45.0f);
    camera.description = "--camera";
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
  verify->add_flag("--json", v->json, "print the report (every sample) as JSON instead of the table");
  verify->add_option("--json-file", v->json_file, "also write the JSON report to this file");
  verify->add_option("--figure", v->figure, "write the error distributions as a PNG figure");
  verify->add_option("--max-p95", v->max_p95,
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
  preview->add_option("--exposure", p->settings.exposure, "exposure multiplier (default 0: automatic)");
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
  add_light_options(envmap, e->light);
  envmap->callback([e, &exit_code]() {
    exit_code = run_envmap(*e);
  });
}

void add_verify_commands(CLI::App& app, int& exit_code) {
  add_verify_command(app, exit_code);
  add_preview_command(app, exit_code);
  add_envmap_command(app, exit_code);
}

const CommandRegistration kVerifyCommands(60, add_verify_commands);

}  // namespace
}  // namespace probekit::cli
