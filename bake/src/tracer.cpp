// Embree 3 scene construction, the alpha-mask filter and surface interactions (tracer.h).
#include "probekit/bake/tracer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <utility>

namespace probekit::bake {

namespace {

std::string embree_error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "error " + std::to_string(static_cast<int>(code));
}

// A failure inside Embree is ours to report as a bug, unless it ran out of memory (which the
// memory monitor below also reports for an allocation over the bake's limit).
ErrorKind embree_error_kind(RTCError code) {
  return code == RTC_ERROR_OUT_OF_MEMORY ? ErrorKind::out_of_memory : ErrorKind::internal;
}

Vec3 lerp3(const Vec3& a, const Vec3& b, const Vec3& c, float u, float v) {
  const float w = 1.0f - u - v;
  return a * w + b * u + c * v;
}

Vec3 clamp01(const Vec3& c) {
  return {std::clamp(c.x, 0.0f, 1.0f), std::clamp(c.y, 0.0f, 1.0f), std::clamp(c.z, 0.0f, 1.0f)};
}

Vec3 rgb(const scene::Rgba& c) { return {c.r, c.g, c.b}; }

// The UV of a hit in the set a texture reference uses; (0, 0) when the mesh lacks that set.
scene::Uv hit_uv(const scene::Mesh& mesh, std::uint32_t uv_set, const std::uint32_t* idx, float u, float v) {
  if (uv_set >= scene::kMaxUvSets) return {};
  const auto& uvs = mesh.uvs[uv_set];
  if (uvs.empty()) return {};
  const float w = 1.0f - u - v;
  const scene::Uv& a = uvs[idx[0]];
  const scene::Uv& b = uvs[idx[1]];
  const scene::Uv& c = uvs[idx[2]];
  return {a.u * w + b.u * u + c.u * v, a.v * w + b.v * u + c.v * v};
}

// A texture sampled at a hit; opaque white when the reference is absent (glTF's meaning).
scene::Rgba sample_ref(const scene::Scene& scene, const scene::Mesh& mesh, const scene::TextureRef& ref,
                       const std::uint32_t* idx, float u, float v) {
  if (!ref.present() || static_cast<std::size_t>(ref.texture) >= scene.textures.size()) return {};
  return scene::sample(scene.textures[static_cast<std::size_t>(ref.texture)], ref.sampler,
                       hit_uv(mesh, ref.uv_set, idx, u, v));
}

scene::Rgba vertex_color(const scene::Mesh& mesh, const std::uint32_t* idx, float u, float v) {
  if (mesh.colors.empty()) return {};
  const scene::Rgba& c0 = mesh.colors[idx[0]];
  const scene::Rgba& c1 = mesh.colors[idx[1]];
  const scene::Rgba& c2 = mesh.colors[idx[2]];
  const float w = 1.0f - u - v;
  return {c0.r * w + c1.r * u + c2.r * v, c0.g * w + c1.g * u + c2.g * v, c0.b * w + c1.b * u + c2.b * v,
          c0.a * w + c1.a * u + c2.a * v};
}

const std::uint32_t* triangle_indices(const scene::Mesh& mesh, std::uint32_t triangle) {
  return mesh.indices.data() + 3 * static_cast<std::size_t>(triangle);
}

}  // namespace

namespace detail {

// What the alpha filter needs for one geometry. It runs inside Embree's traversal on any
// thread, so it only reads immutable scene data.
struct AlphaMaskGeometry {
  const scene::Scene* scene = nullptr;
  const scene::Mesh* mesh = nullptr;
  const scene::Material* material = nullptr;
  float cutoff = 0.5f;

  float alpha(std::uint32_t triangle, float u, float v) const {
    const std::uint32_t* idx = triangle_indices(*mesh, triangle);
    return material->base_color_factor.a * sample_ref(*scene, *mesh, material->base_color_texture, idx, u, v).a *
           vertex_color(*mesh, idx, u, v).a;
  }
};

}  // namespace detail

