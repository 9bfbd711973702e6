// The demo's render phase (demo_render.h).
#include "demo_render.h"

#include <cstdio>
#include <system_error>

#include "command_registry.h"

#if PROBEKIT_HAVE_RENDER
#include "probekit/io/png.h"
#include "probekit/render/context.h"
#include "probekit/render/race.h"
#include "probekit/render/render_report.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/scene/car.h"
#endif

namespace probekit::cli {

#if PROBEKIT_HAVE_RENDER
namespace {

namespace fs = std::filesystem;

void write_png_or_throw(const fs::path& path, const io::ImageRgb8& image) {
  if (Status s = io::write_png(path, image); !s) throw ToolError(s.error());
}

std::unique_ptr<render::RaceRenderer> make_race(const scene::Scene& track, const ProbeWorld& world,
                                                const std::vector<scene::Scene>& cars, const render::GlInfo& gl,
                                                const render::RaceSettings& s) {
  return value_or_throw(render::RaceRenderer::create(track, &world, cars, gl, s));
}

// The cost of one lighting mode on the race's first frames, and a still of its first frame.
DemoModeCost time_mode(const scene::Scene& track, const ProbeWorld& world, const std::vector<scene::Scene>& cars,
                       const render::GlInfo& gl, render::RaceSettings s, const fs::path& race_dir,
                       const DemoRenderSettings& settings, const std::string& name) {
  DemoModeCost cost;
  cost.mode = name;
  cost.still = "race/" + (name == "vertex (track too)" ? std::string("vertex-static") : name) + ".png";
  auto race = make_race(track, world, cars, gl, s);
  double gpu = 0.0;
  int gpu_frames = 0;
  for (int f = 0; f < settings.mode_frames; ++f) {
    const render::RaceFrame frame = value_or_throw(race->render_frame());
    if (f == 0) write_png_or_throw(race_dir / fs::path(cost.still).filename(), race->display_image());
    cost.frame_ms += frame.timings.cpu_ms + frame.cpu_lighting_ms;
    if (frame.timings.gpu_ms) {
      gpu += *frame.timings.gpu_ms;
      ++gpu_frames;
    }
  }
  cost.frame_ms /= settings.mode_frames;
  if (gpu_frames == settings.mode_frames) cost.gpu_ms = gpu / gpu_frames;
  return cost;
}

std::string view_line(const render::ViewStats& v) {
  char line[160];
  std::snprintf(line, sizeof line, "%zu draws (%zu static), %zu triangles, %zu culled", v.draws, v.static_draws,
                v.triangles, v.culled);
  return line;
}

}  // namespace

DemoRender render_demo_race(const scene::Scene& track, const ProbeWorld& world, const fs::path& dir,
                            const DemoRenderSettings& settings) {
  DemoRender out;
  render::ContextOptions options;
  options.debug = false;
  Result<render::GlContext> context = render::GlContext::create_headless(options);
  if (!context) {
    out.skipped_because = context.error().message;
    return out;
  }
  const fs::path race_dir = dir / "race";
  std::error_code ec;
  fs::create_directories(race_dir, ec);
  if (ec) throw ToolError(race_dir.string(), "cannot create the folder: " + ec.message(), ErrorKind::io);
  const std::vector<scene::Scene> cars = scene::make_palette_cars(4);
  render::RaceSettings s;
  s.size = {settings.width, settings.height};
  s.players = 4;
  out.renderer = context->info().summary();
  out.width = settings.width;
  out.height = settings.height;
  out.frames = settings.frames;

  auto race = make_race(track, world, cars, context->info(), s);
  render::RenderReport report(context->info(), s, "track.glb", "world.probes");
  for (int f = 0; f < settings.frames; ++f) {
    const render::RaceFrame frame = value_or_throw(race->render_frame());
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    write_png_or_throw(race_dir / name, race->display_image());
    report.add(frame);
  }
  report.set_scene_stats(race->static_draw_count(), track.triangle_count(), race->has_track(), true);
  const render::VideoResult video = render::encode_webm(race_dir.string(), "frame_%04d.png", 30.0, "race.webm");
  report.set_video(video.path.empty() ? "" : "race.webm", video.reason);
  if (!video.path.empty()) {
    // The video holds the frames; keep the first as a picture.
    for (int f = 1; f < settings.frames; ++f) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.png", f);
      fs::remove(race_dir / name, ec);
    }
    out.video = "race/race.webm";
  }
  out.no_video_because = video.reason;
  out.first_frame = "race/frame_0000.png";
  if (Status st = write_file_atomic((race_dir / "render.json").string(), std::string_view(report.json_text())); !st) {
    throw ToolError(st.error());
  }
  for (const render::PassSummary& p : report.summaries()) {
    out.passes.push_back({p.name, p.cpu_mean_ms, p.cpu_p95_ms, p.gpu_mean_ms, p.gpu_p95_ms});
  }
  if (!report.frames().empty()) {
    for (const render::ViewStats& v : report.frames().back().views) out.views.push_back(view_line(v));
  }
  for (const render::LightingMode mode :
       {render::LightingMode::object, render::LightingMode::vertex, render::LightingMode::pixel}) {
    render::RaceSettings m = s;
    m.lighting = mode;
    out.modes.push_back(time_mode(track, world, cars, context->info(), m, race_dir, settings,
                                  std::string(render::to_string(mode))));
  }
  render::RaceSettings all_vertex = s;
  all_vertex.lighting = render::LightingMode::vertex;
  all_vertex.static_lighting = render::LightingMode::vertex;
  out.modes.push_back(time_mode(track, world, cars, context->info(), all_vertex, race_dir, settings,
                                "vertex (track too)"));
  out.done = true;
  return out;
}

#else

DemoRender render_demo_race(const scene::Scene&, const ProbeWorld&, const std::filesystem::path&,
                            const DemoRenderSettings&) {
  DemoRender out;
  out.skipped_because = "this probekit was built without the renderer (PROBEKIT_BUILD_RENDER=OFF)";
  return out;
}

#endif

}  // namespace probekit::cli
