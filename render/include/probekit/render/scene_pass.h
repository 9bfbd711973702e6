// The scene pass: draws the static scene and the dynamic objects (cars) into the HDR colour
// target (RGBA16F, scene-referred linear colour times each view's pre-exposure; alpha is
// coverage: 0 where nothing was drawn, 1 on opaque and masked surfaces) with a reverse-Z float
// depth target, once per view (split screen: each player a viewport of the same targets).
//
// Per view: the viewport is cleared, every static draw and object whose bounds touch the view's
// frustum is drawn (the rest are culled; ViewStats counts what was drawn), opaque and
// alpha-masked draws first, front to back by the distance of their bounds' centre (so that the
// early depth test rejects what is hidden before it is shaded), alpha-blended ones after them
// back to front, without depth writes.
//
// Lighting (ObjectConstants.mode, shaders/blocks.h): static draws are lit per pixel from the
// probe world when one is set (GpuProbeWorld), else by the environment SH; each object has its
// own mode: its SH (the CPU lookup at its centre), a per-vertex light stream, or per pixel.
// Every draw carries the list of the volumes its bounds touch, so a pixel of a 200 m track chunk
// walks the handful of volumes around it rather than every volume of the world.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "probekit/render/camera.h"
#include "probekit/render/frame.h"
#include "probekit/render/gpu_scene.h"
#include "probekit/render/hdr_target.h"
#include "probekit/render/probe_lighting.h"
#include "probekit/render/shader.h"

namespace probekit::render {

struct SceneView {
  Viewport viewport;
  CameraView camera;
  float pre_exposure = 1.0f;  // multiplies the colour written (hdr/exposure.h)
};

enum class LightingMode { environment, object, vertex, pixel };
std::string_view to_string(LightingMode mode);  // "environment", "object", "vertex", "pixel"

// A dynamic object: a GpuScene drawn at a placement (a rotation and a translation), lit by its
// mode. The GpuScene must outlive the frames that draw it.
struct SceneObject {
  const GpuScene* mesh = nullptr;
  Mat4 world_from_object;
  Aabb world_bounds;  // for culling
  LightingMode lighting = LightingMode::object;
  IrradianceSh sh;                // LightingMode::object
  std::size_t vertex_light = 0;   // LightingMode::vertex: first of its vertices in the pass's light stream
};

struct ViewStats {
  std::size_t draws = 0;      // static draws and object draws issued
  std::size_t static_draws = 0;  // of them, the static scene's
  std::size_t triangles = 0;  // in those draws
  std::size_t culled = 0;     // draws skipped by the frustum test
};

struct ScenePassSettings {
  std::string color = "hdr";    // created at `size` in the storage of `target`
  HdrFormat target = HdrFormat::rgba16f;  // the colour target's encoding (hdr_target.h)
  std::string depth = "depth";  // created DEPTH32F at `size`
  Extent size{320, 180};
  std::vector<SceneView> views;  // none: one view of the whole target from `camera`
  CameraView camera;
  SceneLighting lighting;
  const GpuProbeWorld* probes = nullptr;  // the probe world on the GPU; must outlive the pass
  // How the static scene is lit when there is a probe world: pixel (the atlas per pixel) or
  // vertex (a light stream per vertex, set_static_vertex_light: the CPU lookup once at load,
  // since nothing static moves). Without a probe world: the environment SH.
  LightingMode static_lighting = LightingMode::pixel;
  std::vector<SceneObject> objects;
};

// One variant of the scene's program (mesh.vert, mesh.frag): what its draws need and nothing else.
struct MeshVariant {
  LightingMode lighting = LightingMode::environment;
  bool alpha_mask = false;
  bool base_texture = false;
  bool emissive_texture = false;
  HdrFormat target = HdrFormat::rgba16f;  // the encoding written (hdr_target.h)
  unsigned key() const {
    return static_cast<unsigned>(lighting) | (alpha_mask ? 4u : 0u) | (base_texture ? 8u : 0u) |
           (emissive_texture ? 16u : 0u) | (static_cast<unsigned>(target) << 5);
  }
};
Result<ShaderProgram> build_mesh_program(const MeshVariant& variant);

class ScenePass final : public Pass {
 public:
  // The GpuScene must outlive the pass.
  static Result<std::unique_ptr<ScenePass>> create(const GpuScene& scene, const ScenePassSettings& settings);
  std::string name() const override { return "scene"; }
  Status run(TargetSet& targets) override;
  ScenePassSettings& settings() { return settings_; }

  // The per-vertex light stream of the objects in LightingMode::vertex, RGB per vertex.
  void set_vertex_light(std::span<const Vec3> irradiance);
  // The static scene's light per vertex (its vertices in upload order), for static_lighting vertex.
  void set_static_vertex_light(std::span<const Vec3> irradiance);
  // What the last run drew, per view.
  const std::vector<ViewStats>& view_stats() const { return stats_; }
  // Entries of all the draws' volume lists in the last run (what the per-pixel lookup walks).
  std::size_t volume_list_entries() const { return volume_list_entries_; }

 private:
  ScenePass(const GpuScene& scene, ScenePassSettings settings);
  std::vector<SceneView> views() const;
  void upload_constants(const std::vector<SceneView>& views);
  Status draw_view(std::size_t view, const SceneView& v, ViewStats& stats);
  void draw(const GpuScene& mesh, const GpuScene::Draw& d, std::size_t object_block);
  LightingMode static_mode() const;
  LightingMode object_mode(const SceneObject& o) const;
  Status use_program(const MeshVariant& variant);

  const GpuScene& scene_;
  ScenePassSettings settings_;
  std::map<unsigned, ShaderProgram> programs_;  // by MeshVariant::key(), built when first drawn
  std::uint32_t current_program_ = 0;
  GlObject frame_constants_;   // one FrameConstants per view, at frame_stride_
  GlObject object_constants_;  // one block per static draw, then one per object
  GlObject volume_lists_;      // each block's volumes (GpuProbeWorld::volumes_touching)
  std::size_t volume_list_capacity_ = 0, volume_list_entries_ = 0;
  std::size_t frame_stride_ = 0, object_stride_ = 0, object_capacity_ = 0;
  GlObject vertex_light_, static_vertex_light_;
  std::size_t vertex_light_capacity_ = 0;
  GlObject framebuffer_;
  std::uint32_t framebuffer_texture_ = 0;
  std::vector<ViewStats> stats_;
};

// Whether a box in world space can be seen through clip_from_world (reverse-Z, zero-to-one
// depth): false only when all eight corners lie outside one clip plane.
bool box_in_frustum(const Mat4& clip_from_world, const Aabb& box);

}  // namespace probekit::render
