// The preview picture of a baked world: probe-lit ray casting, dynamic spheres, and close-ups of
// the spheres lit by the probes, by the exact L2 projection and path traced (preview.h).
#include "probekit/bake/preview.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ftz_guard.h"
#include "preview_text.h"
#include "probekit/bake/env_map.h"
#include "probekit/bake/rng.h"
#include "probekit/bake/sampling.h"
#include "probekit/bake/validity.h"
#include "probekit/bake/verify.h"
#include "probekit/hdr/luminance.h"
#include "probekit/runtime/sh/cubemap.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/project.h"
#include "probekit/runtime/world/lookup.h"
#include "probekit/scene/volume_description.h"

namespace probekit::bake {

namespace {

constexpr std::uint64_t kPreviewTag = 0x70726576ull;  // "prev"
constexpr float kDefaultAspect = 4.0f / 3.0f;
constexpr float kAutoFovDegrees = 45.0f;
constexpr float kExposureKey = 0.18f;  // mid-grey for the log-average of the view
constexpr float kSphereKey = 0.45f;    // the path-traced spheres' mean, after exposure
constexpr float kClearance = 1.5f;     // sphere clearance from surfaces, in radii

using detail::Rgb8;

const Rgb8 kPanel{28, 28, 30};
const Rgb8 kCloseupBackground{52, 52, 56};
const Rgb8 kText{230, 230, 230};
const Rgb8 kDimText{160, 160, 165};
const Rgb8 kShadow{0, 0, 0};

float degrees_to_radians(float d) { return d * kPi / 180.0f; }

// Nearest t > 0 where origin + t dir meets the sphere (dir unit); false when it misses.
bool hit_sphere(const Vec3& origin, const Vec3& dir, const Vec3& centre, float radius, float& t) {
  const Vec3 oc = origin - centre;
  const float b = dot(oc, dir);
  const float c = dot(oc, oc) - radius * radius;
  const float disc = b * b - c;
  if (disc < 0.0f) return false;
  const float s = std::sqrt(disc);
  float root = -b - s;
  if (root <= 0.0f) root = -b + s;
  if (root <= 0.0f) return false;
  t = root;
  return true;
}

struct ViewBasis {
  Vec3 right, up, forward;
  float tan_half = 0.0f;
  float aspect = 1.0f;
};

ViewBasis basis_of(const PreviewCamera& c, float aspect) {
  ViewBasis b;
  b.forward = normalize(c.forward);
  b.right = normalize(cross(b.forward, c.up));
  b.up = cross(b.right, b.forward);
  b.tan_half = std::tan(0.5f * c.vertical_fov);
  b.aspect = aspect;
  return b;
}

// The direction through normalised device coordinates (x right, y up, both in [-1, 1]).
Vec3 view_ray(const ViewBasis& b, float x, float y) {
  return normalize(b.forward + b.right * (x * b.tan_half * b.aspect) + b.up * (y * b.tan_half));
}

// The pixel a world point lands on (false when behind the camera).
bool project(const ViewBasis& b, const Vec3& origin, const Vec3& p, int w, int h, float& px, float& py, float& depth) {
  const Vec3 d = p - origin;
  depth = dot(d, b.forward);
  if (depth <= 1e-6f) return false;
  const float x = dot(d, b.right) / (depth * b.tan_half * b.aspect);
  const float y = dot(d, b.up) / (depth * b.tan_half);
  px = (x + 1.0f) * 0.5f * static_cast<float>(w);
  py = (1.0f - y) * 0.5f * static_cast<float>(h);
  return true;
}

Aabb union_of(const Aabb& a, const Aabb& b) { return {min(a.min, b.min), max(a.max, b.max)}; }

// The volumes' boxes shrunk to 80 % (the spheres stay clear of the fade regions' outer part), or
// the scene bounds when there are none.
Aabb sphere_region(const PathTracer& tracer, const ProbeWorld& world) {
  if (world.volumes.empty()) return tracer.tracer().scene().bounds;
  Aabb region{};
  for (std::size_t v = 0; v < world.volumes.size(); ++v) {
    OrientedBox box = world.volumes[v].box;
    box.half_extents = box.half_extents * 0.8f;
    const Aabb a = world_aabb(box);
    region = v == 0 ? a : union_of(region, a);
  }
  return region;
}

// Light from the punctual lights that reaches a point unshadowed: (direction, irradiance).
struct VisibleLight {
  Vec3 direction;
  Vec3 irradiance;
};
std::vector<VisibleLight> visible_lights(const PathTracer& tracer, const Vec3& p, RayCounts& counts) {
  std::vector<VisibleLight> out;
  for (const PunctualLight& light : tracer.lights().punctual()) {
    LightIncidence inc;
    if (!punctual_incidence(light, p, inc)) continue;
    Ray r;
    r.origin = p;
    r.direction = inc.direction;
    r.tfar = std::isfinite(inc.distance) ? inc.distance * 0.999f : kInfinity;
    ++counts.occlusion;
    if (tracer.tracer().occluded(r)) continue;
    out.push_back({inc.direction, inc.irradiance});
  }
  return out;
}

// What the close-ups need of one sphere.
struct SphereLight {
  RadianceSh world_sh{};             // the lookup at the centre (what the game object gets)
  RadianceSh exact_sh{};             // L2 projection of the path-traced radiance at the centre
  std::vector<Vec3> texel_dirs;      // the reference cube's texel directions
  std::vector<Vec3> texel_weighted;  // radiance * solid angle of each texel
  std::vector<VisibleLight> lights;
};

// The true irradiance at the centre for normal n: the cube convolved with the clamped cosine,
// plus the punctual lights.
Vec3 true_irradiance(const SphereLight& s, const Vec3& n) {
  double e[3] = {0, 0, 0};
  for (std::size_t t = 0; t < s.texel_dirs.size(); ++t) {
    const float c = dot(n, s.texel_dirs[t]);
    if (c <= 0.0f) continue;
    for (int k = 0; k < 3; ++k) e[k] += static_cast<double>(c) * static_cast<double>(s.texel_weighted[t][k]);
  }
  Vec3 out{static_cast<float>(e[0]), static_cast<float>(e[1]), static_cast<float>(e[2])};
  for (const VisibleLight& l : s.lights) out += l.irradiance * std::max(0.0f, dot(n, l.direction));
  return out;
}

SphereLight light_sphere(const PathTracer& tracer, const WorldLookup& lookup, const Vec3& centre,
                         const PreviewSettings& settings, std::uint64_t key, RayCounts& counts) {
  SphereLight s;
  s.world_sh = lookup.sample_sh(centre);
  const int n = settings.reference_face_size;
  const io::EnvironmentImage cube =
      capture_radiance_cube(tracer, centre, n, settings.reference_samples_per_texel, key, counts);
  CubeMapView view;
  view.layout = CubeLayout::gl;
  for (int f = 0; f < 6; ++f) {
    view.faces[static_cast<std::size_t>(f)] = EnvImageView::rgb_f32(
        cube.image.pixels.data() + static_cast<std::size_t>(f) * static_cast<std::size_t>(n * n) * 3, n, n);
  }
  s.exact_sh = project_cubemap(view);
  if (settings.include_direct) {
    s.exact_sh += tracer.punctual_direct_sh(centre, counts);
    s.lights = visible_lights(tracer, centre, counts);
  }
  for (int f = 0; f < 6; ++f) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) {
        s.texel_dirs.push_back(cube_texel_direction(CubeLayout::gl, f, x, y, n));
        s.texel_weighted.push_back(cube.image.at(x, f * n + y) * static_cast<float>(cube_texel_solid_angle(x, y, n)));
      }
    }
  }
  return s;
}

