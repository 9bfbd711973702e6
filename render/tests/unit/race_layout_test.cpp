// The race's geometry without GL: split-screen viewports tile the frame, cars stay on the road in
// their lanes, and each chase camera sees its car ahead of it, near the middle of its view.
#include <gtest/gtest.h>

#include "probekit/render/race.h"
#include "probekit/scene/track.h"

namespace probekit::render {
namespace {

TEST(RaceLayout, ViewportsTileTheFrameWithoutOverlap) {
  for (const Extent size : {Extent{1280, 720}, Extent{321, 181}}) {
    for (const int players : {1, 2, 3, 4}) {
      const std::vector<Viewport> views = split_screen(size, players);
      EXPECT_EQ(views.size(), players == 3 ? 4u : static_cast<std::size_t>(players));
      std::vector<int> covered(static_cast<std::size_t>(size.width * size.height), 0);
      for (const Viewport& v : views) {
        for (int y = v.y; y < v.y + v.height; ++y) {
          for (int x = v.x; x < v.x + v.width; ++x) ++covered[static_cast<std::size_t>(y * size.width + x)];
        }
      }
      for (const int c : covered) ASSERT_EQ(c, 1) << players << " players";
      // Player 0 is at the top left (GL's origin is the bottom left).
      EXPECT_EQ(views[0].x, 0);
      EXPECT_EQ(views[0].y + views[0].height, size.height);
    }
  }
}

TEST(RaceLayout, ChaseCamerasSeeTheirCars) {
  scene::TrackSettings ts;
  ts.length_m = 500.0f;
  const Result<scene::TrackWorld> track = scene::generate_track(ts);
  ASSERT_TRUE(track.ok());
  const scene::TrackCentreline& line = track->centreline;
  const std::vector<RaceCar> cars = race_grid(4);
  for (float t = 0.0f; t < 60.0f; t += 1.7f) {
    for (const RaceCar& car : cars) {
      const CarPose pose = car_pose(line, car, t);
      // On the road, within its lane and the weave.
      const scene::TrackFrame f = line.frame(pose.s);
      const float lateral = dot(pose.position - f.position, f.right);
      EXPECT_NEAR(lateral, car.lateral, 0.81f);
      EXPECT_LT(std::fabs(lateral), 0.5f * ts.road_width_m);
      // Facing along the road: local -Z is the direction of travel.
      const Vec3 forward = pose.rotation * Vec3{0.0f, 0.0f, -1.0f};
      EXPECT_GT(dot(forward, f.tangent), 0.999f);
      const CameraView cam = chase_camera(line, car, t);
      const Vec3 centre = pose.position + f.up * 0.6f;
      const std::array<float, 4> c = transform_point(cam.clip_from_world(16.0f / 9.0f), centre);
      ASSERT_GT(c[3], 0.0f);  // in front of the camera
      EXPECT_LT(std::fabs(c[0] / c[3]), 0.5f) << "t " << t;
      EXPECT_LT(std::fabs(c[1] / c[3]), 0.8f) << "t " << t;
    }
  }
}

}  // namespace
}  // namespace probekit::render
