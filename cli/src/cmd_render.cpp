// probekit render: the split-screen race (render/race.h) drawn headless on the machine's OpenGL
// 4.5 (Mesa's llvmpipe without a GPU), written as PNG frames, a WebM when ffmpeg is on PATH, and
// render.json with the renderer, the settings and every frame's times per pass. Thin glue.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli_args.h"
#include "command_registry.h"
#include "probekit/io/png.h"
#include "probekit/render/context.h"
#include "probekit/render/render_report.h"
#include "probekit/runtime/format/file_io.h"
#include "race_inputs.h"

namespace probekit::cli {
namespace {

namespace fs = std::filesystem;

struct RenderOptions {
  RaceOptions race;
  std::string out;
  int frames = 60;
  bool video = true;
};

void run_render(const RenderOptions& o) {
  const render::RaceSettings settings = race_settings(o.race);
  check_outputs({{"-o", o.out + "/render.json"}}, {{"the scene", o.race.scene}, {"the world", o.race.world}});
  const RaceInputs in = load_race_inputs(o.race);
  render::ContextOptions context_options;
  context_options.debug = false;
  Result<render::GlContext> context = render::GlContext::create_headless(context_options);
  if (!context) throw ToolError(context.error());
  auto renderer = value_or_throw(
      render::RaceRenderer::create(in.scene, in.world ? &*in.world : nullptr, in.cars, context->info(), settings));

  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) throw ToolError(o.out, "cannot create the folder: " + ec.message(), ErrorKind::io);
  render::RenderReport report(context->info(), settings, o.race.scene, o.race.world);
  for (int f = 0; f < o.frames; ++f) {
    const render::RaceFrame frame = value_or_throw(renderer->render_frame());
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    value_or_throw(io::write_png(fs::path(o.out) / name, renderer->display_image()));
    report.add(frame);
  }
  // Frames of an earlier, longer render into the same folder would join the video (ffmpeg reads
  // the numbers until the first gap) and disagree with render.json: remove them.
  int stale = 0;
  for (int f = o.frames;; ++f, ++stale) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", f);
    std::error_code remove_ec;
    if (!fs::remove(fs::path(o.out) / name, remove_ec)) break;
  }
  if (stale > 0) std::printf("removed %d later frames of an earlier render from %s\n", stale, o.out.c_str());
  report.set_scene_stats(renderer->static_draw_count(), in.scene.triangle_count(), renderer->has_track(),
                         renderer->has_probe_world());
  const render::VideoResult video = o.video ? render::encode_webm(o.out, "frame_%04d.png", o.race.fps, "race.webm")
                                            : render::VideoResult{"", "--no-video was given"};
  if (video.path.empty()) {
    // Nor may a video of an earlier render stay beside frames it does not show.
    std::error_code remove_ec;
    if (fs::remove(fs::path(o.out) / "race.webm", remove_ec)) {
      std::printf("removed race.webm of an earlier render from %s\n", o.out.c_str());
    }
  }
  report.set_video(video.path.empty() ? "" : "race.webm", video.reason);
  if (Status s = write_file_atomic((fs::path(o.out) / "render.json").string(), std::string_view(report.json_text()));
      !s) {
    throw ToolError(s.error());
  }
  std::printf("%s\n", report.summary().c_str());
  std::printf("wrote %d frames, render.json%s to %s\n", o.frames, video.path.empty() ? "" : " and race.webm",
              o.out.c_str());
  if (video.path.empty()) std::printf("no video: %s\n", video.reason.c_str());
}

const CommandRegistration kRenderCommand(70, [](CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Render the split-screen race headless (OpenGL 4.5; Mesa llvmpipe without a GPU) lit by a probe world");
  add_race_options(cmd, o->race);
  cmd->add_option("-o,--out", o->out, "the folder for frame_NNNN.png, race.webm and render.json")->required();
  cmd->add_option("--frames", o->frames, "frames to render (default 60)")->check(CLI::Range(1, 100000));
  cmd->add_flag("!--no-video", o->video, "do not encode race.webm even when ffmpeg is on PATH");
  cmd->callback([o, &exit_code]() {
    run_render(*o);
    exit_code = 0;
  });
});

}  // namespace
}  // namespace probekit::cli