std::uint32_t packed_srgb(const Vec3& rgb, float exposure, const TonemapSettings& tonemap) {
  return tonemap_to_srgb8(rgb, exposure, tonemap);
}

void put_packed(io::ImageRgb8& image, int x, int y, std::uint32_t c) {
  const std::size_t i =
      (static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) + static_cast<std::size_t>(x)) * 3;
  image.pixels[i] = static_cast<std::uint8_t>(c & 0xFFu);
  image.pixels[i + 1] = static_cast<std::uint8_t>((c >> 8u) & 0xFFu);
  image.pixels[i + 2] = static_cast<std::uint8_t>((c >> 16u) & 0xFFu);
}

void draw_label(io::ImageRgb8& image, int x, int y, const std::string& text, Rgb8 colour, int scale) {
  detail::draw_text(image, x + 1, y + 1, text, kShadow, scale);
  detail::draw_text(image, x, y, text, colour, scale);
}

std::string percent_text(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", 100.0 * static_cast<double>(v));
  return buf;
}

// The probes drawn with draw_probes.
struct ProbeMarker {
  Vec3 centre;
  float radius;
  RadianceSh sh;
  bool valid;
};

std::vector<ProbeMarker> probe_markers(const ProbeWorld& world) {
  std::vector<ProbeMarker> out;
  for (const ProbeVolume& v : world.volumes) {
    float spacing = kInfinity;
    for (int a = 0; a < 3; ++a) {
      if (v.density[a] > 1) {
        spacing = std::min(spacing, 2.0f * v.box.half_extents[a] / static_cast<float>(v.density[a] - 1));
      }
    }
    if (!std::isfinite(spacing))
      spacing = 2.0f * std::min({v.box.half_extents.x, v.box.half_extents.y, v.box.half_extents.z});
    const float radius = 0.12f * spacing;
    for (std::uint32_t k = 0; k < v.density.z; ++k) {
      for (std::uint32_t j = 0; j < v.density.y; ++j) {
        for (std::uint32_t i = 0; i < v.density.x; ++i) {
          const std::size_t index = v.probe_index(i, j, k);
          out.push_back({v.probe_position(i, j, k), radius, v.probes[index], v.is_valid(index)});
        }
      }
    }
  }
  return out;
}

}  // namespace

PreviewCamera camera_look_at(const Vec3& position, const Vec3& target, float vertical_fov_degrees) {
  PreviewCamera c;
  c.position = position;
  c.forward = normalize(target - position);
  Vec3 up0{0.0f, 1.0f, 0.0f};
  if (c.forward.y > 0.999f) up0 = {0.0f, 0.0f, 1.0f};
  if (c.forward.y < -0.999f) up0 = {0.0f, 0.0f, -1.0f};
  const Vec3 right = normalize(cross(c.forward, up0));
  c.up = cross(right, c.forward);
  c.vertical_fov = degrees_to_radians(vertical_fov_degrees);
  return c;
}

PreviewCamera automatic_camera(const Aabb& bounds, float vertical_fov_degrees, float aspect) {
  const Vec3 centre = (bounds.min + bounds.max) * 0.5f;
  Vec3 size = bounds.size();
  const float largest = std::max({size.x, size.y, size.z, 1e-3f});
  for (int a = 0; a < 3; ++a) size[a] = std::max(size[a], 1e-3f * largest);
  const float fov = degrees_to_radians(vertical_fov_degrees);
  const float tan_v = std::tan(0.5f * fov);
  const float tan_h = tan_v * (aspect > 0.0f ? aspect : kDefaultAspect);
  PreviewCamera c;
  const bool flat = size.y < 0.25f * std::max(size.x, size.z);
  if (flat) {
    // From the front and 30 degrees above, far enough that the bounding sphere fits.
    const float radius = 0.5f * length(size);
    const float fit = std::atan(std::min(tan_v, tan_h));
    const float distance = radius / std::sin(fit);
    const float el = degrees_to_radians(30.0f);
    c = camera_look_at(centre + Vec3{0.0f, std::sin(el), std::cos(el)} * distance, centre, vertical_fov_degrees);
    c.description = "automatic view of the scene bounds (from +Z, 30 degrees above)";
  } else {
    // Head on from +Z: the box's front face fills 90 % of the view.
    const float distance = 0.5f * size.z + 1.1f * std::max(0.5f * size.y / tan_v, 0.5f * size.x / tan_h);
    c = camera_look_at(centre + Vec3{0.0f, 0.0f, distance}, centre, vertical_fov_degrees);
    c.description = "automatic view of the scene bounds (from +Z)";
  }
  c.aspect = 0.0f;
  return c;
}

