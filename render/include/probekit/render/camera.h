// Cameras for the renderer: a view (position and orientation in the glTF frame, looking down
// its -Z with +Y up) and a projection, turned into the matrices the shaders use.
//
// Depth is reverse-Z in [0, 1] (glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE), 1 at the near
// plane, 0 at the far plane or at infinity, compared with GL_GREATER into a float depth
// target): float depth then keeps its precision far away, which a kilometres-long track needs.
// Matrices are column-major (m[4 * column + row]) and multiply column vectors, as GLSL's mat4.
#pragma once

#include <array>
#include <limits>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/core/math.h"
#include "probekit/runtime/world/volume.h"
#include "probekit/scene/scene.h"

namespace probekit::render {

struct Mat4 {
  std::array<float, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  float& at(int row, int column) { return m[static_cast<std::size_t>(4 * column + row)]; }
  float at(int row, int column) const { return m[static_cast<std::size_t>(4 * column + row)]; }
};
Mat4 operator*(const Mat4& a, const Mat4& b);
// (x, y, z, w) = M (p, 1).
std::array<float, 4> transform_point(const Mat4& m, const Vec3& p);

enum class ProjectionType { perspective, orthographic };

struct CameraView {
  Vec3 position{};
  Mat3 orientation{};  // columns: right, up, back (+Z); the camera looks down -Z
  ProjectionType type = ProjectionType::perspective;
  float yfov = 0.8f;               // perspective: vertical field of view, radians
  float xmag = 1.0f, ymag = 1.0f;  // orthographic: half width and half height, metres
  float znear = 0.1f;
  float zfar = std::numeric_limits<float>::infinity();  // infinite only for perspective

  Mat4 view_from_world() const;
  Mat4 clip_from_view(float aspect) const;  // aspect = width / height of the viewport
  Mat4 clip_from_world(float aspect) const { return clip_from_view(aspect) * view_from_world(); }
};

// The glTF camera as placed in the scene (an orthographic camera without zfar gets the far
// plane of the scene's bounds).
CameraView camera_from_gltf(const scene::Camera& camera, const Aabb& scene_bounds);

// A perspective camera looking at the centre of the bounds from the given direction (azimuth
// around +Y from +Z, elevation above the horizon, radians), far enough back that the bounding
// sphere fits the smaller field of view with a margin of 5%.
struct OrbitSettings {
  float yfov = 0.7f;
  float azimuth = 0.6f;
  float elevation = 0.45f;
};
CameraView orbit_camera_framing(const Aabb& bounds, float aspect, const OrbitSettings& orbit = {});

enum class CameraChoice { automatic, gltf, orbit };  // automatic: the first glTF camera, else orbit
// The camera a scene is drawn from. Errors: invalid_argument when `gltf` is asked of a scene
// without cameras (naming the scene's file).
Result<CameraView> choose_camera(const scene::Scene& scene, CameraChoice choice, float aspect,
                                 const OrbitSettings& orbit = {});

}  // namespace probekit::render
