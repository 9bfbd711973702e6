// The scene frame: upload, camera choice, the scene and tone-mapping passes.
#include "probekit/render/scene_renderer.h"

namespace probekit::render {

SceneRenderer::SceneRenderer(std::unique_ptr<GpuScene> scene, CameraView camera, bool timer_queries)
    : gpu_scene_(std::move(scene)), camera_(camera), frame_(timer_queries) {}

Result<std::unique_ptr<SceneRenderer>> SceneRenderer::create(const scene::Scene& scene, const GlContext& context,
                                                             const SceneFrameSettings& settings) {
  if (settings.size.width <= 0 || settings.size.height <= 0) {
    return Error{scene.source, "size", "the frame size must be positive", ErrorKind::invalid_argument};
  }
  const float aspect = static_cast<float>(settings.size.width) / static_cast<float>(settings.size.height);
  Result<CameraView> camera = choose_camera(scene, settings.camera, aspect, settings.orbit);
  if (!camera) return camera.error();
  Result<GpuScene> uploaded = GpuScene::upload(scene);
  if (!uploaded) return uploaded.error();
  auto r = std::unique_ptr<SceneRenderer>(
      new SceneRenderer(std::make_unique<GpuScene>(std::move(*uploaded)), *camera, context.info().timer_queries));
  ScenePassSettings scene_settings;
  scene_settings.size = settings.size;
  scene_settings.camera = *camera;
  scene_settings.lighting = lighting_for_scene(scene);
  Result<std::unique_ptr<ScenePass>> scene_pass = ScenePass::create(*r->gpu_scene_, scene_settings);
  if (!scene_pass) return scene_pass.error();
  TonemapPassSettings tone;
  tone.exposure = settings.exposure;
  tone.tonemap = settings.tonemap;
  Result<std::unique_ptr<TonemapPass>> tone_pass = TonemapPass::create(tone);
  if (!tone_pass) return tone_pass.error();
  r->frame_.add(std::move(*scene_pass));
  r->frame_.add(std::move(*tone_pass));
  return r;
}

Result<FrameTimings> SceneRenderer::render() { return frame_.render(targets_); }

io::ImageRgb8 SceneRenderer::display_image() const {
  const Target* display = targets_.find("display");
  return display != nullptr ? read_display_image(*display) : io::ImageRgb8{};
}

}  // namespace probekit::render