PreviewCamera preview_camera(const scene::Scene& scene, float aspect) {
  for (const scene::Camera& cam : scene.cameras) {
    if (cam.type != scene::CameraType::perspective || !(cam.yfov > 0.0f && cam.yfov < kPi)) continue;
    PreviewCamera c;
    c.position = cam.position;
    c.forward = normalize(cam.forward());
    c.up = normalize(cam.up());
    c.vertical_fov = cam.yfov;
    c.aspect = cam.aspect_ratio;
    c.description = "scene camera '" + cam.name + "'";
    return c;
  }
  return automatic_camera(scene.bounds, kAutoFovDegrees, aspect);
}

Status validate_preview_settings(const PreviewSettings& s) {
  const auto bad = [](const std::string& element, const std::string& what) { return Error{"", element, what}; };
  if (s.width < 64 || s.width > kMaxPreviewSize)
    return bad("width", "must be between 64 and " + std::to_string(kMaxPreviewSize));
  if (s.height != 0 && (s.height < 16 || s.height > kMaxPreviewSize)) {
    return bad("height", "must be 0 (from the camera) or between 16 and " + std::to_string(kMaxPreviewSize));
  }
  if (s.antialias < 1 || s.antialias > 8) return bad("antialias", "must be between 1 and 8");
  if (s.spheres < 0 || s.spheres > kMaxPreviewSpheres)
    return bad("spheres", "must be between 0 and " + std::to_string(kMaxPreviewSpheres));
  if (s.sphere_centres.size() > static_cast<std::size_t>(kMaxPreviewSpheres)) {
    return bad("spheres", "at most " + std::to_string(kMaxPreviewSpheres) + " sphere centres");
  }
  for (const Vec3& c : s.sphere_centres) {
    if (!scene::within_world_limit(c)) return bad("sphere centre", "must be finite and within 1e6 m of the origin");
  }
  if (!(s.sphere_radius >= 0.0f) || !std::isfinite(s.sphere_radius))
    return bad("sphere radius", "must be a finite number >= 0");
  if (!is_finite(s.sphere_albedo) || s.sphere_albedo.x < 0.0f || s.sphere_albedo.y < 0.0f || s.sphere_albedo.z < 0.0f) {
    return bad("sphere albedo", "must be finite and >= 0");
  }
  if (s.closeup_size < 16 || s.closeup_size > 512) return bad("close-up size", "must be between 16 and 512");
  if (s.reference_face_size < 1 || s.reference_face_size > 512)
    return bad("reference face size", "must be between 1 and 512");
  if (s.reference_samples_per_texel < 1 || s.reference_samples_per_texel > 65536) {
    return bad("reference samples", "must be between 1 and 65536");
  }
  if (!(s.exposure > 0.0f) || !std::isfinite(s.exposure))
    return bad("exposure", "must be a finite number > 0 (a multiplier of the automatic exposure)");
  return Ok{};
}

namespace {

// Where one sphere may go: what the spot tests need, shared by every candidate.
struct SpotTest {
  const PathTracer& tracer;
  const PreviewCamera& camera;
  ViewBasis basis;
  float radius = 0.0f;
  std::uint64_t seed = 0;
  RayCounts counts;

  // On screen with its whole disc (and in front of the camera), and not hidden behind geometry.
  bool in_view(const Vec3& p) {
    const Vec3 d = p - camera.position;
    const float depth = dot(d, basis.forward);
    if (!(depth > 2.0f * radius)) return false;
    const float margin = radius / (depth * basis.tan_half);
    const float x = dot(d, basis.right) / (depth * basis.tan_half * basis.aspect);
    const float y = dot(d, basis.up) / (depth * basis.tan_half);
    if (std::fabs(x) > 0.95f - margin / basis.aspect || std::fabs(y) > 0.95f - margin) return false;
    Ray r;
    r.origin = camera.position;
    r.direction = normalize(d);
    r.tfar = std::max(length(d) - 1.01f * radius, 0.0f);
    ++counts.occlusion;
    return !tracer.tracer().occluded(r);
  }

  // Not under the ground: the surface below, if any, is seen from its front (or is double-sided),
  // and no surface above is seen from beneath (the underside of a floor or of terrain). Open
  // air with nothing below is allowed.
  bool above_ground(const Vec3& p) {
    const scene::Scene& scene = tracer.tracer().scene();
    const auto faces = [&](const Vec3& dir, const Hit& hit) {
      const Vec3 n = tracer.tracer().front_normal(hit.mesh, hit.triangle);
      return std::pair<bool, bool>{scene.materials[scene.meshes[hit.mesh].material].double_sided, dot(n, dir) < 0.0f};
    };
    Ray down;
    down.origin = p;
    down.direction = {0.0f, -1.0f, 0.0f};
    ++counts.intersect;
    const Hit below = tracer.tracer().intersect(down);
    if (below.valid()) {
      const auto [below_double, below_front] = faces(down.direction, below);
      if (!below_double && !below_front) return false;
    }
    Ray up = down;
    up.direction = {0.0f, 1.0f, 0.0f};
    ++counts.intersect;
    const Hit above = tracer.tracer().intersect(up);
    if (!above.valid()) return true;
    const auto [above_double, above_front] = faces(up.direction, above);
    // A single-sided surface seen from its back, or one whose front faces up (away from p): p is
    // under it, inside or beneath the ground.
    return above_double || above_front;
  }

  bool free_space(const Vec3& p, std::uint64_t key) {
    const CaptureStats stats = survey_probe(tracer.tracer(), p, 8, kInfinity, key, counts);
    return stats.back_face_ratio() <= kDefaultBackFaceThreshold &&
           std::min(stats.nearest_front, stats.nearest_back) >= kClearance * radius;
  }
};

// Spots seen through the screen column x (normalised device coordinates), a little below the
// middle first: where the camera ray meets the scene, pulled back towards the camera, and above.
std::vector<Vec3> view_candidates(SpotTest& test, float x, float fallback_distance) {
  std::vector<Vec3> out;
  for (const float y : {-0.25f, -0.45f, -0.05f, -0.65f, 0.15f}) {
    Ray r;
    r.origin = test.camera.position;
    r.direction = view_ray(test.basis, x, y);
    ++test.counts.intersect;
    const Hit hit = test.tracer.tracer().intersect(r);
    const float t = hit.valid() ? hit.t : fallback_distance;
    const float along = std::max(t - 2.5f * test.radius, 3.0f * test.radius);
    const Vec3 base = r.origin + r.direction * along;
    for (const float dy : {0.0f, 1.5f, 3.0f, -1.5f}) out.push_back(base + Vec3{0.0f, dy * test.radius, 0.0f});
  }
  return out;
}

}  // namespace

