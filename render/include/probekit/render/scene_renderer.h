// The first whole frame: a glTF scene drawn from a camera into the HDR target (ScenePass), tone
// mapped to an sRGB8 target (TonemapPass), read back as a picture. One object holds the uploaded
// scene, the frame's passes and its targets, so a caller can render again (same bytes on
// llvmpipe with a fixed LP_NUM_THREADS) or inspect a target.
#pragma once

#include <memory>

#include "probekit/render/camera.h"
#include "probekit/render/context.h"
#include "probekit/render/frame.h"
#include "probekit/render/gpu_scene.h"
#include "probekit/render/scene_pass.h"
#include "probekit/render/tonemap_pass.h"

namespace probekit::render {

struct SceneFrameSettings {
  Extent size{320, 180};
  CameraChoice camera = CameraChoice::automatic;
  OrbitSettings orbit;
  float exposure = 1.0f;
  TonemapSettings tonemap;  // the runtime's default operator (aces-hill)
};

class SceneRenderer {
 public:
  // Uploads the scene and builds the passes "scene" and "tonemap". Needs a current context.
  static Result<std::unique_ptr<SceneRenderer>> create(const scene::Scene& scene, const GlContext& context,
                                                       const SceneFrameSettings& settings = {});

  // Renders one frame; the picture is then read_display_image(*targets().find("display")).
  Result<FrameTimings> render();
  io::ImageRgb8 display_image() const;

  const CameraView& camera() const { return camera_; }
  const TargetSet& targets() const { return targets_; }
  const GpuScene& gpu_scene() const { return *gpu_scene_; }
  Frame& frame() { return frame_; }

 private:
  SceneRenderer(std::unique_ptr<GpuScene> scene, CameraView camera, bool timer_queries);
  std::unique_ptr<GpuScene> gpu_scene_;
  CameraView camera_;
  Frame frame_;
  TargetSet targets_;
};

}  // namespace probekit::render
