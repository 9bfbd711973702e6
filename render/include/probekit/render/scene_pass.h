// The scene pass: draws a GpuScene from a camera into the HDR colour target (RGBA16F,
// scene-referred linear colour; alpha is coverage: 0 where nothing was drawn, 1 on opaque and
// masked surfaces) with a reverse-Z float depth target. Opaque and alpha-masked draws go first
// in scene order; alpha-blended draws follow, back to front by the distance of their bounds'
// centre, without depth writes.
#pragma once

#include <string>

#include "probekit/render/camera.h"
#include "probekit/render/frame.h"
#include "probekit/render/gpu_scene.h"
#include "probekit/render/shader.h"

namespace probekit::render {

struct ScenePassSettings {
  std::string color = "hdr";    // created RGBA16F at `size`
  std::string depth = "depth";  // created DEPTH32F at `size`
  Extent size{320, 180};
  CameraView camera;
  SceneLighting lighting;
};

class ScenePass final : public Pass {
 public:
  // The GpuScene must outlive the pass.
  static Result<std::unique_ptr<ScenePass>> create(const GpuScene& scene, const ScenePassSettings& settings);
  std::string name() const override { return "scene"; }
  Status run(TargetSet& targets) override;
  ScenePassSettings& settings() { return settings_; }

 private:
  ScenePass(const GpuScene& scene, ScenePassSettings settings, ShaderProgram program);
  void upload_frame_constants();
  void draw(const GpuScene::Draw& d);

  const GpuScene& scene_;
  ScenePassSettings settings_;
  ShaderProgram program_;
  GlObject frame_constants_;
  GlObject framebuffer_;
  std::uint32_t framebuffer_texture_ = 0;
};

}  // namespace probekit::render