std::vector<Vec3> place_preview_spheres(const PathTracer& tracer, const ProbeWorld& world, const PreviewCamera& camera,
                                        int count, float requested_radius, std::uint64_t seed, float& radius,
                                        float aspect) {
  radius = requested_radius;
  std::vector<Vec3> out;
  if (count <= 0) return out;
  const Aabb region = sphere_region(tracer, world);
  const Vec3 size = region.size();
  const Vec3 centre = (region.min + region.max) * 0.5f;
  // Along the camera's right, level with the ground.
  Vec3 axis = cross(normalize(camera.forward), normalize(camera.up));
  axis.y = 0.0f;
  axis = length(axis) > 1e-3f ? normalize(axis) : Vec3{1.0f, 0.0f, 0.0f};
  const Vec3 depth_axis = normalize(cross(Vec3{0.0f, 1.0f, 0.0f}, axis));
  float lo = kInfinity, hi = -kInfinity;
  for (int k = 0; k < 8; ++k) {
    const Vec3 corner{(k & 1) ? region.max.x : region.min.x, (k & 2) ? region.max.y : region.min.y,
                      (k & 4) ? region.max.z : region.min.z};
    lo = std::min(lo, dot(corner, axis));
    hi = std::max(hi, dot(corner, axis));
  }
  const float span = std::max(hi - lo, 1e-3f);
  const float spacing = 0.8f * span / static_cast<float>(count);
  if (!(radius > 0.0f)) {
    radius = 0.3f * spacing;
    if (size.y > 0.0f) radius = std::min(radius, 0.2f * size.y);
    radius = std::max(radius, 1e-3f);
  }
  // Candidate displacements along the row, smallest first: up and down, then towards and away
  // from the camera.
  std::vector<Vec3> offsets;
  for (const float dz : {0.0f, 2.0f, -2.0f, 4.0f, -4.0f}) {
    for (const float dy : {0.0f, 1.5f, -1.5f, 3.0f, -3.0f, 4.5f, -4.5f, 6.0f}) {
      offsets.push_back(Vec3{0.0f, dy * radius, 0.0f} + depth_axis * (dz * radius));
    }
  }
  std::stable_sort(offsets.begin(), offsets.end(), [](const Vec3& a, const Vec3& b) { return length(a) < length(b); });
  const float y0 = region.min.y + 0.35f * size.y;
  const float view_aspect = aspect > 0.0f ? aspect : (camera.aspect > 0.0f ? camera.aspect : kDefaultAspect);
  SpotTest test{tracer, camera, basis_of(camera, view_aspect), radius, seed, {}};
  const float fallback_distance = std::max(length(centre - camera.position), 4.0f * radius);
  for (int k = 0; k < count; ++k) {
    // Candidates: through the sphere's screen column first, then along the row across the volumes.
    const float x = -0.8f + 1.6f * (static_cast<float>(k) + 0.5f) / static_cast<float>(count);
    std::vector<Vec3> candidates = view_candidates(test, x, fallback_distance);
    const float t = lo + span * (0.1f + 0.8f * (static_cast<float>(k) + 0.5f) / static_cast<float>(count));
    Vec3 base = centre + axis * (t - dot(centre, axis));
    base.y = y0;
    for (const Vec3& o : offsets) candidates.push_back(base + o);
    // Inside the volumes when a spot there is in view; else anywhere in view.
    for (const bool in_volumes : {true, false}) {
      bool placed = false;
      for (std::size_t c = 0; c < candidates.size() && !placed; ++c) {
        const Vec3& p = candidates[c];
        if (in_volumes && !region.contains(p)) continue;
        if (!scene::within_world_limit(p)) continue;
        bool overlaps = false;
        for (const Vec3& q : out) overlaps = overlaps || length(p - q) < 2.2f * radius;
        if (overlaps || !test.in_view(p) || !test.above_ground(p)) continue;
        if (!test.free_space(p, hash_key({seed, kPreviewTag, static_cast<std::uint64_t>(k), c}))) continue;
        out.push_back(p);
        placed = true;
      }
      if (placed) break;
    }
  }
  return out;
}

