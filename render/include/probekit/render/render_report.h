// What `probekit render`, `probekit demo` and the benchmarks report about rendered frames: the
// GL renderer, the settings, every frame's CPU and GPU time per pass, the draws and triangles
// per view after culling, and a summary (mean and 95th percentile per pass); plus the WebM
// encoding of a frame sequence through ffmpeg when it is on PATH.
#pragma once

#include <string>
#include <vector>

#include "probekit/render/context.h"
#include "probekit/render/race.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/world/probe_world.h"
#include "probekit/scene/scene.h"

namespace probekit::render {

// A world made for another scene is the usual mistake: every volume lies outside the scene's
// bounds (grown by 10% and 1 m). An error of kind malformed naming world_name.
Status check_world_matches_scene(const ProbeWorld& world, const scene::Scene& scene, const std::string& world_name);

struct PassSummary {
  std::string name;
  double cpu_mean_ms = 0.0, cpu_p95_ms = 0.0;
  double gpu_mean_ms = -1.0, gpu_p95_ms = -1.0;  // -1: no timer queries
};

class RenderReport {
 public:
  RenderReport(GlInfo gl, const RaceSettings& settings, std::string scene, std::string world);
  void add(const RaceFrame& frame);
  void set_scene_stats(std::size_t static_draws, std::size_t triangles, bool track, bool probe_world);
  // video: the file name in the output folder, or empty with the reason there is none.
  void set_video(std::string video, std::string reason);

  // Per pass, then "cpu lighting" and "frame" (the whole frame's wall time).
  std::vector<PassSummary> summaries() const;
  std::string json_text() const;  // render.json
  std::string summary() const;    // a few lines for the terminal
  const std::vector<RaceFrame>& frames() const { return frames_; }
  const GlInfo& gl() const { return gl_; }

 private:
  GlInfo gl_;
  RaceSettings settings_;
  std::string scene_, world_, video_, video_reason_;
  std::size_t static_draws_ = 0, triangles_ = 0;
  bool track_ = false, probe_world_ = false;
  std::vector<RaceFrame> frames_;
};

struct VideoResult {
  std::string path;    // the video written; empty when there is none
  std::string reason;  // why there is none: "ffmpeg is not on PATH", "ffmpeg failed (exit 1)"
};
// Encodes folder/pattern (a printf pattern such as "frame_%04d.png", numbered from 0) at fps
// into folder/output with ffmpeg (VP9, constant quality, yuv420p so browsers play it), through
// a temporary file renamed into place. ffmpeg is run directly (no shell), its output discarded.
VideoResult encode_webm(const std::string& folder, const std::string& pattern, double fps, const std::string& output);

}  // namespace probekit::render