namespace {

// Intersection and occlusion filter of MASK (and BLEND) geometry: a hit whose alpha is below
// the cutoff is rejected, and Embree continues the traversal behind it. Works for any packet
// width N (streams call it with N = 1, packets with their width).
void alpha_mask_filter(const RTCFilterFunctionNArguments* args) {
  const auto* data = static_cast<const detail::AlphaMaskGeometry*>(args->geometryUserPtr);
  for (unsigned int i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const std::uint32_t prim = RTCHitN_primID(args->hit, args->N, i);
    const float u = RTCHitN_u(args->hit, args->N, i);
    const float v = RTCHitN_v(args->hit, args->N, i);
    if (data->alpha(prim, u, v) < data->cutoff) args->valid[i] = 0;
  }
}

}  // namespace

Tracer::Tracer(const scene::Scene& scene) : scene_(&scene) {}

Tracer::~Tracer() {
  if (rtc_scene_ != nullptr) rtcReleaseScene(rtc_scene_);
  if (device_ != nullptr) rtcReleaseDevice(device_);
}

void Tracer::on_embree_error(void* user, RTCError code, const char* message) {
  auto* self = static_cast<Tracer*>(user);
  std::lock_guard<std::mutex> lock(self->error_mutex_);
  if (self->first_error_) return;
  self->first_error_ =
      Error{self->scene_->source, "Embree",
            embree_error_name(code) + (message != nullptr ? std::string(": ") + message : ""), embree_error_kind(code)};
}

bool Tracer::on_embree_memory(void* user, ssize_t bytes, bool post) {
  auto* self = static_cast<Tracer*>(user);
  if (bytes < 0) {
    self->embree_bytes_.fetch_sub(static_cast<std::uint64_t>(-bytes));
    return true;
  }
  const std::uint64_t now =
      self->embree_bytes_.fetch_add(static_cast<std::uint64_t>(bytes)) + static_cast<std::uint64_t>(bytes);
  // Before an allocation (post = false), returning false makes Embree fail it with
  // RTC_ERROR_OUT_OF_MEMORY; the monitor must then take the bytes back itself.
  if (!post && self->memory_limit_ != 0 && now > self->memory_limit_) {
    self->embree_bytes_.fetch_sub(static_cast<std::uint64_t>(bytes));
    return false;
  }
  return true;
}

std::uint64_t Tracer::estimate_embree_bytes(const scene::Scene& scene) {
  return (192ull + sizeof(Vec3)) * scene.triangle_count() + 16ull * scene.vertex_count() + (1ull << 20);
}

Status Tracer::create_device() {
  device_ = rtcNewDevice(nullptr);
  if (device_ == nullptr) {
    const RTCError code = rtcGetDeviceError(nullptr);
    return Error{scene_->source, "Embree", "cannot create the device: " + embree_error_name(code),
                 embree_error_kind(code)};
  }
  // The error callback goes in first, so that nothing Embree reports afterwards is lost.
  rtcSetDeviceErrorFunction(device_, &Tracer::on_embree_error, this);
  rtcSetDeviceMemoryMonitorFunction(device_, &Tracer::on_embree_memory, this);
  streams_supported_ = rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_RAY_STREAM_SUPPORTED) != 0;
  if (rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED) == 0) {
    return Error{scene_->source, "Embree", "this Embree was built without filter functions (needed for alpha masks)",
                 ErrorKind::internal};
  }
  return Ok{};
}