namespace {

Status validate_camera(const PreviewCamera& camera) {
  if (!scene::within_world_limit(camera.position) || !(length(camera.forward) > 0.0f) ||
      !(length(cross(camera.forward, camera.up)) > 1e-6f) ||
      !(camera.vertical_fov > 0.0f && camera.vertical_fov < kPi)) {
    return Error{"", "camera",
                 "needs a finite position within 1e6 m of the origin, a forward and an up direction that are not "
                 "parallel, and a field of "
                 "view between 0 and 180 degrees"};
  }
  return Ok{};
}

// What every step of a preview reads: the view, the spheres and their light, the probe markers.
struct PreviewScene {
  PreviewScene(const PathTracer& t, const WorldLookup& l, const PreviewCamera& c, const PreviewSettings& s)
      : tracer(t), lookup(l), camera(c), settings(s) {}
  const PathTracer& tracer;
  const WorldLookup& lookup;
  const PreviewCamera& camera;
  const PreviewSettings& settings;
  int width = 0;
  int height = 0;
  ViewBasis basis{};
  std::vector<Vec3> centres;
  float radius = 0.0f;
  std::vector<SphereLight> sphere_light;
  std::vector<ProbeMarker> markers;
};

// The spheres (given, or placed in front of the camera) and their light.
void choose_spheres(PreviewScene& p, const ProbeWorld& world, RayCounts& rays) {
  const PreviewSettings& settings = p.settings;
  p.radius = settings.sphere_radius;
  p.centres = settings.sphere_centres;
  if (p.centres.empty()) {
    p.centres = place_preview_spheres(p.tracer, world, p.camera, settings.spheres, settings.sphere_radius,
                                      settings.seed, p.radius, p.basis.aspect);
  } else if (!(p.radius > 0.0f)) {
    const Vec3 size = sphere_region(p.tracer, world).size();
    p.radius = std::max(0.05f * std::max({size.x, size.y, size.z}), 1e-3f);
  }
  for (std::size_t k = 0; k < p.centres.size(); ++k) {
    const detail::FtzGuard ftz;
    p.sphere_light.push_back(light_sphere(p.tracer, p.lookup, p.centres[k], settings,
                                          hash_key({settings.seed, kPreviewTag, 1, static_cast<std::uint64_t>(k)}),
                                          rays));
  }
}

// Probe markers by screen tile, so that a pixel tests only the markers that may cover it.
constexpr int kTile = 16;
struct MarkerTiles {
  int tiles_x = 0;
  std::vector<std::vector<std::uint32_t>> markers;
  const std::vector<std::uint32_t>& at(int x, int y) const {
    return markers[static_cast<std::size_t>((y / kTile) * tiles_x + x / kTile)];
  }
};

MarkerTiles bin_markers(const PreviewScene& p) {
  MarkerTiles tiles;
  tiles.tiles_x = (p.width + kTile - 1) / kTile;
  const int tiles_x = tiles.tiles_x;
  const int tiles_y = (p.height + kTile - 1) / kTile;
  tiles.markers.resize(static_cast<std::size_t>(tiles_x) * static_cast<std::size_t>(tiles_y));
  for (std::size_t m = 0; m < p.markers.size(); ++m) {
    float px = 0.0f, py = 0.0f, depth = 0.0f;
    int x0 = 0, x1 = tiles_x - 1, y0 = 0, y1 = tiles_y - 1;
    const ProbeMarker& marker = p.markers[m];
    if (project(p.basis, p.camera.position, marker.centre, p.width, p.height, px, py, depth) &&
        depth > 2.0f * marker.radius) {
      const float r_px = 1.5f * marker.radius / (depth * p.basis.tan_half) * 0.5f * static_cast<float>(p.height) + 2.0f;
      x0 = std::max(0, static_cast<int>(std::floor((px - r_px) / kTile)));
      x1 = std::min(tiles_x - 1, static_cast<int>(std::floor((px + r_px) / kTile)));
      y0 = std::max(0, static_cast<int>(std::floor((py - r_px) / kTile)));
      y1 = std::min(tiles_y - 1, static_cast<int>(std::floor((py + r_px) / kTile)));
    } else if (depth < -2.0f * marker.radius) {
      continue;  // well behind the camera
    }
    for (int ty = y0; ty <= y1; ++ty) {
      for (int tx = x0; tx <= x1; ++tx)
        tiles.markers[static_cast<std::size_t>(ty * tiles_x + tx)].push_back(static_cast<std::uint32_t>(m));
    }
  }
  return tiles;
}

// One sample of the main view: the nearest of the scene, the spheres and the markers, lit by
// the probes (the spheres by their one lookup), or the sky.
Vec3 shade_view_sample(const PreviewScene& p, const std::vector<std::uint32_t>& tile, const Vec3& dir,
                       RayCounts& counts) {
  const Tracer& rt = p.tracer.tracer();
  const Vec3& eye = p.camera.position;
  Ray ray;
  ray.origin = eye;
  ray.direction = dir;
  const Hit hit = rt.intersect(ray);
  ++counts.intersect;
  float nearest = hit.valid() ? hit.t : kInfinity;
  int sphere = -1;
  for (std::size_t k = 0; k < p.centres.size(); ++k) {
    float t = 0.0f;
    if (hit_sphere(eye, dir, p.centres[k], p.radius, t) && t < nearest) {
      nearest = t;
      sphere = static_cast<int>(k);
    }
  }
  int marker = -1;
  for (const std::uint32_t m : tile) {
    float t = 0.0f;
    if (hit_sphere(eye, dir, p.markers[m].centre, p.markers[m].radius, t) && t < nearest) {
      nearest = t;
      marker = static_cast<int>(m);
      sphere = -1;
    }
  }
  Vec3 colour;
  if (marker >= 0) {
    const ProbeMarker& pm = p.markers[static_cast<std::size_t>(marker)];
    const Vec3 n = normalize(eye + dir * nearest - pm.centre);
    colour = max(eval_irradiance(pm.sh, n), Vec3{}) * (1.0f / kPi);
    if (!pm.valid)
      colour = mul(colour, Vec3{1.0f, 0.15f, 0.15f}) + Vec3{0.6f, 0.0f, 0.0f} * (bake::luminance(colour) + 0.05f);
  } else if (sphere >= 0) {
    const std::size_t k = static_cast<std::size_t>(sphere);
    const Vec3 n = normalize(eye + dir * nearest - p.centres[k]);
    colour = mul(p.settings.sphere_albedo, max(eval_irradiance(p.sphere_light[k].world_sh, n), Vec3{})) * (1.0f / kPi);
  } else if (hit.valid()) {
    const SurfaceInteraction si = rt.interaction(dir, hit);
    if (!si.back_face_black) {
      const Vec3 e = max(eval_irradiance(p.lookup.sample_sh(si.position), si.shading_normal), Vec3{});
      colour = mul(si.albedo, e) * (1.0f / kPi) + si.emission;
    }
  } else {
    colour = p.tracer.sky().radiance(dir);
  }
  return colour;
}

// The main view, scene-referred RGB, rows in parallel, aa x aa samples a pixel.
std::vector<float> render_view(const PreviewScene& p, RayCounts& rays) {
  const MarkerTiles tiles = bin_markers(p);
  const int width = p.width, height = p.height, aa = p.settings.antialias;
  std::vector<float> view(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3, 0.0f);
  std::vector<RayCounts> row_rays(static_cast<std::size_t>(height));
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& range) {
    const detail::FtzGuard ftz;
    for (int y = range.begin(); y != range.end(); ++y) {
      RayCounts& counts = row_rays[static_cast<std::size_t>(y)];
      for (int x = 0; x < width; ++x) {
        Vec3 sum{};
        for (int sy = 0; sy < aa; ++sy) {
          for (int sx = 0; sx < aa; ++sx) {
            const float fx = (static_cast<float>(x) + (static_cast<float>(sx) + 0.5f) / static_cast<float>(aa)) /
                             static_cast<float>(width);
            const float fy = (static_cast<float>(y) + (static_cast<float>(sy) + 0.5f) / static_cast<float>(aa)) /
                             static_cast<float>(height);
            sum += shade_view_sample(p, tiles.at(x, y), view_ray(p.basis, 2.0f * fx - 1.0f, 1.0f - 2.0f * fy), counts);
          }
        }
        const std::size_t i =
            (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3;
        const Vec3 mean = sum * (1.0f / static_cast<float>(aa * aa));
        view[i] = mean.x;
        view[i + 1] = mean.y;
        view[i + 2] = mean.z;
      }
    }
  });
  for (const RayCounts& r : row_rays) rays += r;
  return view;
}

