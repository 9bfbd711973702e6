// The race: cars driving a track's centreline, a chase camera per player, split-screen
// viewports, and the renderer that draws it all lit by a probe world.
//
// Cars (RaceCar) drive at constant speed in two lanes either side of the centreline with a
// slow weave, so that a frame is a pure function of time: the same settings and time give the
// same picture. Car i of a grid starts 9 m behind car i - 1, alternating lanes; cars in one lane
// share a speed, so they never drive through each other.
//
// Split screen (split_screen): 1 player the whole frame; 2 players one above the other; 3 or 4
// players the four quarters (player 0 top left, 1 top right, 2 bottom left, 3 bottom right; a
// fourth quarter without a player shows player 0's car from a wide camera).
//
// The frame (RaceRenderer): the passes "scene" (every view: the track lit per pixel by the
// probe atlas, the cars by the chosen LightingMode), "exposure" (each view's log-average
// luminance) and "tonemap" (each view with its own exposure). Before the passes, on the CPU,
// the cars' light is looked up in the world (LightingMode::object: sample_lighting_batch at
// each car's centre, smoothed over time per car with TemporalSh; LightingMode::vertex:
// light_vertices over every car vertex), reported as RaceFrame::cpu_lighting_ms.
//
// Exposure: each player keeps a PreExposure (hdr/exposure.h). A frame is written to the target
// pre-exposed by that player's previous frame's average, measured on the GPU; the display then
// sees scene * key / average (automatic exposure) or scene * exposure when one is fixed. The
// very first frame has no previous frame, so it is measured once before it is drawn.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "probekit/hdr/exposure.h"
#include "probekit/hdr/tonemap.h"
#include "probekit/io/png.h"
#include "probekit/render/camera.h"
#include "probekit/render/context.h"
#include "probekit/render/exposure_pass.h"
#include "probekit/render/frame.h"
#include "probekit/render/gpu_scene.h"
#include "probekit/render/probe_lighting.h"
#include "probekit/render/scene_pass.h"
#include "probekit/render/tonemap_pass.h"
#include "probekit/runtime/world/lookup.h"
#include "probekit/runtime/world/time_averaging.h"
#include "probekit/scene/scene.h"
#include "probekit/scene/track.h"

