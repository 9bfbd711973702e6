// Camera matrices: the view puts the camera at the origin looking down -Z, reverse-Z depth is
// 1 at the near plane and 0 at the far plane (or at infinity), and the orbit camera keeps every
// corner of the bounds inside the viewport.
#include "probekit/render/camera.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace probekit::render {
namespace {

float depth_at(const CameraView& c, float distance) {
  const Vec3 p = c.position + c.orientation.column(2) * -distance;  // straight ahead
  const auto clip = transform_point(c.clip_from_world(1.5f), p);
  return clip[2] / clip[3];
}

TEST(Camera, ReverseZDepthIsOneAtNearAndZeroAtFar) {
  CameraView c;
  c.position = {1.0f, 2.0f, 3.0f};
  c.znear = 0.5f;
  c.zfar = 100.0f;
  EXPECT_NEAR(depth_at(c, 0.5f), 1.0f, 1e-6f);
  EXPECT_NEAR(depth_at(c, 100.0f), 0.0f, 1e-5f);
  EXPECT_GT(depth_at(c, 10.0f), depth_at(c, 20.0f));  // nearer is larger (GL_GREATER)
  c.zfar = std::numeric_limits<float>::infinity();
  EXPECT_NEAR(depth_at(c, 0.5f), 1.0f, 1e-6f);
  EXPECT_NEAR(depth_at(c, 5e4f), 1e-5f, 1e-7f);  // znear / distance
  c.type = ProjectionType::orthographic;
  c.zfar = 10.5f;
  EXPECT_NEAR(depth_at(c, 0.5f), 1.0f, 1e-6f);
  EXPECT_NEAR(depth_at(c, 10.5f), 0.0f, 1e-6f);
}

TEST(Camera, ViewMatrixMovesTheCameraToTheOrigin) {
  CameraView c;
  c.position = {4.0f, -1.0f, 2.0f};
  const float s = std::sqrt(0.5f);
  c.orientation = Mat3::from_columns({s, 0.0f, -s}, {0.0f, 1.0f, 0.0f}, {s, 0.0f, s});
  const auto at_eye = transform_point(c.view_from_world(), c.position);
  EXPECT_NEAR(at_eye[0], 0.0f, 1e-6f);
  EXPECT_NEAR(at_eye[1], 0.0f, 1e-6f);
  EXPECT_NEAR(at_eye[2], 0.0f, 1e-6f);
  const auto ahead = transform_point(c.view_from_world(), c.position - c.orientation.column(2) * 3.0f);
  EXPECT_NEAR(ahead[2], -3.0f, 1e-5f);
}

TEST(Camera, OrbitFramesEveryCornerOfTheBounds) {
  const Aabb bounds{{-1.0f, 0.0f, -3.0f}, {2.0f, 1.0f, 0.5f}};
  for (float aspect : {0.5f, 1.0f, 16.0f / 9.0f}) {
    const CameraView c = orbit_camera_framing(bounds, aspect);
    const Mat4 m = c.clip_from_world(aspect);
    for (int k = 0; k < 8; ++k) {
      const Vec3 p{(k & 1) ? bounds.max.x : bounds.min.x, (k & 2) ? bounds.max.y : bounds.min.y,
                   (k & 4) ? bounds.max.z : bounds.min.z};
      const auto clip = transform_point(m, p);
      ASSERT_GT(clip[3], 0.0f);
      for (int a = 0; a < 3; ++a) {
        const float ndc = clip[static_cast<std::size_t>(a)] / clip[3];
        EXPECT_LE(std::fabs(a == 2 ? ndc - 0.5f : ndc), a == 2 ? 0.5f : 1.0f) << "aspect " << aspect << " corner " << k;
      }
    }
  }
}

TEST(Camera, ChoosesTheGltfCameraOrTheOrbit) {
  scene::Scene s;
  s.source = "a.glb";
  s.bounds = {{-1.0f, -1.0f, -1.0f}, {1.0f, 1.0f, 1.0f}};
  EXPECT_FALSE(choose_camera(s, CameraChoice::gltf, 1.0f).ok());
  EXPECT_EQ(choose_camera(s, CameraChoice::gltf, 1.0f).error().kind, ErrorKind::invalid_argument);
  ASSERT_TRUE(choose_camera(s, CameraChoice::automatic, 1.0f).ok());
  scene::Camera cam;
  cam.yfov = 0.5f;
  cam.znear = 0.2f;
  cam.position = {0.0f, 0.0f, 9.0f};
  s.cameras.push_back(cam);
  auto chosen = choose_camera(s, CameraChoice::automatic, 1.0f);
  ASSERT_TRUE(chosen.ok());
  EXPECT_EQ(chosen->yfov, 0.5f);
  EXPECT_EQ(chosen->position.z, 9.0f);
  EXPECT_NE(choose_camera(s, CameraChoice::orbit, 1.0f)->yfov, 0.5f);
}

}  // namespace
}  // namespace probekit::render
