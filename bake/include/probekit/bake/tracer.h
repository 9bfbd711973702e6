// Ray tracing of a probekit::scene::Scene with Embree 3: closest hits, occlusion, and what a
// light-transport estimator needs to know about a hit (the surface interaction).
//
// Geometry: every scene Mesh becomes one Embree triangle geometry with geometry ID = mesh index
// and primitive ID = triangle index, so a hit names scene data directly. Embree allocates the
// vertex and index buffers itself (rtcSetNewGeometryBuffer), since its SIMD loads read past the
// last element and need the padding it adds. The scene is built with RTC_SCENE_FLAG_ROBUST
// (watertight traversal: a closed box lets no ray escape through its edges) at medium build
// quality, whose builder is deterministic whatever the thread count.
//
// Materials seen by rays:
//  - Alpha mode MASK: an Embree intersection and occlusion filter samples the alpha of base
//    colour factor x base colour texture x vertex colour at the hit's UV and drops the hit where
//    it is below the cutoff (cut-outs: foliage, fences). The filter is deterministic.
//  - Alpha mode BLEND: treated as MASK with cutoff 0.5 (docs/baking.md): a probe baker has no
//    ordered compositing, and this keeps glass panes of low alpha transparent to light while
//    leaving nearly opaque blended surfaces opaque.
//  - Double-sided materials are shaded on both sides (the normals turn to face the ray). A hit
//    on the back of a single-sided material reports back_face = true and is black: it absorbs
//    light and emits none (it is how rays see the inside of closed geometry, and what the
//    invalid-probe test counts).
//  - Surfaces are Lambertian with albedo = base colour factor x texture x vertex colour (RGB,
//    clamped to [0, 1]); metallic and roughness are not used (docs/baking.md).
//  - Emission = emissive factor x strength x emissive texture, radiance in probe units, from the
//    front side (both sides when double-sided).
//
// Threading: a Tracer is immutable once created; every query is safe from any number of threads.
// Errors: create() returns an Error when Embree cannot make the device or build the scene (for
// instance when it runs out of memory or exceeds TracerOptions::memory_limit_bytes). Embree errors
// during queries (only possible on API misuse) are recorded; first_error() returns the first.
// Rays outside what Embree accepts (ray_in_range: a NaN, or an origin or direction component
// beyond kMaxRayComponent, where Embree asserts and aborts the process) are not traced: they
// report a miss (not occluded) and the first one is recorded as an invalid_argument error, so a
// caller that checks first_error() after its queries refuses instead of aborting.
//
// The Tracer keeps a reference to the Scene: the Scene must outlive it and stay unchanged.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/core/math.h"
#include "probekit/scene/scene.h"

