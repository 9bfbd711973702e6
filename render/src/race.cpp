// The race: cars on the centreline, chase cameras, split screen, and the frame that draws them.
#include "probekit/render/race.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "probekit/hdr/formats.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/world/batch_lighting.h"
#include "probekit/runtime/world/gpu_pack.h"

namespace probekit::render {
namespace {

constexpr float kLaneOffset = 2.6f;    // metres either side of the centreline
constexpr float kWeave = 0.8f;         // metres of weave within the lane
constexpr float kWeaveRate = 0.35f;    // radians per second
constexpr float kOrbitRate = 0.15f;    // radians per second, scenes without a track

Aabb transformed_bounds(const Mat4& m, const Aabb& b) {
  Aabb out{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p{(corner & 1) ? b.max.x : b.min.x, (corner & 2) ? b.max.y : b.min.y, (corner & 4) ? b.max.z : b.min.z};
    const std::array<float, 4> w = transform_point(m, p);
    out.min = {std::min(out.min.x, w[0]), std::min(out.min.y, w[1]), std::min(out.min.z, w[2])};
    out.max = {std::max(out.max.x, w[0]), std::max(out.max.y, w[1]), std::max(out.max.z, w[2])};
  }
  return out;
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// Every vertex's position and normal in GpuScene's upload order (the meshes in order); meshes
// without normals (shaded flat from screen derivatives) are lit as facing up.
void flatten_vertices(const scene::Scene& scene, std::vector<Vec3>& positions, std::vector<Vec3>& normals) {
  for (const scene::Mesh& mesh : scene.meshes) {
    positions.insert(positions.end(), mesh.positions.begin(), mesh.positions.end());
    if (mesh.normals.empty()) {
      normals.insert(normals.end(), mesh.positions.size(), Vec3{0.0f, 1.0f, 0.0f});
    } else {
      normals.insert(normals.end(), mesh.normals.begin(), mesh.normals.end());
    }
  }
}

// The static scene's irradiance per vertex, in GpuScene's upload order.
std::vector<Vec3> static_vertex_light(const WorldLookup& lookup, const scene::Scene& scene) {
  std::vector<Vec3> positions, normals;
  flatten_vertices(scene, positions, normals);
  std::vector<Vec3> light(positions.size());
  light_vertices(lookup, positions, normals, light);
  return light;
}

}  // namespace

std::vector<RaceCar> race_grid(std::size_t n) {
  std::vector<RaceCar> cars;
  for (std::size_t i = 0; i < n; ++i) {
    const bool left = i % 2 == 0;
    RaceCar c;
    c.start_s = -9.0f * static_cast<float>(i);
    c.lateral = left ? -kLaneOffset : kLaneOffset;
    c.speed = left ? 44.0f : 41.0f;
    c.weave_phase = 1.3f * static_cast<float>(i);
    cars.push_back(c);
  }
  return cars;
}

Mat4 CarPose::world_from_car() const {
  Mat4 m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.at(r, c) = rotation.m[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
  }
  m.at(0, 3) = position.x;
  m.at(1, 3) = position.y;
  m.at(2, 3) = position.z;
  return m;
}

CarPose car_pose(const scene::TrackCentreline& track, const RaceCar& car, float time) {
  CarPose pose;
  pose.s = track.wrap(car.start_s + car.speed * time);
  const float lateral = car.lateral + kWeave * std::sin(kWeaveRate * time + car.weave_phase);
  const scene::TrackFrame f = track.frame(pose.s);
  pose.position = track.surface_point(pose.s, lateral);
  // The car faces along the road: local -Z is the tangent, +X the road's right, +Y its normal.
  pose.rotation = Mat3::from_columns(f.right, f.up, -f.tangent);
  return pose;
}

CameraView look_at(const Vec3& eye, const Vec3& target, float yfov, float znear) {
  const Vec3 back = normalize(eye - target);
  Vec3 right = cross(Vec3{0.0f, 1.0f, 0.0f}, back);
  right = length(right) > 1e-6f ? normalize(right) : Vec3{1.0f, 0.0f, 0.0f};
  CameraView v;
  v.position = eye;
  v.orientation = Mat3::from_columns(right, cross(back, right), back);
  v.yfov = yfov;
  v.znear = znear;
  return v;
}

CameraView chase_camera(const scene::TrackCentreline& track, const RaceCar& car, float time,
                        const ChaseCameraSettings& settings) {
  const float s = car.start_s + car.speed * time;
  const scene::TrackFrame behind = track.frame(s - settings.distance);
  const scene::TrackFrame ahead = track.frame(s + settings.look_ahead);
  const Vec3 eye = track.surface_point(s - settings.distance, car.lateral) + behind.up * settings.height;
  const Vec3 target = track.surface_point(s + settings.look_ahead, car.lateral) + ahead.up * 1.0f;
  return look_at(eye, target, settings.yfov, 0.2f);
}

std::vector<Viewport> split_screen(Extent size, int players) {
  const int w = size.width, h = size.height;
  if (players <= 1) return {{0, 0, w, h}};
  if (players == 2) return {{0, h - h / 2, w, h / 2}, {0, 0, w, h - h / 2}};
  const int hw = w / 2, hh = h / 2;
  return {{0, h - hh, hw, hh}, {hw, h - hh, w - hw, hh}, {0, 0, hw, h - hh}, {hw, 0, w - hw, h - hh}};
}

RaceRenderer::RaceRenderer(const RaceSettings& settings, bool timer_queries)
    : settings_(settings), frame_(timer_queries) {}

Result<std::unique_ptr<RaceRenderer>> RaceRenderer::create(const scene::Scene& scene, const ProbeWorld* world,
                                                           std::span<const scene::Scene> car_models,
                                                           const GlInfo& gl, const RaceSettings& settings) {
  if (settings.size.width < 2 || settings.size.height < 2 || settings.players < 1 || settings.players > 4) {
    return Error{scene.source, "settings", "the size must be at least 2x2 and the players 1 to 4",
                 ErrorKind::invalid_argument};
  }
  auto r = std::unique_ptr<RaceRenderer>(new RaceRenderer(settings, gl.timer_queries));
  r->time_ = settings.start_time;
  r->scene_bounds_ = scene.bounds;
  if (scene.track) r->track_ = scene.track->centreline;
  Result<GpuScene> uploaded = GpuScene::upload(scene);
  if (!uploaded) return uploaded.error();
  r->scene_ = std::make_unique<GpuScene>(std::move(*uploaded));
  if (r->track_) {
    for (const scene::Scene& model : car_models) {
      Result<GpuScene> car = GpuScene::upload(model);
      if (!car) return car.error();
      CarModel m{std::make_unique<GpuScene>(std::move(*car)), model.bounds, {}, {}};
      flatten_vertices(model, m.positions, m.normals);
      r->models_.push_back(std::move(m));
    }
    if (!r->models_.empty()) r->cars_ = race_grid(std::max<std::size_t>(settings.cars, 1));
  }
  if (world != nullptr) {
    r->world_ = std::make_unique<ProbeWorld>(*world);
    r->lookup_ = std::make_unique<WorldLookup>(*r->world_);
    Result<GpuVolumeAtlas> atlas = pack_volumes_for_gpu(*r->world_);
    if (!atlas) return atlas.error();
    Result<GpuProbeWorld> gpu_world = GpuProbeWorld::upload(*atlas);
    if (!gpu_world) return gpu_world.error();
    r->gpu_world_ = std::make_unique<GpuProbeWorld>(std::move(*gpu_world));
  }
  r->car_light_.resize(r->cars_.size());
  r->viewports_ = split_screen(settings.size, settings.players);
  PreExposureSettings pre = settings.pre_exposure;
  if (!(pre.expected_exposure > 0.0f)) pre.expected_exposure = hdr_format_info(settings.target).preferred_average;
  r->exposure_.assign(r->viewports_.size(), PreExposure(pre));

  ScenePassSettings scene_settings;
  scene_settings.size = settings.size;
  scene_settings.lighting = lighting_for_scene(scene);
  scene_settings.probes = r->gpu_world_.get();
  scene_settings.static_lighting = settings.static_lighting;
  scene_settings.target = settings.target;
  Result<std::unique_ptr<ScenePass>> scene_pass = ScenePass::create(*r->scene_, scene_settings);
  if (!scene_pass) return scene_pass.error();
  if (r->lookup_ != nullptr && settings.static_lighting == LightingMode::vertex) {
    (*scene_pass)->set_static_vertex_light(static_vertex_light(*r->lookup_, scene));
  }
  ExposurePassSettings exposure_settings;
  exposure_settings.views = r->viewports_;
  exposure_settings.target = settings.target;
  Result<std::unique_ptr<ExposurePass>> exposure_pass = ExposurePass::create(exposure_settings);
  if (!exposure_pass) return exposure_pass.error();
  TonemapPassSettings tone;
  tone.tonemap = settings.tonemap;
  tone.source_encoding = settings.target;
  Result<std::unique_ptr<TonemapPass>> tone_pass = TonemapPass::create(tone);
  if (!tone_pass) return tone_pass.error();
  r->scene_pass_ = scene_pass->get();
  r->exposure_pass_ = exposure_pass->get();
  r->tonemap_pass_ = tone_pass->get();
  r->frame_.add(std::move(*scene_pass));
  r->frame_.add(std::move(*exposure_pass));
  r->frame_.add(std::move(*tone_pass));
  return r;
}

std::vector<CameraView> RaceRenderer::cameras(float t) const {
  std::vector<CameraView> out;
  for (std::size_t p = 0; p < viewports_.size(); ++p) {
    const float aspect = viewports_[p].aspect();
    if (track_ && !cars_.empty()) {
      if (p < static_cast<std::size_t>(settings_.players)) {
        out.push_back(chase_camera(*track_, cars_[p % cars_.size()], t, settings_.chase));
      } else {
        ChaseCameraSettings wide = settings_.chase;
        wide.distance *= 3.0f;
        wide.height *= 3.0f;
        out.push_back(chase_camera(*track_, cars_[0], t, wide));
      }
      continue;
    }
    OrbitSettings orbit = settings_.orbit;
    orbit.azimuth += kOrbitRate * t + 6.2831853f * static_cast<float>(p) / static_cast<float>(viewports_.size());
    out.push_back(orbit_camera_framing(scene_bounds_, aspect, orbit));
  }
  return out;
}

double RaceRenderer::light_cars(const std::vector<CarPose>& poses, float dt) {
  const auto start = std::chrono::steady_clock::now();
  if (lookup_ == nullptr || poses.empty()) return 0.0;
  // Every mode but per pixel uses the car's own SH: per object for its light, per vertex for the
  // glossy reflection of its paint.
  if (settings_.lighting != LightingMode::pixel) {
    std::vector<Vec3> centres;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const Aabb& b = models_[i % models_.size()].bounds;
      const std::array<float, 4> c = transform_point(poses[i].world_from_car(), (b.min + b.max) * 0.5f);
      centres.push_back({c[0], c[1], c[2]});
    }
    std::vector<RadianceSh> sh(poses.size());
    sample_lighting_batch(*lookup_, centres, sh);
    for (std::size_t i = 0; i < poses.size(); ++i) car_light_[i].update(sh[i], dt, settings_.light_half_life);
  }
  if (settings_.lighting == LightingMode::vertex) {
    std::vector<Vec3> positions, normals;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const CarModel& m = models_[i % models_.size()];
      for (std::size_t v = 0; v < m.positions.size(); ++v) {
        positions.push_back(poses[i].rotation * m.positions[v] + poses[i].position);
        normals.push_back(poses[i].rotation * m.normals[v]);
      }
    }
    vertex_light_.resize(positions.size());
    light_vertices(*lookup_, positions, normals, vertex_light_);
    scene_pass_->set_vertex_light(vertex_light_);
  }
  return ms_since(start);
}