// Where everything goes in the picture: the title line, the main view, then a column of three
// close-ups per sphere with its errors under it, then the footer.
struct PanelLayout {
  int width = 0;
  int scale = 1;
  int line = 0;
  int small_line = 0;
  int label_w = 0;
  int columns = 0;
  int column_w = 0;
  int closeup = 0;
  int title_h = 0;
  int panel_y = 0;
  int header_h = 0;
  int row_h = 0;
  int rows_h = 0;
  int total_h = 0;
  int rows_y() const { return panel_y + header_h; }
  int errors_y() const { return rows_y() + 3 * row_h; }
};

PanelLayout panel_layout(int width, int height, int columns, int closeup_size) {
  PanelLayout l;
  l.width = width;
  l.scale = width >= 720 ? 2 : 1;
  l.line = detail::text_height(l.scale) + 8 * l.scale / 2 + 4;
  l.small_line = detail::text_height(1) + 6;
  l.label_w = detail::text_width("PATH TRACED", l.scale) + 12 * l.scale;
  l.columns = columns;
  l.column_w = columns > 0 ? (width - l.label_w) / columns : 0;
  l.closeup = columns > 0 ? std::clamp(std::min(closeup_size, l.column_w - 6 * l.scale), 8, 512) : 0;
  l.title_h = l.line;
  l.panel_y = l.title_h + height;
  l.header_h = columns > 0 ? l.line : 0;
  l.row_h = l.closeup + 6 * l.scale;
  l.rows_h = columns > 0 ? 3 * l.row_h + 2 * l.line : 0;
  const int footer_h = 2 * l.small_line + 4;
  l.total_h = l.panel_y + l.header_h + l.rows_h + footer_h;
  return l;
}

// A sphere's three shadings (probes, exact L2, path traced) over the hemisphere the camera
// sees, with each pixel's coverage of the disc.
struct Closeup {
  std::vector<Vec3> shades[3];
  std::vector<float> coverage;
};

Closeup shade_closeup(const PreviewScene& p, std::size_t k, int closeup) {
  const Vec3 v = normalize(p.centres[k] - p.camera.position);
  const Vec3 r_axis =
      length(cross(v, p.camera.up)) > 1e-4f ? normalize(cross(v, p.camera.up)) : normalize(cross(v, Vec3{1, 0, 0}));
  const Vec3 u_axis = cross(r_axis, v);
  const SphereLight& sl = p.sphere_light[k];
  const Vec3& albedo = p.settings.sphere_albedo;
  const std::size_t pixels = static_cast<std::size_t>(closeup) * static_cast<std::size_t>(closeup);
  Closeup cu;
  for (auto& sh : cu.shades) sh.assign(pixels, Vec3{});
  cu.coverage.assign(pixels, 0.0f);
  tbb::parallel_for(tbb::blocked_range<int>(0, closeup), [&](const tbb::blocked_range<int>& range) {
    for (int y = range.begin(); y != range.end(); ++y) {
      for (int x = 0; x < closeup; ++x) {
        const float cx = 2.0f * (static_cast<float>(x) + 0.5f) / static_cast<float>(closeup) - 1.0f;
        const float cy = 1.0f - 2.0f * (static_cast<float>(y) + 0.5f) / static_cast<float>(closeup);
        int inside = 0;
        for (int q = 0; q < 4; ++q) {
          const float qx = cx + (static_cast<float>(q % 2) - 0.5f) / static_cast<float>(closeup);
          const float qy = cy + (static_cast<float>(q / 2) - 0.5f) / static_cast<float>(closeup);
          inside += qx * qx + qy * qy <= 1.0f ? 1 : 0;
        }
        const std::size_t i =
            static_cast<std::size_t>(y) * static_cast<std::size_t>(closeup) + static_cast<std::size_t>(x);
        cu.coverage[i] = static_cast<float>(inside) * 0.25f;
        if (inside == 0) continue;
        // The normal at the pixel centre, pulled onto the disc for edge pixels.
        float rr = cx * cx + cy * cy;
        float sx = cx, sy = cy;
        if (rr > 0.999f) {
          const float f = std::sqrt(0.999f / rr);
          sx *= f;
          sy *= f;
          rr = 0.999f;
        }
        const Vec3 n = normalize(r_axis * sx + u_axis * sy - v * std::sqrt(1.0f - rr));
        const float inv_pi = 1.0f / kPi;
        cu.shades[0][i] = mul(albedo, max(eval_irradiance(sl.world_sh, n), Vec3{})) * inv_pi;
        cu.shades[1][i] = mul(albedo, max(eval_irradiance(sl.exact_sh, n), Vec3{})) * inv_pi;
        cu.shades[2][i] = mul(albedo, true_irradiance(sl, n)) * inv_pi;
      }
    }
  });
  return cu;
}

