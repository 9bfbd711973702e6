// The demo's render phase: the four-player race on the demo's own track and world, drawn by
// the real-time renderer (render/race.h) headless. It writes
//   race/race.webm     a few seconds of the race (when ffmpeg is on PATH; else race/frame_NNNN.png)
//   race/frame_0000.png the first frame
//   race/<mode>.png    one still per lighting mode of the cars (object, vertex, pixel), same time
//   race/render.json   the renderer, settings and every frame's times per pass
// and returns what the report shows: the frame-time table per pass, draws and triangles per
// view, and the cost of each lighting mode on the same frame.
//
// Without an OpenGL 4.5 context (or in a build without the renderer) the phase is skipped and
// says why; the rest of the demo does not depend on it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "probekit/runtime/world/probe_world.h"
#include "probekit/scene/scene.h"

namespace probekit::cli {

struct DemoRenderSettings {
  int width = 1280, height = 720;  // the whole frame; 4 players in its quarters
  int frames = 90;                 // 3 s at 30 fps
  int mode_frames = 6;             // frames timed per lighting mode
};

struct DemoPassTime {
  std::string name;
  double cpu_mean_ms = 0.0, cpu_p95_ms = 0.0;
  double gpu_mean_ms = -1.0, gpu_p95_ms = -1.0;  // -1: no timer queries
};

struct DemoModeCost {
  std::string mode;     // "object", "vertex", "pixel" (the cars); "vertex (track too)"
  std::string still;    // file under race/
  double frame_ms = 0.0;  // mean CPU wall time of a whole frame, 4 players
  double gpu_ms = -1.0;   // mean GPU time of a frame
};

struct DemoRender {
  bool done = false;
  std::string skipped_because;  // when not done
  std::string renderer;         // GL_RENDERER and GL_VERSION
  int width = 0, height = 0, frames = 0;
  std::string video;            // "race/race.webm", or empty
  std::string no_video_because;
  std::string first_frame;      // "race/frame_0000.png"
  std::vector<DemoPassTime> passes;  // the race's frames, per pass, then "cpu lighting" and "frame"
  std::vector<std::string> views;    // per view: "N draws (M static), T triangles, C culled"
  std::vector<DemoModeCost> modes;
};

DemoRender render_demo_race(const scene::Scene& track, const ProbeWorld& world, const std::filesystem::path& dir,
                            const DemoRenderSettings& settings);

}  // namespace probekit::cli
