// A preview picture of a baked world, so a person sees at a glance whether the probes light the
// scene right: the scene ray-cast from a camera and shaded with the world's probe lighting, with
// a row of spheres (dynamic objects) in it, and below, each sphere three times side by side:
// lit by the probes, lit by the exact L2 projection of the light at its centre, and path traced.
//
// Main view: one primary ray per subpixel (antialias^2 per pixel, box-filtered). A scene hit is
// shaded as a Lambertian surface lit by the world: albedo / pi * max(0, E(p, n)) + emission, with
// E the irradiance of WorldLookup::sample_sh(p) at the shading normal n (world/lookup.h) - the
// lighting a dynamic object at p would receive, which makes leaks through walls, dark corners
// and misplaced or invalid probes visible on every surface. A ray that leaves the scene shows the
// sky; the back of a single-sided surface is black (what the baker sees inside geometry).
// The spheres are dynamic objects as a game lights them: one SH lookup at the sphere's centre,
// evaluated per pixel at the sphere's normal. They cast no shadows and do not light the scene.
// With draw_probes, every probe is drawn as a small sphere shaded with its own irradiance
// (RTXGI's probe visualisation), invalid probes tinted red.
//
// Close-ups (one column per sphere, as seen from the camera): PROBES, the sphere as in the main
// view; EXACT L2, the irradiance of the exact L2 projection of the radiance at the centre; PATH
// TRACED, the true irradiance at the centre for every normal: a path-traced radiance cube at the
// centre (env_map.h's capture, reference_face_size, reference_samples_per_texel) convolved with
// the clamped cosine over every texel (exact to the cube's resolution), plus the punctual
// lights' direct light with shadow rays (include_direct, as the bake). All three show the light
// at the centre only, so the differences are the world's (interpolation, leaks) and L2's
// (truncation); the errors under each column are the mean relative luminance error over the
// sphere's visible pixels.
//
// Display: one exposure for the whole picture, tone mapped with runtime/tonemap.h (ACES fit by
// default) to 8-bit sRGB. Automatic exposure meters the path-traced spheres (their mean luminance
// lands at 0.45: the truth, which a black background or a bright lamp in view cannot throw off),
// or without spheres the log-average of the lit pixels of the main view (at 0.18); the exposure
// setting multiplies it. Labels use a built-in bitmap font.
//
// Determinism: random numbers keyed by (seed, sphere); rows run in parallel (oneTBB) with
// per-pixel results, so the picture is the same for any thread count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "probekit/bake/path_tracer.h"
#include "probekit/hdr/tonemap.h"
#include "probekit/io/png.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/world/probe_world.h"
#include "probekit/scene/scene.h"

namespace probekit::bake {

inline constexpr int kMaxPreviewSize = 8192;
inline constexpr int kMaxPreviewSpheres = 16;

// A pinhole camera: position, unit forward and up (perpendicular), vertical field of view.
struct PreviewCamera {
  Vec3 position{};
  Vec3 forward{0.0f, 0.0f, -1.0f};
  Vec3 up{0.0f, 1.0f, 0.0f};
  float vertical_fov = 0.8f;  // radians, in (0, pi)
  float aspect = 0.0f;        // width / height the camera asks for; 0: none (the settings decide)
  std::string description;    // where the camera came from, for messages
};

// A camera at position looking at target (distinct points) with +Y up (or +Z when looking
// straight up or down).
PreviewCamera camera_look_at(const Vec3& position, const Vec3& target, float vertical_fov_degrees);

// A view of a box from in front (+Z side, looking down -Z), far enough back that the whole box
// fits the field of view; raised 30 degrees when the box is flat (height below a quarter of its
// width), as a landscape is best seen from above.
PreviewCamera automatic_camera(const Aabb& bounds, float vertical_fov_degrees, float aspect);

// The scene's first perspective camera, else automatic_camera of the scene's bounds.
PreviewCamera preview_camera(const scene::Scene& scene, float aspect);

struct PreviewSettings {
  int width = 960;                   // main view and picture width, 64..kMaxPreviewSize
  int height = 0;                    // main view height; 0: width / aspect (the camera's, else 4:3)
  int antialias = 2;                 // subpixels per pixel side, 1..8
  int spheres = 5;                   // automatic placement, 0..kMaxPreviewSpheres (ignored with sphere_centres)
  std::vector<Vec3> sphere_centres;  // explicit centres (at most kMaxPreviewSpheres)
  float sphere_radius = 0.0f;        // metres; 0: automatic
  Vec3 sphere_albedo{0.8f, 0.8f, 0.8f};
  int closeup_size = 112;                // largest close-up edge, pixels, 16..512
  int reference_face_size = 32;          // path-traced cube at each sphere centre, 1..512
  int reference_samples_per_texel = 16;  // 1..65536
  bool include_direct = true;            // the punctual lights' direct light in the references (as the bake)
  bool draw_probes = false;              // the probes as small spheres (see above)
  float exposure = 1.0f;                 // > 0: multiplies the automatic exposure (2: one stop brighter)
  TonemapSettings tonemap;
  std::uint64_t seed = 1;
};

// Checks the ranges above; the Error names the setting.
Status validate_preview_settings(const PreviewSettings& settings);

struct PreviewRect {
  int x = 0, y = 0, width = 0, height = 0;
  bool contains(int px, int py) const { return px >= x && py >= y && px < x + width && py < y + height; }
};

struct PreviewSphere {
  Vec3 centre{};
  float radius = 0.0f;
  bool on_screen = false;                     // the centre projects into the main view, in front of the camera
  int screen_x = 0, screen_y = 0;             // the centre's pixel in the picture (when on_screen)
  PreviewRect probes, exact_l2, path_traced;  // its three close-ups in the picture
  float probe_error = 0.0f;                   // mean relative luminance error of the probe-lit sphere vs path traced
  float exact_l2_error = 0.0f;                // the same for the exact L2 sphere
};

struct PreviewResult {
  io::ImageRgb8 image;
  PreviewCamera camera;
  PreviewRect view;  // the main view in the picture
  std::vector<PreviewSphere> spheres;
  float exposure = 1.0f;
  RayCounts rays;
  double seconds = 0.0;
};

// Sphere centres for the automatic row, each in view of the camera (its whole disc on screen, not
// hidden behind geometry), in free space (not inside geometry, clearance of 1.5 radii from every
// surface) and not under the ground (the surface below, if any, seen from its front; none seen
// from beneath above it). Sphere k is looked for first through the screen column k of count (10 % to 90 % of the
// width), where the camera ray below the middle meets the scene, pulled back towards the camera;
// then along a row across the volumes' inner boxes (the scene bounds without volumes) at 35 % of
// their height along the camera's right. Spots inside the volumes are preferred; a sphere that
// finds no spot is left out. radius receives the radius used (requested_radius when > 0). aspect
// is the picture's width over height (0: the camera's, else 4:3).
std::vector<Vec3> place_preview_spheres(const PathTracer& tracer, const ProbeWorld& world, const PreviewCamera& camera,
                                        int count, float requested_radius, std::uint64_t seed, float& radius,
                                        float aspect = 0.0f);

// Renders the picture. The world must pass validate_world. Errors: bad settings or world.
Result<PreviewResult> render_preview(const PathTracer& tracer, const ProbeWorld& world, const PreviewCamera& camera,
                                     const PreviewSettings& settings);

}  // namespace probekit::bake