// Shading data and face normals for every mesh (also those Embree skips, so that indices stay
// the scene's).
Status Tracer::prepare_shading(const scene::Scene& scene) {
  meshes_.resize(scene.meshes.size());
  face_normals_.resize(scene.meshes.size());
  const auto texture = [&](const scene::TextureRef& ref) -> const scene::TextureImage* {
    if (!ref.present() || static_cast<std::size_t>(ref.texture) >= scene.textures.size()) return nullptr;
    return &scene.textures[static_cast<std::size_t>(ref.texture)];
  };
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const scene::Mesh& mesh = scene.meshes[m];
    if (mesh.material >= scene.materials.size()) {
      return Error{scene.source, "meshes[" + std::to_string(m) + "]",
                   "material index " + std::to_string(mesh.material) + " is out of range"};
    }
    MeshShading& ms = meshes_[m];
    const scene::Material& material = scene.materials[mesh.material];
    ms.mesh = &mesh;
    ms.material = &material;
    ms.base_texture = texture(material.base_color_texture);
    ms.emissive_texture = texture(material.emissive_texture);
    ms.base_factor = rgb(material.base_color_factor);
    ms.emissive = material.emissive();
    ms.emission_factor = ms.emissive ? material.emission_factor() : Vec3{};
    ms.double_sided = material.double_sided;
    ms.constant_albedo = ms.base_texture == nullptr && mesh.colors.empty();
    ms.albedo = clamp01(ms.base_factor);
    std::vector<Vec3>& normals = face_normals_[m];
    normals.resize(mesh.triangle_count());
    for (std::size_t t = 0; t < normals.size(); ++t) {
      const std::uint32_t* idx = mesh.indices.data() + 3 * t;
      if (idx[0] >= mesh.positions.size() || idx[1] >= mesh.positions.size() || idx[2] >= mesh.positions.size()) {
        return Error{scene.source, "meshes[" + std::to_string(m) + "]", "vertex index out of range"};
      }
      const Vec3& p0 = mesh.positions[idx[0]];
      normals[t] = normalize(cross(mesh.positions[idx[1]] - p0, mesh.positions[idx[2]] - p0));
    }
  }
  return Ok{};
}

// One triangle geometry in buffers Embree allocates (it needs padding that hand-made buffers
// forget), with the alpha-mask filter for masked and blended materials.
Status Tracer::attach_mesh(const scene::Scene& scene, std::size_t m) {
  const scene::Mesh& mesh = scene.meshes[m];
  const std::size_t tris = mesh.triangle_count();
  if (tris == 0 || mesh.positions.empty()) return Ok{};
  RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.positions.size()));
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), tris));
  if (vertices == nullptr || indices == nullptr) {
    rtcReleaseGeometry(geom);
    auto error = first_error();
    return error ? *error
                 : Error{scene.source, "meshes[" + std::to_string(m) + "]",
                         "Embree could not allocate the geometry buffers", ErrorKind::out_of_memory};
  }
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    vertices[3 * i + 0] = mesh.positions[i].x;
    vertices[3 * i + 1] = mesh.positions[i].y;
    vertices[3 * i + 2] = mesh.positions[i].z;
  }
  std::copy(mesh.indices.begin(), mesh.indices.end(), indices);
  const scene::Material& material = scene.materials[mesh.material];
  if (material.alpha_mode != scene::AlphaMode::opaque) {
    auto data = std::make_unique<detail::AlphaMaskGeometry>();
    data->scene = &scene;
    data->mesh = &mesh;
    data->material = &material;
    data->cutoff = material.alpha_mode == scene::AlphaMode::mask ? material.alpha_cutoff : 0.5f;
    rtcSetGeometryUserData(geom, data.get());
    rtcSetGeometryIntersectFilterFunction(geom, &alpha_mask_filter);
    rtcSetGeometryOccludedFilterFunction(geom, &alpha_mask_filter);
    mask_data_.push_back(std::move(data));
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(rtc_scene_, geom, static_cast<unsigned>(m));
  rtcReleaseGeometry(geom);  // the scene holds its own reference
  return Ok{};
}

Status Tracer::commit_scene() {
  rtcCommitScene(rtc_scene_);
  if (auto error = first_error()) {
    if (error->message.rfind("out of memory", 0) == 0 && memory_limit_ != 0) {
      error->message += " (the acceleration structure would exceed the memory limit of " +
                        std::to_string(memory_limit_ >> 20) + " MiB)";
    }
    return *error;
  }
  return Ok{};
}

