// probekit play: the race in a window (GLFW). Keys: 1, 2, 4 players; L the cars' lighting mode
// (object, vertex, pixel); T the tone-mapping operator; F the HDR target's encoding; Escape quits. The window title shows the
// frame time and the modes. --frames N --screenshot FILE renders N frames, writes the last as
// PNG and exits (a scripted run; the test runs it under Xvfb).
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "cli_args.h"
#include "command_registry.h"
#include "probekit/io/png.h"
#include "probekit/render/hdr_target.h"
#include "probekit/render/window.h"
#include "race_inputs.h"

namespace probekit::cli {
namespace {

struct PlayOptions {
  RaceOptions race;
  int frames = 0;  // 0: until the window closes
  std::string screenshot;
};

std::unique_ptr<render::RaceRenderer> make_renderer(const RaceInputs& in, const render::GlInfo& gl,
                                                    const render::RaceSettings& settings) {
  return value_or_throw(render::RaceRenderer::create(in.scene, in.world ? &*in.world : nullptr, in.cars, gl, settings));
}

std::string title(const render::RaceRenderer& r, double frame_ms) {
  char text[200];
  std::snprintf(text, sizeof text, "probekit play - %.1f ms (%.0f fps) - %d players - lighting %s - %s - %s",
                frame_ms, frame_ms > 0.0 ? 1000.0 / frame_ms : 0.0, r.settings().players,
                std::string(render::to_string(r.settings().lighting)).c_str(),
                std::string(to_string(r.settings().tonemap.op)).c_str(),
                std::string(to_string(r.settings().target)).c_str());
  return text;
}

// The encoding after `format` in hdr_targets()' order.
HdrFormat next_target(HdrFormat format) {
  const auto targets = render::hdr_targets();
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (targets[i].format == format) return targets[(i + 1) % targets.size()].format;
  }
  return targets.front().format;
}

// Applies one key to the settings; returns whether the renderer must be rebuilt (players, target).
bool apply_key(int key, render::RaceRenderer& r, render::RaceSettings& settings) {
  if (key == '1' || key == '2' || key == '4') {
    settings.players = key - '0';
    return true;
  }
  if (key == 'F') {
    settings.target = next_target(settings.target);
    return true;
  }
  if (key == 'L') {
    settings.lighting = next_lighting_mode(settings.lighting);
    r.set_lighting(settings.lighting);
  } else if (key == 'T') {
    settings.tonemap.op = static_cast<ToneOperator>((static_cast<int>(settings.tonemap.op) + 1) % kToneOperatorCount);
    r.set_tone_operator(settings.tonemap.op);
  }
  return false;
}

void run_play(const PlayOptions& o) {
  render::RaceSettings settings = race_settings(o.race);
  if (!o.screenshot.empty() && lower_extension(o.screenshot) != ".png")
    throw UsageError(o.screenshot + ": the screenshot is written as PNG (use a .png name)");
  check_outputs({{"--screenshot", o.screenshot}}, {{"the scene", o.race.scene}, {"the world", o.race.world}});
  const RaceInputs in = load_race_inputs(o.race);
  render::Window window = value_or_throw(render::Window::open("probekit play", settings.size));
  std::unique_ptr<render::RaceRenderer> r = make_renderer(in, window.info(), settings);
  std::printf("renderer: %s\n", window.info().summary().c_str());
  double frame_ms = 0.0;
  for (int f = 0; (o.frames == 0 || f < o.frames) && !window.should_close(); ++f) {
    const auto start = std::chrono::steady_clock::now();
    for (const int key : window.poll()) {
      if (key == render::kKeyEscape) return;
      if (apply_key(key, *r, settings)) {
        const float t = r->time();
        settings.start_time = t;
        r = make_renderer(in, window.info(), settings);
      }
    }
    value_or_throw(r->render_frame());
    const render::Target* display = r->targets().find("display");
    if (display != nullptr) window.present(*display);
    frame_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    window.set_title(title(*r, frame_ms));
  }
  if (!o.screenshot.empty()) {
    value_or_throw(io::write_png(o.screenshot, r->display_image()));
    std::printf("wrote %s (%s, last frame %.1f ms)\n", o.screenshot.c_str(), title(*r, frame_ms).c_str(), frame_ms);
  }
}

const CommandRegistration kPlayCommand(71, [](CLI::App& app, int& exit_code) {
  auto o = std::make_shared<PlayOptions>();
  CLI::App* cmd = app.add_subcommand(
      "play",
      "The split-screen race in a window (keys: 1/2/4 players, L lighting mode, T tone mapping, F target format, Esc)");
  add_race_options(cmd, o->race);
  cmd->add_option("--frames", o->frames, "stop after this many frames (default: when the window closes)")
      ->check(CLI::Range(0, 10000000));
  cmd->add_option("--screenshot", o->screenshot, "write the last frame as PNG when stopping");
  cmd->callback([o, &exit_code]() {
    run_play(*o);
    exit_code = 0;
  });
});

}  // namespace
}  // namespace probekit::cli
