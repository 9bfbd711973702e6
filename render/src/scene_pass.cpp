// The forward scene pass into the HDR target (reverse-Z depth, glTF material states), per view.
#include "probekit/render/scene_pass.h"

#include <algorithm>
#include <cstring>

#include <epoxy/gl.h>

#include "blocks.h"
#include "probekit/runtime/world/gpu_pack.h"

namespace probekit::render {
namespace {

gpu::mat4 to_gpu(const Mat4& m) {
  gpu::mat4 out{};
  for (int c = 0; c < 4; ++c) {
    out.columns[c] = {m.at(0, c), m.at(1, c), m.at(2, c), m.at(3, c)};
  }
  return out;
}

// The atlas texels' packing (world/gpu_pack.h): f[3 i + c], 4 to a vec4.
void pack_sh(const IrradianceSh& sh, gpu::vec4 (&out)[7]) {
  const std::array<float, 27> f = gpu_coefficients(sh);
  for (std::size_t k = 0; k < 28; ++k) (&out[k / 4].x)[k % 4] = k < 27 ? f[k] : 0.0f;
}

gpu::FrameConstants frame_constants(const SceneView& view, const SceneLighting& lighting) {
  gpu::FrameConstants f{};
  f.clip_from_world = to_gpu(view.camera.clip_from_world(view.viewport.aspect()));
  f.camera_position = {view.camera.position.x, view.camera.position.y, view.camera.position.z, 0.0f};
  pack_sh(lighting.environment, f.environment_sh);
  const std::size_t n = std::min<std::size_t>(lighting.realtime.size(), PK_MAX_DIRECTIONAL_LIGHTS);
  for (std::size_t i = 0; i < n; ++i) {
    const DirectionalLight& l = lighting.realtime[i];
    f.light_direction[i] = {l.direction.x, l.direction.y, l.direction.z, 0.0f};
    f.light_illuminance[i] = {l.illuminance.x, l.illuminance.y, l.illuminance.z, 0.0f};
  }
  f.counts = {static_cast<std::uint32_t>(n), 0, 0, 0};
  f.exposure = {view.pre_exposure, 0.0f, 0.0f, 0.0f};
  return f;
}

std::uint32_t gpu_mode(LightingMode mode) {
  switch (mode) {
    case LightingMode::object: return std::uint32_t{PK_LIGHTING_OBJECT};
    case LightingMode::vertex: return std::uint32_t{PK_LIGHTING_VERTEX};
    case LightingMode::pixel: return std::uint32_t{PK_LIGHTING_PIXEL};
    case LightingMode::environment: break;
  }
  return std::uint32_t{PK_LIGHTING_ENVIRONMENT};
}

std::size_t aligned(std::size_t size, GLenum alignment_query) {
  GLint alignment = 0;
  glGetIntegerv(alignment_query, &alignment);
  const auto a = static_cast<std::size_t>(std::max(alignment, 1));
  return (size + a - 1) / a * a;
}

}  // namespace

std::string_view to_string(LightingMode mode) {
  switch (mode) {
    case LightingMode::environment: return "environment";
    case LightingMode::object: return "object";
    case LightingMode::vertex: return "vertex";
    case LightingMode::pixel: return "pixel";
  }
  return "?";
}

bool box_in_frustum(const Mat4& clip_from_world, const Aabb& box) {
  // Bit k set: the corner is outside plane k (x < -w, x > w, y < -w, y > w, z < 0, z > w).
  unsigned all_outside = 0x3f;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p{(corner & 1) ? box.max.x : box.min.x, (corner & 2) ? box.max.y : box.min.y,
                 (corner & 4) ? box.max.z : box.min.z};
    const std::array<float, 4> c = transform_point(clip_from_world, p);
    unsigned outside = 0;
    if (c[0] < -c[3]) outside |= 1;
    if (c[0] > c[3]) outside |= 2;
    if (c[1] < -c[3]) outside |= 4;
    if (c[1] > c[3]) outside |= 8;
    if (c[2] < 0.0f) outside |= 16;
    if (c[2] > c[3]) outside |= 32;
    all_outside &= outside;
  }
  return all_outside == 0;
}