Result<std::unique_ptr<Tracer>> Tracer::create(const scene::Scene& scene, const TracerOptions& options) {
  std::unique_ptr<Tracer> self(new Tracer(scene));
  self->memory_limit_ = options.memory_limit_bytes;
  if (Status s = self->create_device(); !s.ok()) return s.error();
  if (Status s = self->prepare_shading(scene); !s.ok()) return s.error();
  self->rtc_scene_ = rtcNewScene(self->device_);
  rtcSetSceneFlags(self->rtc_scene_, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(self->rtc_scene_, RTC_BUILD_QUALITY_MEDIUM);
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    if (Status s = self->attach_mesh(scene, m); !s.ok()) return s.error();
  }
  if (Status s = self->commit_scene(); !s.ok()) return s.error();
  return self;
}

std::optional<Error> Tracer::first_error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return first_error_;
}

bool ray_in_range(const RTCRay& ray) {
  // Each comparison is false for NaN, so NaN fails too.
  const auto in_range = [](float v) { return std::fabs(v) <= kMaxRayComponent; };
  return in_range(ray.org_x) && in_range(ray.org_y) && in_range(ray.org_z) && in_range(ray.dir_x) &&
         in_range(ray.dir_y) && in_range(ray.dir_z) && ray.tnear >= 0.0f && !std::isnan(ray.tfar);
}

bool Tracer::accept(const RTCRay& ray) const {
  if (ray_in_range(ray)) return true;
  std::lock_guard<std::mutex> lock(error_mutex_);
  if (!first_error_) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "a ray from (%g, %g, %g) along (%g, %g, %g) is outside the range Embree accepts (components up to "
                  "%g); it was not traced",
                  static_cast<double>(ray.org_x), static_cast<double>(ray.org_y), static_cast<double>(ray.org_z),
                  static_cast<double>(ray.dir_x), static_cast<double>(ray.dir_y), static_cast<double>(ray.dir_z),
                  static_cast<double>(kMaxRayComponent));
    first_error_ = Error{scene_->source, "ray", text, ErrorKind::invalid_argument};
  }
  return false;
}

namespace {

template <class R>
const RTCRay& ray_of(const R& r) {
  if constexpr (std::is_same_v<R, RTCRayHit>) {
    return r.ray;
  } else {
    return r;
  }
}

// Whether every ray of a batch is in range (stops at the first that is not).
template <class R>
bool all_in_range(std::span<const R> rays) {
  return std::all_of(rays.begin(), rays.end(), [](const R& r) { return ray_in_range(ray_of(r)); });
}

}  // namespace

// A batch goes to Embree's stream entry point only when every ray in it is in range; otherwise,
// and for incoherent batches, ray by ray, each checked in the same pass (a refused ray's hit
// stays invalid, its tfar unchanged).
void Tracer::intersect(std::span<RTCRayHit> rays, RayCoherence coherence) const {
  if (rays.empty()) return;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  if (coherence == RayCoherence::coherent && streams_supported_ && all_in_range<RTCRayHit>(rays)) {
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect1M(rtc_scene_, &context, rays.data(), static_cast<unsigned>(rays.size()), sizeof(RTCRayHit));
    return;
  }
  for (RTCRayHit& ray : rays) {
    if (accept(ray.ray)) rtcIntersect1(rtc_scene_, &context, &ray);
  }
}

void Tracer::occluded(std::span<RTCRay> rays, RayCoherence coherence) const {
  if (rays.empty()) return;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  if (coherence == RayCoherence::coherent && streams_supported_ && all_in_range<RTCRay>(rays)) {
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcOccluded1M(rtc_scene_, &context, rays.data(), static_cast<unsigned>(rays.size()), sizeof(RTCRay));
    return;
  }
  for (RTCRay& ray : rays) {
    if (accept(ray)) rtcOccluded1(rtc_scene_, &context, &ray);
  }
}

namespace {

RTCRay to_rtc(const Ray& r) {
  RTCRay out{};
  set_ray(out, r.origin, r.direction, r.tfar);
  out.tnear = r.tnear;
  return out;
}

}  // namespace