namespace probekit::render {

struct RaceCar {
  float start_s = 0.0f;  // arc length at time 0, metres
  float lateral = 0.0f;  // lane offset from the centreline, metres (+ right)
  float speed = 40.0f;   // metres per second
  float weave_phase = 0.0f;
};

// n cars on a starting grid (above).
std::vector<RaceCar> race_grid(std::size_t n);

struct CarPose {
  float s = 0.0f;
  Vec3 position{};  // on the road surface
  Mat3 rotation{};  // columns right, up, back: the car's local frame (faces -Z) on the road
  Mat4 world_from_car() const;
};
CarPose car_pose(const scene::TrackCentreline& track, const RaceCar& car, float time);

struct ChaseCameraSettings {
  float distance = 8.0f;    // behind the car along the road, metres
  float height = 2.8f;      // above the road
  float look_ahead = 10.0f; // the camera looks at the road this far ahead of the car, 1 m up
  float yfov = 1.0f;        // radians
};
// A camera that follows the road behind the car (so it turns with the track, not with the
// car's weave) and looks past the car.
CameraView chase_camera(const scene::TrackCentreline& track, const RaceCar& car, float time,
                        const ChaseCameraSettings& settings = {});
// A perspective camera at eye looking at target, +Y up.
CameraView look_at(const Vec3& eye, const Vec3& target, float yfov, float znear);

// The viewports of `players` (1 to 4) in a target of `size`, in player order (above).
std::vector<Viewport> split_screen(Extent size, int players);

struct RaceSettings {
  Extent size{1280, 720};
  int players = 4;  // 1 to 4
  std::size_t cars = 6;
  LightingMode lighting = LightingMode::object;  // for the cars
  LightingMode static_lighting = LightingMode::pixel;  // for the track: pixel or vertex (ScenePassSettings)
  // The HDR target's encoding (hdr_target.h). Pre-exposure aims each view's average at the
  // format's preferred average (HdrFormatInfo::preferred_average) unless pre_exposure says otherwise.
  HdrFormat target = HdrFormat::rgba16f;
  float frame_seconds = 1.0f / 30.0f;
  float start_time = 3.0f;  // seconds into the race at the first frame
  std::optional<float> exposure;  // fixed display exposure; none: automatic (key / average)
  float key = 0.18f;              // the automatic exposure's target average
  TonemapSettings tonemap;
  PreExposureSettings pre_exposure{0.0f};  // expected_exposure 0: the target's preferred average
  float light_half_life = 0.1f;  // seconds, the cars' SH smoothing (LightingMode::object)
  ChaseCameraSettings chase;
  OrbitSettings orbit;  // scenes without a track: one orbit camera per player, turning slowly
};

struct RaceFrame {
  float time = 0.0f;
  FrameTimings timings;         // the passes
  double cpu_lighting_ms = 0.0; // the cars' CPU lookups
  std::vector<ViewStats> views;
  std::vector<float> pre_exposure;  // per player, as written to the target
  std::vector<float> average;       // per player, the scene-referred log-average measured
};

class RaceRenderer {
 public:
  // scene: any glTF scene; its track (Scene::track) is driven when it has one, else the players
  // get orbit cameras and no cars are drawn. world: the probe world (may be null: the scene's
  // own light). car_models: car i is car_models[i % size] (local frame of scene/car.h); may be
  // empty. gl: the current context's (GlContext::info(), current_gl_info()). Needs a current
  // context; keeps copies of what it needs.
  static Result<std::unique_ptr<RaceRenderer>> create(const scene::Scene& scene, const ProbeWorld* world,
                                                      std::span<const scene::Scene> car_models,
                                                      const GlInfo& gl, const RaceSettings& settings);

  // Renders the frame at the current time, then advances the time by frame_seconds.
  Result<RaceFrame> render_frame();
  io::ImageRgb8 display_image() const;

  void set_lighting(LightingMode mode) { settings_.lighting = mode; }
  void set_tone_operator(ToneOperator op);
  const RaceSettings& settings() const { return settings_; }
  float time() const { return time_; }
  bool has_track() const { return track_.has_value(); }
  bool has_probe_world() const { return lookup_ != nullptr; }
  const std::vector<Viewport>& viewports() const { return viewports_; }
  std::size_t static_draw_count() const { return scene_->draws().size(); }
  const TargetSet& targets() const { return targets_; }

 private:
  struct CarModel {
    std::unique_ptr<GpuScene> gpu;
    Aabb bounds;                  // local
    std::vector<Vec3> positions;  // local, in upload order (light_vertices)
    std::vector<Vec3> normals;
  };
  explicit RaceRenderer(const RaceSettings& settings, bool timer_queries);
  std::vector<CameraView> cameras(float t) const;
  double light_cars(const std::vector<CarPose>& poses, float dt);
  Result<FrameTimings> draw(float t, const std::vector<float>& pre_exposure);

  RaceSettings settings_;
  std::optional<scene::TrackCentreline> track_;
  Aabb scene_bounds_;
  std::unique_ptr<GpuScene> scene_;
  std::vector<CarModel> models_;
  std::vector<RaceCar> cars_;
  std::unique_ptr<ProbeWorld> world_;
  std::unique_ptr<WorldLookup> lookup_;
  std::unique_ptr<GpuProbeWorld> gpu_world_;
  std::vector<TemporalSh> car_light_;
  std::vector<Vec3> vertex_light_;
  std::vector<PreExposure> exposure_;
  std::vector<Viewport> viewports_;
  Frame frame_;
  TargetSet targets_;
  ScenePass* scene_pass_ = nullptr;
  ExposurePass* exposure_pass_ = nullptr;
  TonemapPass* tonemap_pass_ = nullptr;
  float time_ = 0.0f;
  bool first_frame_ = true;
};

}  // namespace probekit::render
