// View and reverse-Z projection matrices (infinite or finite far plane), and the cameras a
// scene is drawn from: its glTF cameras or an orbit camera that frames its bounds.
#include "probekit/render/camera.h"

#include <algorithm>
#include <cmath>

namespace probekit::render {

Mat4 operator*(const Mat4& a, const Mat4& b) {
  Mat4 out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      float sum = 0.0f;
      for (int k = 0; k < 4; ++k) sum += a.at(r, k) * b.at(k, c);
      out.at(r, c) = sum;
    }
  }
  return out;
}

std::array<float, 4> transform_point(const Mat4& m, const Vec3& p) {
  std::array<float, 4> out{};
  for (int r = 0; r < 4; ++r) {
    out[static_cast<std::size_t>(r)] = m.at(r, 0) * p.x + m.at(r, 1) * p.y + m.at(r, 2) * p.z + m.at(r, 3);
  }
  return out;
}

Mat4 CameraView::view_from_world() const {
  // The inverse of [R | t] is [R^T | -R^T t].
  Mat4 v;
  for (int r = 0; r < 3; ++r) {
    const Vec3 axis = orientation.column(r);
    v.at(r, 0) = axis.x;
    v.at(r, 1) = axis.y;
    v.at(r, 2) = axis.z;
    v.at(r, 3) = -dot(axis, position);
  }
  return v;
}

Mat4 CameraView::clip_from_view(float aspect) const {
  Mat4 p;
  p.m.fill(0.0f);
  const bool finite_far = std::isfinite(zfar);
  if (type == ProjectionType::perspective) {
    const float f = 1.0f / std::tan(0.5f * yfov);
    p.at(0, 0) = f / aspect;
    p.at(1, 1) = f;
    p.at(3, 2) = -1.0f;  // w = -z_view
    // depth = z_clip / w: 1 at the near plane, 0 at the far plane (or at infinity).
    p.at(2, 2) = finite_far ? znear / (zfar - znear) : 0.0f;
    p.at(2, 3) = finite_far ? znear * zfar / (zfar - znear) : znear;
  } else {
    const float far = finite_far ? zfar : znear + 1e6f;
    p.at(0, 0) = 1.0f / xmag;
    p.at(1, 1) = 1.0f / ymag;
    p.at(2, 2) = 1.0f / (far - znear);
    p.at(2, 3) = far / (far - znear);
    p.at(3, 3) = 1.0f;
  }
  return p;
}

CameraView camera_from_gltf(const scene::Camera& camera, const Aabb& scene_bounds) {
  CameraView v;
  v.position = camera.position;
  v.orientation = camera.orientation;
  v.znear = camera.znear > 0.0f ? camera.znear : 0.01f;
  v.zfar = camera.zfar;
  if (camera.type == scene::CameraType::perspective) {
    v.type = ProjectionType::perspective;
    v.yfov = camera.yfov;
  } else {
    v.type = ProjectionType::orthographic;
    v.xmag = camera.xmag;
    v.ymag = camera.ymag;
    if (!std::isfinite(v.zfar)) {
      const Vec3 c = (scene_bounds.min + scene_bounds.max) * 0.5f;
      v.zfar = length(c - camera.position) + length(scene_bounds.size()) + v.znear;
    }
  }
  return v;
}

CameraView orbit_camera_framing(const Aabb& bounds, float aspect, const OrbitSettings& orbit) {
  const Vec3 centre = (bounds.min + bounds.max) * 0.5f;
  const float radius = std::max(0.5f * length(bounds.size()), 1e-3f);
  const float half_y = 0.5f * orbit.yfov;
  const float half_x = std::atan(std::tan(half_y) * aspect);
  const float distance = 1.05f * radius / std::sin(std::min(half_x, half_y));
  const Vec3 back{std::sin(orbit.azimuth) * std::cos(orbit.elevation), std::sin(orbit.elevation),
                  std::cos(orbit.azimuth) * std::cos(orbit.elevation)};
  const Vec3 right = normalize(cross(Vec3{0.0f, 1.0f, 0.0f}, back));
  const Vec3 up = cross(back, right);
  CameraView v;
  v.position = centre + back * distance;
  v.orientation = Mat3::from_columns(right, up, back);
  v.yfov = orbit.yfov;
  v.znear = std::max(distance - 1.5f * radius, 1e-3f * distance);
  v.zfar = distance + 1.5f * radius;
  return v;
}

Result<CameraView> choose_camera(const scene::Scene& scene, CameraChoice choice, float aspect,
                                 const OrbitSettings& orbit) {
  if (choice == CameraChoice::gltf && scene.cameras.empty()) {
    return Error{scene.source, "cameras", "the scene has no camera to draw from", ErrorKind::invalid_argument};
  }
  if (choice != CameraChoice::orbit && !scene.cameras.empty()) {
    return camera_from_gltf(scene.cameras.front(), scene.bounds);
  }
  return orbit_camera_framing(scene.bounds, aspect, orbit);
}

}  // namespace probekit::render