Hit Tracer::intersect(const Ray& ray) const {
  RTCRayHit rh{};
  rh.ray = to_rtc(ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  Hit hit;
  if (!accept(rh.ray)) return hit;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcIntersect1(rtc_scene_, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.mesh = rh.hit.geomID;
  hit.triangle = rh.hit.primID;
  hit.t = rh.ray.tfar;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  return hit;
}

bool Tracer::occluded(const Ray& ray) const {
  RTCRay r = to_rtc(ray);
  if (!accept(r)) return false;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcOccluded1(rtc_scene_, &context, &r);
  return r.tfar == -kInfinity;
}

Vec3 Tracer::point_at(std::uint32_t mesh, std::uint32_t triangle, float u, float v) const {
  const scene::Mesh& m = scene_->meshes[mesh];
  const std::uint32_t* idx = triangle_indices(m, triangle);
  const Vec3& p0 = m.positions[idx[0]];
  // p0 + u e1 + v e2 loses less to rounding near p0 than the three-term weighted sum.
  return p0 + (m.positions[idx[1]] - p0) * u + (m.positions[idx[2]] - p0) * v;
}

float Tracer::triangle_area(std::uint32_t mesh, std::uint32_t triangle) const {
  const scene::Mesh& m = scene_->meshes[mesh];
  const std::uint32_t* idx = triangle_indices(m, triangle);
  const Vec3& p0 = m.positions[idx[0]];
  return 0.5f * length(cross(m.positions[idx[1]] - p0, m.positions[idx[2]] - p0));
}

Vec3 Tracer::emission_at(std::uint32_t mesh, std::uint32_t triangle, float u, float v) const {
  const MeshShading& ms = meshes_[mesh];
  if (!ms.emissive) return {};
  if (ms.emissive_texture == nullptr) return ms.emission_factor;
  return mul(ms.emission_factor, rgb(sample_ref(*scene_, *ms.mesh, ms.material->emissive_texture,
                                                triangle_indices(*ms.mesh, triangle), u, v)));
}

SurfaceInteraction Tracer::interaction(const Vec3& ray_direction, const Hit& hit) const {
  return interaction(ray_direction, hit.mesh, hit.triangle, hit.u, hit.v);
}

SurfaceInteraction Tracer::interaction(const Vec3& ray_direction, std::uint32_t mesh, std::uint32_t triangle, float u,
                                       float v) const {
  const MeshShading& ms = meshes_[mesh];
  const scene::Mesh& m = *ms.mesh;
  const std::uint32_t* idx = triangle_indices(m, triangle);
  const Vec3& p0 = m.positions[idx[0]];

  SurfaceInteraction si;
  si.mesh = mesh;
  si.triangle = triangle;
  si.ray_direction = ray_direction;
  si.position = p0 + (m.positions[idx[1]] - p0) * u + (m.positions[idx[2]] - p0) * v;
  si.double_sided = ms.double_sided;
  Vec3 ng = face_normals_[mesh][triangle];
  si.front_face = dot(ray_direction, ng) < 0.0f;
  if (!si.front_face) {
    if (!ms.double_sided) {
      // The inside of closed single-sided geometry: a black absorber.
      si.back_face_black = true;
      si.geometric_normal = -ng;
      si.shading_normal = -ng;
      return si;
    }
    ng = -ng;
  }
  si.geometric_normal = ng;

  Vec3 ns = ng;
  if (!m.normals.empty()) {
    ns = normalize(lerp3(m.normals[idx[0]], m.normals[idx[1]], m.normals[idx[2]], u, v));
    if (!si.front_face) ns = -ns;
    // A shading normal on the other side of the surface (bad normals, or extreme
    // interpolation) would send light through it: fall back to the flat normal.
    if (!(dot(ns, ng) > 0.0f)) ns = ng;
  }
  si.shading_normal = ns;

  if (ms.constant_albedo) {
    si.albedo = ms.albedo;
  } else {
    const scene::Rgba base = ms.material->base_color_factor *
                             sample_ref(*scene_, m, ms.material->base_color_texture, idx, u, v) *
                             vertex_color(m, idx, u, v);
    si.albedo = clamp01(rgb(base));
  }
  if (ms.emissive) {
    si.emission = ms.emissive_texture == nullptr
                      ? ms.emission_factor
                      : mul(ms.emission_factor, rgb(sample_ref(*scene_, m, ms.material->emissive_texture, idx, u, v)));
  }
  return si;
}

}  // namespace probekit::bake