namespace probekit::bake {

// Fills an Embree ray as the stream interface below expects: origin, unit direction, tnear 0,
// tfar, every mask bit, id/flags/time 0.
inline void set_ray(RTCRay& r, const Vec3& origin, const Vec3& dir, float tfar) {
  r.org_x = origin.x;
  r.org_y = origin.y;
  r.org_z = origin.z;
  r.tnear = 0.0f;
  r.dir_x = dir.x;
  r.dir_y = dir.y;
  r.dir_z = dir.z;
  r.time = 0.0f;
  r.tfar = tfar;
  r.mask = 0xFFFFFFFFu;
  r.id = 0;
  r.flags = 0;
}

// The same for a closest-hit query with no far limit, its hit marked invalid.
inline void set_ray_hit(RTCRayHit& rh, const Vec3& origin, const Vec3& dir) {
  set_ray(rh.ray, origin, dir, std::numeric_limits<float>::infinity());
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

namespace detail {
struct AlphaMaskGeometry;  // per-geometry data of the alpha filter (tracer.cpp)
}  // namespace detail

// The largest origin or direction component the tracer hands Embree: Embree's own bound is
// 1.844e18 (its FLT_LARGE); beyond it, its ray checks assert.
inline constexpr float kMaxRayComponent = 1.0e18f;

// Whether Embree accepts a ray: origin and direction components finite and at most
// kMaxRayComponent in magnitude, tnear >= 0, tfar not NaN.
bool ray_in_range(const RTCRay& ray);

inline constexpr std::uint32_t kNoHit = RTC_INVALID_GEOMETRY_ID;
inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

// A ray for the convenience interface. direction need not be unit length (t is then measured in
// units of |direction|), but every estimator in this module passes unit directions.
struct Ray {
  Vec3 origin{};
  float tnear = 0.0f;
  Vec3 direction{0.0f, 0.0f, 1.0f};
  float tfar = kInfinity;
};

// The closest hit along a ray: mesh and triangle indices into the Scene, the distance, and the
// barycentric coordinates (u, v) of the hit, p = (1 - u - v) p0 + u p1 + v p2.
struct Hit {
  std::uint32_t mesh = kNoHit;
  std::uint32_t triangle = 0;
  float t = kInfinity;
  float u = 0.0f;
  float v = 0.0f;
  bool valid() const { return mesh != kNoHit; }
};

// Whether the rays of a batch start near each other with similar directions (a camera, or the
// texels of one cubemap face) or are scattered (bounce rays). Coherent batches are traced as
// Embree streams that form packets; incoherent ones ray by ray, which is faster for them.
enum class RayCoherence { incoherent, coherent };

// What light transport needs at a hit.
struct SurfaceInteraction {
  Vec3 position{};               // the hit point, computed from the triangle (not origin + t dir)
  Vec3 geometric_normal{};       // unit; faces the side the ray came from when the surface is shaded
  Vec3 shading_normal{};         // unit, interpolated vertex normal, in the same hemisphere as geometric_normal
  Vec3 albedo{};                 // Lambertian reflectance in [0, 1]; zero on a black back face
  Vec3 emission{};               // radiance leaving towards the ray; zero from an unlit side
  bool front_face = true;        // the ray hit the front (counter-clockwise) side
  bool back_face_black = false;  // back of a single-sided surface: absorbs, emits nothing
  bool double_sided = false;
  std::uint32_t mesh = kNoHit;
  std::uint32_t triangle = 0;
  Vec3 ray_direction{};  // the direction of the ray that found the hit (unit when the ray's was)
};

struct TracerOptions {
  // Refuse to build when Embree's allocations for the acceleration structure would exceed this
  // (0: no limit). Checked by Embree's memory monitor as it allocates.
  std::uint64_t memory_limit_bytes = 0;
};

class Tracer {
 public:
  // Builds the Embree device and scene. The scene should satisfy validate_scene(); meshes with
  // no triangles are skipped. Safe on any scene content: failures are Errors naming the scene.
  static Result<std::unique_ptr<Tracer>> create(const scene::Scene& scene, const TracerOptions& options = {});

  ~Tracer();
  Tracer(const Tracer&) = delete;
  Tracer& operator=(const Tracer&) = delete;

  const scene::Scene& scene() const { return *scene_; }

  // --- Stream interface (the fast path). Rays are Embree's own structures; callers fill
  // org/dir/tnear/tfar/mask (= 0xFFFFFFFF)/flags (= 0)/time (= 0) and, for RTCRayHit, set
  // hit.geomID = RTC_INVALID_GEOMETRY_ID. After intersect(), hit.geomID/primID/u/v and ray.tfar
  // describe the closest hit (geomID stays invalid on a miss). After occluded(), ray.tfar is
  // -infinity for every occluded ray.
  void intersect(std::span<RTCRayHit> rays, RayCoherence coherence = RayCoherence::incoherent) const;
  void occluded(std::span<RTCRay> rays, RayCoherence coherence = RayCoherence::incoherent) const;

  // --- Convenience interface.
  Hit intersect(const Ray& ray) const;
  bool occluded(const Ray& ray) const;

  // The surface interaction of a hit found along ray_direction (any length).
  SurfaceInteraction interaction(const Vec3& ray_direction, const Hit& hit) const;
  SurfaceInteraction interaction(const Vec3& ray_direction, std::uint32_t mesh, std::uint32_t triangle, float u,
                                 float v) const;

  // Emission leaving the front side of a triangle point (no side test), for light sampling.
  Vec3 emission_at(std::uint32_t mesh, std::uint32_t triangle, float u, float v) const;
  // World position and unit geometric (front) normal of a triangle point.
  Vec3 point_at(std::uint32_t mesh, std::uint32_t triangle, float u, float v) const;
  Vec3 front_normal(std::uint32_t mesh, std::uint32_t triangle) const { return face_normals_[mesh][triangle]; }
  float triangle_area(std::uint32_t mesh, std::uint32_t triangle) const;

  // Whether a mesh's material emits (emission_at is non-zero somewhere on it).
  bool mesh_emissive(std::uint32_t mesh) const { return meshes_[mesh].emissive; }
  bool mesh_double_sided(std::uint32_t mesh) const { return meshes_[mesh].double_sided; }

  // Bytes Embree allocated for the scene (BVH, buffers), as reported by its memory monitor.
  std::uint64_t embree_bytes() const { return embree_bytes_.load(); }
  // An upper estimate of the memory a Tracer needs for a scene, before building it (for memory
  // planning): Embree's BVH and buffers at 192 bytes a triangle plus 16 a vertex (twice its usual
  // figure for a medium-quality BVH4 of triangles, so the estimate holds for awkward geometry
  // too), plus the 12 bytes a triangle of the Tracer's own face normals.
  static std::uint64_t estimate_embree_bytes(const scene::Scene& scene);

  // The first Embree error reported after create() (none on correct use).
  std::optional<Error> first_error() const;

  // Whether Embree's stream entry points are compiled into this Embree (Debian's are).
  bool streams_supported() const { return streams_supported_; }

 private:
  explicit Tracer(const scene::Scene& scene);
  static void on_embree_error(void* user, RTCError code, const char* message);
  // Whether ray_in_range accepts a ray; the first refused one becomes first_error().
  bool accept(const RTCRay& ray) const;
  static bool on_embree_memory(void* user, ssize_t bytes, bool post);
  // The steps of create(): the device with its callbacks, the shading data and face normals of
  // every mesh, one Embree geometry per mesh, and the committed scene.
  Status create_device();
  Status prepare_shading(const scene::Scene& scene);
  Status attach_mesh(const scene::Scene& scene, std::size_t m);
  Status commit_scene();

  // What interaction() needs of a mesh, looked up once at creation: the material's constant
  // parts, and which per-vertex attributes and textures it has.
  struct MeshShading {
    const scene::Mesh* mesh = nullptr;
    const scene::Material* material = nullptr;
    const scene::TextureImage* base_texture = nullptr;      // null: none
    const scene::TextureImage* emissive_texture = nullptr;  // null: none
    Vec3 base_factor{};                                     // RGB of the base colour factor
    Vec3 emission_factor{};                                 // emissive factor x strength
    bool emissive = false;
    bool double_sided = false;
    bool constant_albedo = false;  // no texture, no vertex colours: albedo = clamp(base_factor)
    Vec3 albedo{};                 // when constant_albedo
  };
  const MeshShading& shading(std::uint32_t mesh) const { return meshes_[mesh]; }

  const scene::Scene* scene_;
  std::vector<MeshShading> meshes_;
  // Unit front normals, per mesh per triangle (normalize(cross(p1 - p0, p2 - p0))).
  std::vector<std::vector<Vec3>> face_normals_;
  RTCDevice device_ = nullptr;
  RTCScene rtc_scene_ = nullptr;
  std::vector<std::unique_ptr<detail::AlphaMaskGeometry>> mask_data_;
  std::uint64_t memory_limit_ = 0;
  std::atomic<std::uint64_t> embree_bytes_{0};
  bool streams_supported_ = false;
  mutable std::mutex error_mutex_;
  mutable std::optional<Error> first_error_;  // also set by const queries that refuse a ray
};

}  // namespace probekit::bake
