// render.json, the frame-time summary, and WebM encoding through ffmpeg.
#include "probekit/render/render_report.h"

#include <spawn.h>
#include <sys/wait.h>

#include <fcntl.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include <nlohmann/json.hpp>

#include "bounds.h"

extern char** environ;

namespace probekit::render {
namespace {

using Json = nlohmann::ordered_json;

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double p95(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(0.95 * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

PassSummary summarise(std::string name, const std::vector<double>& cpu, const std::vector<double>& gpu) {
  PassSummary s{std::move(name), mean(cpu), p95(cpu), -1.0, -1.0};
  if (!gpu.empty() && gpu.size() == cpu.size()) {
    s.gpu_mean_ms = mean(gpu);
    s.gpu_p95_ms = p95(gpu);
  }
  return s;
}

Aabb grown(const Aabb& b) {
  const Vec3 margin = b.size() * 0.1f + Vec3{1.0f, 1.0f, 1.0f};
  return {b.min - margin, b.max + margin};
}

}  // namespace

Status check_world_matches_scene(const ProbeWorld& world, const scene::Scene& scene, const std::string& world_name) {
  if (world.volumes.empty() || !scene.has_geometry()) return Ok{};
  const Aabb area = grown(scene.bounds);
  for (const ProbeVolume& v : world.volumes) {
    if (overlaps(area, world_aabb(v.box))) return Ok{};
  }
  return Error{world_name, "volumes",
               "none of the world's " + std::to_string(world.volumes.size()) +
                   " volumes lies within the scene's bounds (" + scene.source +
                   "): it was baked for another scene, or in other units",
               ErrorKind::malformed};
}

RenderReport::RenderReport(GlInfo gl, const RaceSettings& settings, std::string scene, std::string world)
    : gl_(std::move(gl)), settings_(settings), scene_(std::move(scene)), world_(std::move(world)) {}

void RenderReport::add(const RaceFrame& frame) { frames_.push_back(frame); }

void RenderReport::set_scene_stats(std::size_t static_draws, std::size_t triangles, bool track, bool probe_world) {
  static_draws_ = static_draws;
  triangles_ = triangles;
  track_ = track;
  probe_world_ = probe_world;
}

void RenderReport::set_video(std::string video, std::string reason) {
  video_ = std::move(video);
  video_reason_ = std::move(reason);
}

std::vector<PassSummary> RenderReport::summaries() const {
  std::vector<PassSummary> out;
  if (frames_.empty()) return out;
  const std::size_t passes = frames_.front().timings.passes.size();
  for (std::size_t p = 0; p < passes; ++p) {
    std::vector<double> cpu, gpu;
    for (const RaceFrame& f : frames_) {
      cpu.push_back(f.timings.passes[p].cpu_ms);
      if (f.timings.passes[p].gpu_ms) gpu.push_back(*f.timings.passes[p].gpu_ms);
    }
    out.push_back(summarise(frames_.front().timings.passes[p].name, cpu, gpu));
  }
  std::vector<double> lighting, frame_cpu, frame_gpu;
  for (const RaceFrame& f : frames_) {
    lighting.push_back(f.cpu_lighting_ms);
    frame_cpu.push_back(f.timings.cpu_ms + f.cpu_lighting_ms);
    if (f.timings.gpu_ms) frame_gpu.push_back(*f.timings.gpu_ms);
  }
  out.push_back(summarise("cpu lighting", lighting, {}));
  out.push_back(summarise("frame", frame_cpu, frame_gpu));
  return out;
}

std::string RenderReport::json_text() const {
  Json j;
  j["renderer"] = {{"gl_renderer", gl_.renderer}, {"gl_version", gl_.version}, {"gl_vendor", gl_.vendor},
                   {"timer_queries", gl_.timer_queries}};
  j["scene"] = {{"file", scene_}, {"static_draws", static_draws_}, {"triangles", triangles_}, {"track", track_}};
  j["world"] = world_.empty() ? Json(nullptr) : Json(world_);
  j["settings"] = {{"size", {settings_.size.width, settings_.size.height}},
                   {"players", settings_.players},
                   {"lighting", std::string(to_string(settings_.lighting))},
                   {"tonemap", std::string(to_string(settings_.tonemap.op))},
                   {"exposure", settings_.exposure ? Json(*settings_.exposure) : Json("automatic")},
                   {"frame_seconds", settings_.frame_seconds},
                   {"start_time", settings_.start_time},
                   {"target", std::string(to_string(settings_.target))},
                   {"static_lighting", std::string(to_string(settings_.static_lighting))},
                   {"probe_lighting", probe_world_}};
  j["video"] = video_.empty() ? Json(nullptr) : Json(video_);
  if (video_.empty()) j["no_video_because"] = video_reason_;
  Json summary = Json::array();
  for (const PassSummary& s : summaries()) {
    Json e = {{"name", s.name}, {"cpu_mean_ms", s.cpu_mean_ms}, {"cpu_p95_ms", s.cpu_p95_ms}};
    if (s.gpu_mean_ms >= 0.0) {
      e["gpu_mean_ms"] = s.gpu_mean_ms;
      e["gpu_p95_ms"] = s.gpu_p95_ms;
    }
    summary.push_back(e);
  }
  j["summary"] = summary;
  Json frames = Json::array();
  for (const RaceFrame& f : frames_) {
    Json passes = Json::array();
    for (const PassTiming& p : f.timings.passes) {
      Json e = {{"name", p.name}, {"cpu_ms", p.cpu_ms}};
      if (p.gpu_ms) e["gpu_ms"] = *p.gpu_ms;
      passes.push_back(e);
    }
    Json views = Json::array();
    for (std::size_t v = 0; v < f.views.size(); ++v) {
      views.push_back({{"draws", f.views[v].draws},
                       {"triangles", f.views[v].triangles},
                       {"culled", f.views[v].culled},
                       {"pre_exposure", f.pre_exposure[v]},
                       {"average_luminance", f.average[v]}});
    }
    Json e = {{"time", f.time}, {"cpu_ms", f.timings.cpu_ms}, {"cpu_lighting_ms", f.cpu_lighting_ms}};
    if (f.timings.gpu_ms) e["gpu_ms"] = *f.timings.gpu_ms;
    e["passes"] = passes;
    e["views"] = views;
    frames.push_back(e);
  }
  j["frames"] = frames;
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string RenderReport::summary() const {
  std::string out = "renderer: " + gl_.summary() + "\n";
  char line[160];
  std::snprintf(line, sizeof line, "%-14s %10s %10s %10s %10s\n", "pass", "cpu mean", "cpu p95", "gpu mean",
                "gpu p95");
  out += line;
  for (const PassSummary& s : summaries()) {
    if (s.gpu_mean_ms >= 0.0) {
      std::snprintf(line, sizeof line, "%-14s %8.2f ms %8.2f ms %8.2f ms %8.2f ms\n", s.name.c_str(), s.cpu_mean_ms,
                    s.cpu_p95_ms, s.gpu_mean_ms, s.gpu_p95_ms);
    } else {
      std::snprintf(line, sizeof line, "%-14s %8.2f ms %8.2f ms %10s %10s\n", s.name.c_str(), s.cpu_mean_ms,
                    s.cpu_p95_ms, "-", "-");
    }
    out += line;
  }
  if (!frames_.empty()) {
    for (std::size_t v = 0; v < frames_.back().views.size(); ++v) {
      const ViewStats& st = frames_.back().views[v];
      std::snprintf(line, sizeof line, "view %zu: %zu draws, %zu triangles, %zu culled (last frame)\n", v, st.draws,
                    st.triangles, st.culled);
      out += line;
    }
  }
  if (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

VideoResult encode_webm(const std::string& folder, const std::string& pattern, double fps, const std::string& output) {
  namespace fs = std::filesystem;
  const std::string partial = (fs::path(folder) / ("." + output + ".partial")).string();
  const std::string rate = std::to_string(fps);
  const std::string input = (fs::path(folder) / pattern).string();
  std::vector<std::string> args = {"ffmpeg", "-nostdin", "-loglevel", "error", "-y",        "-framerate",
                                   rate,     "-i",       input,       "-c:v",  "libvpx-vp9", "-b:v",
                                   "0",      "-crf",     "34",        "-row-mt", "1",        "-deadline",
                                   "good",   "-cpu-used", "5",        "-pix_fmt", "yuv420p", "-f",
                                   "webm",   partial};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "ffmpeg", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return {"", "ffmpeg is not on PATH"};
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::error_code ec;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fs::remove(partial, ec);
    return {"", "ffmpeg failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")"};
  }
  const fs::path final_path = fs::path(folder) / output;
  fs::rename(partial, final_path, ec);
  if (ec) {
    fs::remove(partial, ec);
    return {"", "could not rename the video into place: " + ec.message()};
  }
  return {final_path.string(), ""};
}

}  // namespace probekit::render