// The errors of the probe and exact-L2 shadings over the fully covered pixels, relative to
// max(truth, 5 % of the sphere's mean); the path-traced luminance is added to the meter.
void closeup_errors(const Closeup& cu, PreviewSphere& ps, double& metered, std::size_t& metered_pixels) {
  double mean_true = 0.0;
  std::size_t full = 0;
  for (std::size_t i = 0; i < cu.coverage.size(); ++i) {
    if (cu.coverage[i] < 1.0f) continue;
    mean_true += static_cast<double>(bake::luminance(cu.shades[2][i]));
    ++full;
  }
  if (full == 0) return;
  metered += mean_true;
  metered_pixels += full;
  mean_true /= static_cast<double>(full);
  const double d_floor = 0.05 * mean_true;
  double e_probe = 0.0, e_l2 = 0.0;
  for (std::size_t i = 0; i < cu.coverage.size(); ++i) {
    if (cu.coverage[i] < 1.0f) continue;
    const auto truth = static_cast<double>(bake::luminance(cu.shades[2][i]));
    double d = std::max(truth, d_floor);
    if (!(d > 0.0)) d = 1.0;
    e_probe += std::fabs(static_cast<double>(bake::luminance(cu.shades[0][i])) - truth) / d;
    e_l2 += std::fabs(static_cast<double>(bake::luminance(cu.shades[1][i])) - truth) / d;
  }
  ps.probe_error = static_cast<float>(e_probe / static_cast<double>(full));
  ps.exact_l2_error = static_cast<float>(e_l2 / static_cast<double>(full));
}

PreviewSphere sphere_record(const PreviewScene& p, std::size_t k, const PanelLayout& l) {
  PreviewSphere ps;
  ps.centre = p.centres[k];
  ps.radius = p.radius;
  const int col_x = l.label_w + static_cast<int>(k) * l.column_w + (l.column_w - l.closeup) / 2;
  ps.probes = {col_x, l.rows_y() + 3 * l.scale, l.closeup, l.closeup};
  ps.exact_l2 = {col_x, l.rows_y() + l.row_h + 3 * l.scale, l.closeup, l.closeup};
  ps.path_traced = {col_x, l.rows_y() + 2 * l.row_h + 3 * l.scale, l.closeup, l.closeup};
  return ps;
}

// The automatic exposure: the path-traced spheres at a bright mid-grey when there are any (they
// are the truth, and a dark or empty background cannot throw them off), else the log-average of
// the lit part of the main view.
float automatic_exposure(const std::vector<float>& view, double metered, std::size_t metered_pixels) {
  double average = 0.0;
  if (metered_pixels > 0) {
    average = metered / static_cast<double>(metered_pixels) / static_cast<double>(kSphereKey);
  } else {
    std::vector<float> lit;
    for (std::size_t i = 0; i < view.size(); i += 3) {
      if (bake::luminance({view[i], view[i + 1], view[i + 2]}) > 0.0f)
        lit.insert(lit.end(), {view[i], view[i + 1], view[i + 2]});
    }
    average = lit.empty() ? 0.0 : static_cast<double>(log_average_luminance(lit)) / static_cast<double>(kExposureKey);
  }
  return average > 1e-12 && std::isfinite(average) ? static_cast<float>(1.0 / average) : 1.0f;
}

// What the picture is shown at: the user's multiplier of the automatic exposure.
float choose_exposure(float multiplier, const std::vector<float>& view, double metered, std::size_t metered_pixels) {
  return multiplier * automatic_exposure(view, metered, metered_pixels);
}

// Title and main view.
void draw_view(io::ImageRgb8& image, const PanelLayout& l, const std::vector<float>& view, int height, float exposure,
               const TonemapSettings& tonemap) {
  const int width = l.width;
  draw_label(image, 6 * l.scale, (l.line - detail::text_height(l.scale)) / 2,
             width >= 640 ? "PROBEKIT PREVIEW: SURFACES AND SPHERES LIT BY THE PROBE WORLD" : "PROBE LIGHTING PREVIEW",
             kText, l.scale);
  std::vector<std::uint32_t> packed(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  tonemap_to_srgb8(view, exposure, tonemap, packed);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      put_packed(image, x, l.title_h + y,
                 packed[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)]);
    }
  }
}

// The sphere's number beside it in the main view, when it is on screen.
void mark_sphere_on_screen(io::ImageRgb8& image, const PreviewScene& p, const PanelLayout& l, std::size_t k,
                           PreviewSphere& ps) {
  float px = 0.0f, py = 0.0f, depth = 0.0f;
  if (!project(p.basis, p.camera.position, p.centres[k], p.width, p.height, px, py, depth) || !(px >= 0.0f) ||
      !(py >= 0.0f) || !(px < static_cast<float>(p.width)) || !(py < static_cast<float>(p.height))) {
    return;
  }
  ps.on_screen = true;
  ps.screen_x = static_cast<int>(px);
  ps.screen_y = l.title_h + static_cast<int>(py);
  const float r_px = p.radius / (depth * p.basis.tan_half) * 0.5f * static_cast<float>(p.height);
  draw_label(image, static_cast<int>(px + 0.75f * r_px) + 2,
             l.title_h + static_cast<int>(py - r_px) - detail::text_height(l.scale), std::to_string(k + 1), kText,
             l.scale);
}

// A sphere's three close-ups, blended over their background by coverage.
void draw_closeups(io::ImageRgb8& image, const PanelLayout& l, const Closeup& cu, const PreviewSphere& ps,
                   float exposure, const TonemapSettings& tonemap) {
  const int closeup = l.closeup;
  const PreviewRect rects[3] = {ps.probes, ps.exact_l2, ps.path_traced};
  for (int r = 0; r < 3; ++r) {
    detail::fill_rect(image, rects[r].x, rects[r].y, closeup, closeup, kCloseupBackground);
    for (int y = 0; y < closeup; ++y) {
      for (int x = 0; x < closeup; ++x) {
        const std::size_t i =
            static_cast<std::size_t>(y) * static_cast<std::size_t>(closeup) + static_cast<std::size_t>(x);
        if (cu.coverage[i] <= 0.0f) continue;
        const std::uint32_t c = packed_srgb(cu.shades[r][i], exposure, tonemap);
        const std::size_t o = (static_cast<std::size_t>(rects[r].y + y) * static_cast<std::size_t>(l.width) +
                               static_cast<std::size_t>(rects[r].x + x)) *
                              3;
        const float a = cu.coverage[i];
        const std::uint8_t rgb[3] = {static_cast<std::uint8_t>(c & 0xFFu), static_cast<std::uint8_t>((c >> 8u) & 0xFFu),
                                     static_cast<std::uint8_t>((c >> 16u) & 0xFFu)};
        for (std::size_t ch = 0; ch < 3; ++ch) {
          image.pixels[o + ch] = static_cast<std::uint8_t>(
              std::lround(a * static_cast<float>(rgb[ch]) + (1.0f - a) * static_cast<float>(image.pixels[o + ch])));
        }
      }
    }
  }
}