Result<ShaderProgram> build_mesh_program(const MeshVariant& variant) {
  const HdrTarget* target = find_hdr_target(variant.target);
  if (target == nullptr) {
    return Error{"", "target", std::string(to_string(variant.target)) + " is not a render-target format",
                 ErrorKind::invalid_argument};
  }
  ShaderSources sources = shader_sources_for_target(*target);
  const auto flag = [](bool b) { return b ? "1\n" : "0\n"; };
  sources.add("mesh_options.glsl", "#define PK_MESH_LIGHTING " + std::to_string(gpu_mode(variant.lighting)) +
                                       "\n#define PK_MESH_ALPHA_MASK " + flag(variant.alpha_mask) +
                                       "#define PK_MESH_BASE_TEXTURE " + flag(variant.base_texture) +
                                       "#define PK_MESH_EMISSIVE_TEXTURE " + flag(variant.emissive_texture));
  const ShaderFile files[] = {{ShaderStage::vertex, "mesh.vert"}, {ShaderStage::fragment, "mesh.frag"}};
  return build_program(files, sources);
}

Result<std::unique_ptr<ScenePass>> ScenePass::create(const GpuScene& scene, const ScenePassSettings& settings) {
  // The variant every scene draws needs: a shader error is reported here rather than mid-frame.
  auto pass = std::unique_ptr<ScenePass>(new ScenePass(scene, settings));
  MeshVariant first{pass->static_mode()};
  first.target = settings.target;
  if (Status s = pass->use_program(first); !s) return s.error();
  return pass;
}

ScenePass::ScenePass(const GpuScene& scene, ScenePassSettings settings)
    : scene_(scene), settings_(std::move(settings)) {
  frame_stride_ = aligned(sizeof(gpu::FrameConstants), GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT);
  object_stride_ = aligned(sizeof(gpu::ObjectConstants), GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT);
  frame_constants_ = create_buffer();
  glNamedBufferStorage(frame_constants_.get(), static_cast<GLsizeiptr>(frame_stride_ * PK_MAX_VIEWS), nullptr,
                       GL_DYNAMIC_STORAGE_BIT);
}

std::vector<SceneView> ScenePass::views() const {
  if (!settings_.views.empty()) return settings_.views;
  return {SceneView{{0, 0, settings_.size.width, settings_.size.height}, settings_.camera, 1.0f}};
}

void ScenePass::set_vertex_light(std::span<const Vec3> irradiance) {
  const std::size_t bytes = std::max<std::size_t>(irradiance.size(), 1) * sizeof(Vec3);
  if (bytes > vertex_light_capacity_) {
    vertex_light_ = create_buffer();
    glNamedBufferStorage(vertex_light_.get(), static_cast<GLsizeiptr>(bytes), nullptr, GL_DYNAMIC_STORAGE_BIT);
    vertex_light_capacity_ = bytes;
  }
  static_assert(sizeof(Vec3) == 12);
  if (!irradiance.empty()) {
    glNamedBufferSubData(vertex_light_.get(), 0, static_cast<GLsizeiptr>(irradiance.size() * sizeof(Vec3)),
                         irradiance.data());
  }
}