Result<FrameTimings> RaceRenderer::draw(float t, const std::vector<float>& pre_exposure) {
  const std::vector<CameraView> views = cameras(t);
  ScenePassSettings& s = scene_pass_->settings();
  s.views.clear();
  for (std::size_t p = 0; p < viewports_.size(); ++p) s.views.push_back({viewports_[p], views[p], pre_exposure[p]});
  TonemapPassSettings& tone = tonemap_pass_->settings();
  tone.views.clear();
  for (std::size_t p = 0; p < viewports_.size(); ++p) {
    const PreExposure& e = exposure_[p];
    const float display = settings_.exposure ? *settings_.exposure
                          : e.has_history()  ? settings_.key / e.previous_average()
                                             : 1.0f;
    tone.views.push_back({viewports_[p], display_exposure_for_target(display, pre_exposure[p])});
  }
  return frame_.render(targets_);
}

Result<RaceFrame> RaceRenderer::render_frame() {
  RaceFrame out;
  out.time = time_;
  std::vector<CarPose> poses;
  for (const RaceCar& car : cars_) poses.push_back(car_pose(*track_, car, time_));
  out.cpu_lighting_ms = light_cars(poses, first_frame_ ? 0.0f : settings_.frame_seconds);

  std::vector<SceneObject>& objects = scene_pass_->settings().objects;
  objects.clear();
  std::size_t vertex_offset = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const CarModel& m = models_[i % models_.size()];
    SceneObject o;
    o.mesh = m.gpu.get();
    o.world_from_object = poses[i].world_from_car();
    o.world_bounds = transformed_bounds(o.world_from_object, m.bounds);
    o.lighting = lookup_ != nullptr ? settings_.lighting : LightingMode::environment;
    o.sh = convolve_cosine(car_light_[i].value());
    o.vertex_light = vertex_offset;
    vertex_offset += m.positions.size();
    objects.push_back(o);
  }

  std::vector<float> pre(viewports_.size());
  for (std::size_t p = 0; p < pre.size(); ++p) pre[p] = exposure_[p].exposure();
  if (first_frame_) {
    // Measure the first frame once so that it is drawn with an exposure, not with a guess.
    Result<FrameTimings> warm = draw(time_, pre);
    if (!warm) return warm.error();
    const std::vector<ViewLuminance> measured = exposure_pass_->results();
    for (std::size_t p = 0; p < pre.size(); ++p) {
      exposure_[p].end_frame(measured[p].log_average);
      pre[p] = exposure_[p].exposure();
    }
    first_frame_ = false;
  }
  Result<FrameTimings> timings = draw(time_, pre);
  if (!timings) return timings.error();
  out.timings = std::move(*timings);
  out.views = scene_pass_->view_stats();
  out.pre_exposure = pre;
  const std::vector<ViewLuminance> measured = exposure_pass_->results();
  for (std::size_t p = 0; p < pre.size(); ++p) {
    exposure_[p].end_frame(measured[p].log_average);
    out.average.push_back(exposure_[p].previous_average());
  }
  time_ += settings_.frame_seconds;
  return out;
}

void RaceRenderer::set_tone_operator(ToneOperator op) {
  settings_.tonemap.op = op;
  tonemap_pass_->settings().tonemap.op = op;
}

io::ImageRgb8 RaceRenderer::display_image() const {
  const Target* display = targets_.find("display");
  return display != nullptr ? read_display_image(*display) : io::ImageRgb8{};
}

}  // namespace probekit::render