// The sphere's number over its column and its two errors under it.
void draw_sphere_numbers(io::ImageRgb8& image, const PanelLayout& l, std::size_t k, const PreviewSphere& ps) {
  const int scale = l.scale;
  const int text_y = (l.line - detail::text_height(scale)) / 2;
  const std::string number = std::to_string(k + 1);
  draw_label(image, ps.probes.x + (l.closeup - detail::text_width(number, scale)) / 2, l.panel_y + text_y, number,
             kText, scale);
  const std::string pe = percent_text(ps.probe_error);
  const std::string le = percent_text(ps.exact_l2_error);
  draw_label(image, ps.probes.x + (l.closeup - detail::text_width(pe, scale)) / 2, l.errors_y() + text_y, pe, kText,
             scale);
  draw_label(image, ps.probes.x + (l.closeup - detail::text_width(le, scale)) / 2, l.errors_y() + l.line + text_y, le,
             kDimText, scale);
}

void draw_row_labels(io::ImageRgb8& image, const PanelLayout& l) {
  if (l.columns == 0) return;
  const int scale = l.scale;
  const char* labels[3] = {"PROBES", "EXACT L2", "PATH TRACED"};
  for (int r = 0; r < 3; ++r) {
    draw_label(image, 6 * scale, l.rows_y() + r * l.row_h + (l.row_h - detail::text_height(scale)) / 2, labels[r],
               kText, scale);
  }
  const int text_y = (l.line - detail::text_height(scale)) / 2;
  draw_label(image, 6 * scale, l.panel_y + text_y, "SPHERE", kDimText, scale);
  draw_label(image, 6 * scale, l.errors_y() + text_y, "PROBE ERR", kText, scale);
  draw_label(image, 6 * scale, l.errors_y() + l.line + text_y, "L2 ERR", kDimText, scale);
}

// Footer: how to read the picture.
void draw_footer(io::ImageRgb8& image, const PanelLayout& l, float exposure, const TonemapSettings& tonemap) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "EXPOSURE %.3g, TONE MAP %s. SPHERES: ONE PROBE LOOKUP AT THE CENTRE; EXACT L2 AND PATH TRACED:",
                static_cast<double>(exposure), std::string(to_string(tonemap.op)).c_str());
  const int fy = l.panel_y + l.header_h + l.rows_h + 4;
  draw_label(image, 6, fy, buf, kDimText, 1);
  draw_label(
      image, 6, fy + l.small_line,
      "THE LIGHT AT THE SAME CENTRE. ERRORS: MEAN RELATIVE LUMINANCE ERROR AGAINST PATH TRACED, OVER THE SPHERE.",
      kDimText, 1);
}

int preview_height(const PreviewCamera& camera, const PreviewSettings& settings) {
  const float aspect = camera.aspect > 0.0f ? camera.aspect : kDefaultAspect;
  return settings.height > 0 ? settings.height
                             : std::clamp(static_cast<int>(std::lround(static_cast<float>(settings.width) / aspect)),
                                          16, kMaxPreviewSize);
}

}  // namespace

Result<PreviewResult> render_preview(const PathTracer& tracer, const ProbeWorld& world, const PreviewCamera& camera,
                                     const PreviewSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  if (Status s = validate_preview_settings(settings); !s.ok()) return s.error();
  if (Status s = validate_world(world); !s.ok()) return s.error();
  if (Status s = validate_camera(camera); !s.ok()) return s.error();
  PreviewResult result;
  result.camera = camera;
  const WorldLookup lookup(world);
  PreviewScene p(tracer, lookup, camera, settings);
  p.width = settings.width;
  p.height = preview_height(camera, settings);
  p.basis = basis_of(camera, static_cast<float>(p.width) / static_cast<float>(p.height));
  choose_spheres(p, world, result.rays);
  if (settings.draw_probes) p.markers = probe_markers(world);
  const std::vector<float> view = render_view(p, result.rays);

  const PanelLayout layout = panel_layout(p.width, p.height, static_cast<int>(p.centres.size()), settings.closeup_size);
  io::ImageRgb8 image(p.width, layout.total_h);
  detail::fill_rect(image, 0, 0, p.width, layout.total_h, kPanel);
  result.view = {0, layout.title_h, p.width, p.height};
  std::vector<Closeup> closeups;
  double metered = 0.0;  // the path-traced spheres' luminance, for the exposure
  std::size_t metered_pixels = 0;
  for (std::size_t k = 0; k < p.centres.size(); ++k) {
    closeups.push_back(shade_closeup(p, k, layout.closeup));
    result.spheres.push_back(sphere_record(p, k, layout));
    closeup_errors(closeups.back(), result.spheres.back(), metered, metered_pixels);
  }
  result.exposure = choose_exposure(settings.exposure, view, metered, metered_pixels);

  draw_view(image, layout, view, p.height, result.exposure, settings.tonemap);
  for (std::size_t k = 0; k < p.centres.size(); ++k) {
    mark_sphere_on_screen(image, p, layout, k, result.spheres[k]);
    draw_closeups(image, layout, closeups[k], result.spheres[k], result.exposure, settings.tonemap);
    draw_sphere_numbers(image, layout, k, result.spheres[k]);
  }
  draw_row_labels(image, layout);
  draw_footer(image, layout, result.exposure, settings.tonemap);
  // A ray the tracer refused (a point out of its range) leaves a wrong picture: refuse it.
  if (auto error = tracer.tracer().first_error()) return *error;
  result.image = std::move(image);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace probekit::bake