void ScenePass::upload_constants(const std::vector<SceneView>& views) {
  std::vector<std::uint8_t> frames(frame_stride_ * views.size(), 0);
  for (std::size_t v = 0; v < views.size(); ++v) {
    const gpu::FrameConstants f = frame_constants(views[v], settings_.lighting);
    std::memcpy(frames.data() + v * frame_stride_, &f, sizeof(f));
  }
  glNamedBufferSubData(frame_constants_.get(), 0, static_cast<GLsizeiptr>(frames.size()), frames.data());

  // One block per static draw, then one per object; each with its list of nearby volumes.
  const std::size_t statics = scene_.draws().size();
  const std::size_t blocks = statics + settings_.objects.size();
  if (blocks > object_capacity_) {
    object_constants_ = create_buffer();
    glNamedBufferStorage(object_constants_.get(), static_cast<GLsizeiptr>(blocks * object_stride_), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
    object_capacity_ = blocks;
  }
  std::vector<std::uint32_t> lists;
  std::vector<std::uint8_t> objects(blocks * object_stride_, 0);
  auto list_for = [&](const Aabb& bounds, gpu::ObjectConstants& o) {
    const auto first = static_cast<std::uint32_t>(lists.size());
    if (settings_.probes != nullptr) settings_.probes->volumes_touching(bounds, lists);
    o.mode.y = first;
    o.mode.z = static_cast<std::uint32_t>(lists.size()) - first;
  };
  const LightingMode static_mode = this->static_mode();
  for (std::size_t d = 0; d < statics; ++d) {
    gpu::ObjectConstants o{};
    o.world_from_object = to_gpu(Mat4{});
    o.mode = {gpu_mode(static_mode), 0, 0, 0};
    list_for(scene_.draws()[d].bounds, o);
    std::memcpy(objects.data() + d * object_stride_, &o, sizeof(o));
  }
  for (std::size_t i = 0; i < settings_.objects.size(); ++i) {
    const SceneObject& so = settings_.objects[i];
    gpu::ObjectConstants o{};
    o.world_from_object = to_gpu(so.world_from_object);
    pack_sh(so.sh, o.sh);
    o.mode = {gpu_mode(object_mode(so)), 0, 0, 0};
    list_for(so.world_bounds, o);
    std::memcpy(objects.data() + (statics + i) * object_stride_, &o, sizeof(o));
  }
  glNamedBufferSubData(object_constants_.get(), 0, static_cast<GLsizeiptr>(objects.size()), objects.data());
  volume_list_entries_ = lists.size();
  if (lists.empty()) lists.push_back(0);
  if (lists.size() * 4 > volume_list_capacity_) {
    volume_lists_ = create_buffer();
    volume_list_capacity_ = lists.size() * 4 * 2;
    glNamedBufferStorage(volume_lists_.get(), static_cast<GLsizeiptr>(volume_list_capacity_), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
  }
  glNamedBufferSubData(volume_lists_.get(), 0, static_cast<GLsizeiptr>(lists.size() * 4), lists.data());
}

LightingMode ScenePass::static_mode() const {
  if (settings_.probes == nullptr) return LightingMode::environment;
  return settings_.static_lighting == LightingMode::vertex && static_vertex_light_ ? LightingMode::vertex
                                                                                   : LightingMode::pixel;
}

void ScenePass::set_static_vertex_light(std::span<const Vec3> irradiance) {
  static_vertex_light_ = create_buffer();
  glNamedBufferStorage(static_vertex_light_.get(),
                       static_cast<GLsizeiptr>(std::max<std::size_t>(irradiance.size(), 1) * sizeof(Vec3)),
                       irradiance.empty() ? nullptr : irradiance.data(), 0);
}

LightingMode ScenePass::object_mode(const SceneObject& o) const {
  // Without a probe world there is no atlas to sample: per pixel falls back to the object's SH.
  return o.lighting == LightingMode::pixel && settings_.probes == nullptr ? LightingMode::object : o.lighting;
}

Status ScenePass::use_program(const MeshVariant& variant) {
  auto it = programs_.find(variant.key());
  if (it == programs_.end()) {
    Result<ShaderProgram> program = build_mesh_program(variant);
    if (!program) return program.error();
    it = programs_.emplace(variant.key(), std::move(*program)).first;
  }
  const std::uint32_t id = it->second.id();
  if (id != current_program_) glUseProgram(id);
  current_program_ = id;
  return Ok{};
}

void ScenePass::draw(const GpuScene& mesh, const GpuScene::Draw& d, std::size_t object_block) {
  const GpuScene::MaterialState& m = mesh.materials()[d.material];
  if (m.double_sided) {
    glDisable(GL_CULL_FACE);
  } else {
    glEnable(GL_CULL_FACE);
  }
  glBindBufferRange(GL_UNIFORM_BUFFER, PK_BINDING_OBJECT, object_constants_.get(),
                    static_cast<GLintptr>(object_block * object_stride_), sizeof(gpu::ObjectConstants));
  glBindBufferRange(GL_UNIFORM_BUFFER, PK_BINDING_MATERIAL, mesh.material_buffer(),
                    static_cast<GLintptr>(d.material * mesh.material_stride()), sizeof(gpu::MaterialConstants));
  glBindTextureUnit(PK_UNIT_BASE_COLOR, m.base_color_texture != 0 ? m.base_color_texture : mesh.white_texture());
  glBindSampler(PK_UNIT_BASE_COLOR, m.base_color_sampler);
  glBindTextureUnit(PK_UNIT_EMISSIVE, m.emissive_texture != 0 ? m.emissive_texture : mesh.white_texture());
  glBindSampler(PK_UNIT_EMISSIVE, m.emissive_sampler);
  glDrawElementsBaseVertex(GL_TRIANGLES, static_cast<GLsizei>(d.index_count), GL_UNSIGNED_INT,
                           reinterpret_cast<const void*>(static_cast<std::uintptr_t>(d.first_index) * 4u),
                           d.base_vertex);
}

Status ScenePass::draw_view(std::size_t view, const SceneView& v, ViewStats& stats) {
  const Viewport& r = v.viewport;
  glViewport(r.x, r.y, r.width, r.height);
  glScissor(r.x, r.y, r.width, r.height);
  const std::array<float, 4> clear_color =
      target_clear_value(*find_hdr_target(settings_.target), settings_.lighting.background * v.pre_exposure);
  const float clear_depth = 0.0f;  // reverse-Z: 0 is the far plane
  glDepthMask(GL_TRUE);
  glClearNamedFramebufferfv(framebuffer_.get(), GL_COLOR, 0, clear_color.data());  // scissored to the view
  glClearNamedFramebufferfv(framebuffer_.get(), GL_DEPTH, 0, &clear_depth);
  glBindBufferRange(GL_UNIFORM_BUFFER, PK_BINDING_FRAME, frame_constants_.get(),
                    static_cast<GLintptr>(view * frame_stride_), sizeof(gpu::FrameConstants));
  const Mat4 clip = v.camera.clip_from_world(r.aspect());

  struct Item {
    const GpuScene* mesh;
    const GpuScene::Draw* draw;
    std::size_t block;
    const SceneObject* object;  // null for the static scene
    float distance;             // from the eye to the draw's placed bounds centre
    LightingMode mode;
  };
  const Vec3 eye = v.camera.position;
  std::vector<Item> opaque, blended;
  auto add = [&](const Item& item) {
    (item.mesh->materials()[item.draw->material].blend ? blended : opaque).push_back(item);
  };
  for (const GpuScene::Draw& d : scene_.draws()) {
    if (!box_in_frustum(clip, d.bounds)) {
      ++stats.culled;
      continue;
    }
    add({&scene_, &d, static_cast<std::size_t>(&d - scene_.draws().data()), nullptr, length(d.centre - eye),
         static_mode()});
  }
  for (std::size_t i = 0; i < settings_.objects.size(); ++i) {
    const SceneObject& o = settings_.objects[i];
    if (!box_in_frustum(clip, o.world_bounds)) {
      stats.culled += o.mesh->draws().size();
      continue;
    }
    for (const GpuScene::Draw& d : o.mesh->draws()) {
      const std::array<float, 4> c = transform_point(o.world_from_object, d.centre);
      add({o.mesh, &d, scene_.draws().size() + i, &o, length(Vec3{c[0], c[1], c[2]} - eye), object_mode(o)});
    }
  }
  std::stable_sort(opaque.begin(), opaque.end(), [](const Item& x, const Item& y) { return x.distance < y.distance; });
  std::stable_sort(blended.begin(), blended.end(),
                   [](const Item& x, const Item& y) { return x.distance > y.distance; });
  const SceneObject* bound_object = nullptr;
  const GpuScene* bound_mesh = nullptr;
  auto submit = [&](const Item& item) -> Status {
    if (item.mesh != bound_mesh || item.object != bound_object) {
      glBindVertexArray(item.mesh->vertex_array());
      if (item.object != nullptr) {
        item.mesh->bind_vertex_light(item.object->lighting == LightingMode::vertex ? vertex_light_.get() : 0,
                                     item.object->vertex_light * sizeof(Vec3));
      } else {
        item.mesh->bind_vertex_light(item.mode == LightingMode::vertex ? static_vertex_light_.get() : 0, 0);
      }
      bound_mesh = item.mesh;
      bound_object = item.object;
    }
    const GpuScene::MaterialState& m = item.mesh->materials()[item.draw->material];
    if (Status s = use_program(
            {item.mode, m.alpha_mask, m.base_color_texture != 0, m.emissive_texture != 0, settings_.target});
        !s) {
      return s;
    }
    draw(*item.mesh, *item.draw, item.block);
    ++stats.draws;
    stats.static_draws += item.object == nullptr ? 1 : 0;
    stats.triangles += item.draw->index_count / 3;
    return Ok{};
  };
  for (const Item& item : opaque) {
    if (Status s = submit(item); !s) return s;
  }
  if (blended.empty()) return Ok{};
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);
  Status status = Ok{};
  for (const Item& item : blended) {
    if (status) status = submit(item);
  }
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  return status;
}

Status ScenePass::run(TargetSet& targets) {
  const HdrTarget* target = find_hdr_target(settings_.target);
  if (target == nullptr) {
    return Error{"", "target", std::string(to_string(settings_.target)) + " is not a render-target format",
                 ErrorKind::invalid_argument};
  }
  if (Status s = targets.ensure(settings_.color, target->storage, settings_.size); !s) return s;
  if (Status s = targets.ensure(settings_.depth, TargetFormat::depth32f, settings_.size); !s) return s;
  const std::vector<SceneView> views = this->views();
  if (views.size() > PK_MAX_VIEWS) {
    return Error{"", "views", "at most " + std::to_string(PK_MAX_VIEWS) + " views", ErrorKind::invalid_argument};
  }
  const Target* color = targets.find(settings_.color);
  if (!framebuffer_ || framebuffer_texture_ != color->texture.get()) {
    const Target* colors[] = {color};
    Result<GlObject> fbo = make_framebuffer(colors, targets.find(settings_.depth));
    if (!fbo) return fbo.error();
    framebuffer_ = std::move(*fbo);
    framebuffer_texture_ = color->texture.get();
  }
  upload_constants(views);

  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer_.get());
  // An sRGB target is encoded by the hardware on write (and on clear).
  if (target->storage == TargetFormat::srgb8_alpha8) glEnable(GL_FRAMEBUFFER_SRGB);
  glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
  glEnable(GL_SCISSOR_TEST);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glDisable(GL_BLEND);
  current_program_ = 0;
  if (settings_.probes != nullptr) {
    settings_.probes->bind();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, PK_STORAGE_VOLUME_LIST, volume_lists_.get());
  }
  stats_.assign(views.size(), ViewStats{});
  Status status = Ok{};
  for (std::size_t v = 0; v < views.size() && status; ++v) status = draw_view(v, views[v], stats_[v]);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_FRAMEBUFFER_SRGB);
  return status;
}

}  // namespace probekit::render
