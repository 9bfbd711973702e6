// probekit demo: the project's main job (demo_pipeline.h). This file is the command line only.
#include <algorithm>
#include <cstdio>
#include <memory>

#include "cli_args.h"
#include "command_registry.h"
#include "demo_pipeline.h"

namespace probekit::cli {
namespace {

int run_demo_command(const DemoSettings& settings) {
  std::printf("probekit demo: a %.0f m track, seed %llu, into %s\n", static_cast<double>(settings.length_m),
              static_cast<unsigned long long>(settings.seed), settings.out_dir.string().c_str());
  std::fflush(stdout);
  const DemoResult result = run_demo(settings, [](const std::string& line) {
    std::printf("  %s\n", line.c_str());
    std::fflush(stdout);
  });
  double total = 0.0;
  for (const DemoPhase& p : result.phases) {
    if (p.name == "total") total = p.seconds;
  }
  std::printf("done in %.1f s: open %s\n", total, (settings.out_dir / "index.html").string().c_str());
  return 0;
}

const CommandRegistration kDemoCommand(5, [](CLI::App& app, int& exit_code) {
  auto s = std::make_shared<DemoSettings>();
  auto out = std::make_shared<std::string>("demo");
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "The main job: generate the race track, bake its probe volumes, verify the world against path tracing, "
      "render previews, race four cars on the real-time renderer, and write an HTML report (OUT/index.html)");
  cmd->footer("Every output lands in the --out folder; see docs/demo.md for what each file shows.");
  cmd->add_option("--out", *out, "output folder, created if missing (default demo)");
  cmd->add_option("--length", s->length_m, "track length in metres (default 3000; 200..12000, 8000 = 5 miles)")
      ->check(finite_range(200.0f, 12000.0f));
  cmd->add_option("--seed", s->seed, "seed of the track and the bake (default 1)");
  cmd->add_option("--threads", s->threads, "worker threads (default 0: all cores)")->check(CLI::Range(0u, 4096u));
  cmd->add_option("--face-size", s->face_size, "bake: cubemap face size per probe (default 16)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--samples", s->samples_per_texel, "bake: paths per cubemap texel (default 4)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--bounces", s->bounces, "bake: diffuse bounces (default 3)")->check(CLI::Range(0u, 64u));
  cmd->add_option("--envmap-size", s->envmap_size, "environment maps: face size, a power of two (default 64)")
      ->check(CLI::Range(1, 2048));
  cmd->add_option("--envmap-samples", s->envmap_samples, "environment maps: paths per texel (default 16)")
      ->check(CLI::Range(1, 65536));
  cmd->add_option("--verify-points", s->verify_points, "verification: random points (default 48)")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--verify-normals", s->verify_normals, "verification: normals per point (default 6)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--verify-samples", s->verify_samples, "verification: reference paths per normal (default 1024)")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--preview-width", s->preview_width, "previews: picture width in pixels (default 640)")
      ->check(CLI::Range(64, 8192));
  cmd->add_option("--previews", s->preview_places, "previews: places along the track, 0..4 (default 4)")
      ->check(CLI::Range(0, 4));
  cmd->add_option("--race-frames", s->render.frames,
                  "render: frames of the four-player race at 30 fps, 0 to skip it (default 90)")
      ->check(CLI::Range(0, 3600));
  auto race_size = std::make_shared<std::string>("1280x720");
  cmd->add_option("--race-size", *race_size, "render: the whole frame of the race, WIDTHxHEIGHT (default 1280x720)");
  cmd->callback([s, out, race_size, &exit_code]() {
    s->render_race = s->render.frames > 0;
    const PixelSize size = parse_pixel_size(*race_size, "--race-size");
    s->render.width = size.width;
    s->render.height = size.height;
    s->render.mode_frames = std::min(s->render.mode_frames, std::max(s->render.frames, 1));
    s->out_dir = *out;
    exit_code = run_demo_command(*s);
  });
});

}  // namespace
}  // namespace probekit::cli
