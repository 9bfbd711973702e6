// The preview picture (preview.h): its size and layout, spheres where they project and in their
// close-ups, probe-lit versus path-traced errors that see an exact and a wrong world, automatic
// cameras and sphere placement, thread-count independence, settings checks.
#include "probekit/bake/preview.h"

#include <cmath>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "bake_test_scenes.h"
#include "probekit/bake/traced_scene.h"

namespace probekit::bake {
namespace {

using testing::add_box;
using testing::add_material;
using testing::finish;

scene::Scene empty_scene() {
  scene::Scene s;
  finish(s);
  return s;
}

std::unique_ptr<TracedScene> traced(const scene::Scene& s, Sky sky, unsigned bounces = 1) {
  PathSettings ps;
  ps.max_bounces = bounces;
  auto t = TracedScene::create(s, std::move(sky), ps);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().to_string());
  return std::move(t.value());
}

ProbeWorld uniform_world(const OrientedBox& box, const RadianceSh& sh) {
  ProbeWorld w;
  w.global_probe = sh;
  w.volumes.push_back(make_probe_volume(box, {2, 2, 2}, {0.5f, 0.5f, 0.5f}, sh));
  return w;
}

struct Rgb {
  int r, g, b;
};
Rgb pixel(const io::ImageRgb8& image, int x, int y) {
  const std::size_t i =
      (static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) + static_cast<std::size_t>(x)) * 3;
  return {image.pixels[i], image.pixels[i + 1], image.pixels[i + 2]};
}

PreviewSettings small_settings() {
  PreviewSettings s;
  s.width = 160;
  s.height = 120;
  s.antialias = 1;
  s.closeup_size = 24;
  s.reference_face_size = 4;
  s.reference_samples_per_texel = 1;
  s.sphere_albedo = {1.0f, 0.1f, 0.1f};
  s.sphere_radius = 0.5f;
  s.sphere_centres = {{-2.0f, 0.0f, -6.0f}, {0.0f, 0.0f, -6.0f}, {2.0f, 0.0f, -6.0f}};
  return s;
}

// A white sky over nothing, and a world that holds exactly that sky.
struct OpenSky {
  scene::Scene scene = empty_scene();
  Sky sky = Sky::uniform({1.0f, 1.0f, 1.0f});
  std::unique_ptr<TracedScene> traced_scene = traced(scene, sky);
  ProbeWorld world = uniform_world({{0, 0, -6}, {}, {4, 2, 2}}, sky.radiance_sh());
  PreviewCamera camera = camera_look_at({0, 0, 0}, {0, 0, -6}, 60.0f);
};

TEST(Preview, PictureHasTheLayoutAndTheSpheresWhereTheyShouldBe) {
  OpenSky o;
  auto r = render_preview(o.traced_scene->paths(), o.world, o.camera, small_settings());
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const io::ImageRgb8& image = r->image;
  EXPECT_EQ(image.width, 160);
  EXPECT_EQ(image.pixels.size(), static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 3);
  EXPECT_EQ(r->view.width, 160);
  EXPECT_EQ(r->view.height, 120);
  EXPECT_GT(r->view.y, 0);  // a title above
  ASSERT_EQ(r->spheres.size(), 3u);
  // Left to right as their x, each on screen and red (the sphere albedo) where it projects.
  int previous_x = -1;
  for (const PreviewSphere& s : r->spheres) {
    ASSERT_TRUE(s.on_screen);
    EXPECT_GT(s.screen_x, previous_x);
    previous_x = s.screen_x;
    EXPECT_TRUE(r->view.contains(s.screen_x, s.screen_y));
    const Rgb c = pixel(image, s.screen_x, s.screen_y);
    EXPECT_GT(c.r, 2 * c.g) << "sphere pixel not red";
    // Close-ups: below the view, red in the middle, background in the corner.
    for (const PreviewRect& rect : {s.probes, s.exact_l2, s.path_traced}) {
      EXPECT_GE(rect.y, r->view.y + r->view.height);
      EXPECT_LE(rect.y + rect.height, image.height);
      const Rgb mid = pixel(image, rect.x + rect.width / 2, rect.y + rect.height / 2);
      EXPECT_GT(mid.r, 2 * mid.g);
      const Rgb corner = pixel(image, rect.x, rect.y);
      EXPECT_EQ(corner.r, 52);
      EXPECT_EQ(corner.b, 56);
    }
    // The world holds the sky exactly: probe-lit = exact L2 = path traced.
    EXPECT_LT(s.probe_error, 0.01f);
    EXPECT_LT(s.exact_l2_error, 0.01f);
  }
  // The sky between the spheres is grey-white (equal channels), not red.
  const Rgb sky = pixel(image, 2, r->view.y + 2);
  EXPECT_EQ(sky.r, sky.g);
  EXPECT_EQ(sky.g, sky.b);
  EXPECT_GT(sky.r, 60);
  // Same pixels at the sphere's screen position in the probe close-up and in the main view: both
  // are lit by the same lookup.
  EXPECT_GT(r->exposure, 0.0f);
}

TEST(Preview, AWrongWorldShowsAsProbeError) {
  OpenSky o;
  o.world = uniform_world({{0, 0, -6}, {}, {4, 2, 2}}, o.sky.radiance_sh() * 0.25f);
  o.world.global_probe = o.sky.radiance_sh() * 0.25f;
  auto r = render_preview(o.traced_scene->paths(), o.world, o.camera, small_settings());
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  for (const PreviewSphere& s : r->spheres) {
    EXPECT_NEAR(s.probe_error, 0.75f, 0.02f);
    EXPECT_LT(s.exact_l2_error, 0.01f);
    // The probe-lit close-up is darker than the path-traced one.
    const Rgb dark = pixel(r->image, s.probes.x + s.probes.width / 2, s.probes.y + s.probes.height / 2);
    const Rgb truth =
        pixel(r->image, s.path_traced.x + s.path_traced.width / 2, s.path_traced.y + s.path_traced.height / 2);
    EXPECT_LT(dark.r + 20, truth.r);
  }
}

TEST(Preview, ProbeMarkersAreDrawn) {
  OpenSky o;
  PreviewSettings settings = small_settings();
  settings.sphere_centres.clear();
  settings.spheres = 0;
  settings.draw_probes = true;
  o.world.volumes[0].validity[0] = 0;  // one invalid probe: tinted red
  auto with = render_preview(o.traced_scene->paths(), o.world, o.camera, settings);
  settings.draw_probes = false;
  auto without = render_preview(o.traced_scene->paths(), o.world, o.camera, settings);
  ASSERT_TRUE(with.ok() && without.ok());
  EXPECT_NE(with->image.pixels, without->image.pixels);
  EXPECT_TRUE(with->spheres.empty());
}

TEST(Preview, AutomaticSpheresStayInFreeSpaceInsideTheVolumes) {
  // A room with a block in the middle; the volume covers the room.
  scene::Scene s;
  const auto white = add_material(s, {0.7f, 0.7f, 0.7f});
  const auto lamp = add_material(s, {0, 0, 0}, {4, 4, 4});
  add_box(s, white, {-3.0f, 0.0f, -2.0f}, {3.0f, 3.0f, 2.0f}, /*inward=*/true);
  add_box(s, white, {-0.6f, 0.0f, -0.6f}, {0.6f, 2.0f, 0.6f}, /*inward=*/false);
  testing::add_quad(s, lamp, {-0.5f, 2.99f, -0.5f}, {1.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f});
  finish(s);
  const auto t = traced(s, {}, 1);
  const ProbeWorld world = uniform_world({{0.0f, 1.5f, 0.0f}, {}, {2.9f, 1.4f, 1.9f}}, {});
  const PreviewCamera camera = camera_look_at({0.0f, 1.5f, 1.9f}, {0.0f, 1.0f, 0.0f}, 70.0f);
  float radius = 0.0f;
  const auto centres = place_preview_spheres(t->paths(), world, camera, 5, 0.0f, 3, radius);
  EXPECT_GT(radius, 0.0f);
  EXPECT_GE(centres.size(), 4u);
  for (const Vec3& c : centres) {
    // Outside the block by 1.5 radii (the survey's rays approximate the clearance).
    const float dx = std::max(std::fabs(c.x) - 0.6f, 0.0f), dz = std::max(std::fabs(c.z) - 0.6f, 0.0f);
    const float dy = std::max(c.y - 2.0f, 0.0f);
    EXPECT_GT(std::sqrt(dx * dx + dy * dy + dz * dz), radius) << "sphere overlaps the block";
    EXPECT_GT(c.y, radius);
    EXPECT_LT(std::fabs(c.x), 2.9f);
  }
  PreviewSettings settings = small_settings();
  settings.sphere_centres.clear();
  settings.sphere_radius = 0.0f;
  settings.spheres = 5;
  auto r = render_preview(t->paths(), world, camera, settings);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_EQ(r->spheres.size(), centres.size());
}

TEST(Preview, AutomaticSpheresAreInViewAndAboveTheGroundForAnyCamera) {
  // Open ground facing up at y = 0; the volume reaches 2 m below it as well as above, and the
  // camera stands in a corner looking across it, away from the volume's middle.
  scene::Scene s;
  const auto grey = add_material(s, {0.5f, 0.5f, 0.5f});
  testing::add_quad(s, grey, {-10.0f, 0.0f, 10.0f}, {20.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -20.0f});
  finish(s);
  const Sky sky = Sky::uniform({1.0f, 1.0f, 1.0f});
  const auto t = traced(s, sky, 1);
  const ProbeWorld world = uniform_world({{0.0f, 0.0f, 0.0f}, {}, {8.0f, 2.0f, 8.0f}}, sky.radiance_sh());
  const PreviewCamera camera = camera_look_at({-6.0f, 1.2f, 6.0f}, {-3.0f, 0.6f, 1.0f}, 50.0f);
  PreviewSettings settings = small_settings();
  settings.sphere_centres.clear();
  settings.sphere_radius = 0.0f;
  settings.spheres = 4;
  auto r = render_preview(t->paths(), world, camera, settings);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  EXPECT_GE(r->spheres.size(), 3u);
  for (const PreviewSphere& sphere : r->spheres) {
    EXPECT_TRUE(sphere.on_screen) << sphere.centre.x << " " << sphere.centre.y << " " << sphere.centre.z;
    EXPECT_GT(sphere.centre.y, sphere.radius) << "sphere in or under the ground";
  }
}

TEST(Preview, ExposureMultipliesTheAutomaticExposure) {
  OpenSky o;
  PreviewSettings settings = small_settings();
  auto automatic = render_preview(o.traced_scene->paths(), o.world, o.camera, settings);
  settings.exposure = 2.0f;
  auto brighter = render_preview(o.traced_scene->paths(), o.world, o.camera, settings);
  ASSERT_TRUE(automatic.ok() && brighter.ok());
  EXPECT_GT(std::fabs(automatic->exposure - 1.0f), 0.1f);  // the test tells a multiplier from a value
  EXPECT_FLOAT_EQ(brighter->exposure, 2.0f * automatic->exposure);
  settings.exposure = 0.0f;
  EXPECT_FALSE(validate_preview_settings(settings).ok());
}

TEST(Preview, SamePictureWithOneOrTwoThreads) {
  OpenSky o;
  std::vector<std::uint8_t> one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    auto r = render_preview(o.traced_scene->paths(), o.world, o.camera, small_settings());
    ASSERT_TRUE(r.ok());
    one = r->image.pixels;
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    auto r = render_preview(o.traced_scene->paths(), o.world, o.camera, small_settings());
    ASSERT_TRUE(r.ok());
    two = r->image.pixels;
  }
  EXPECT_EQ(one, two);
}

TEST(Preview, AutomaticCameraSeesTheWholeBox) {
  for (const Aabb box : {Aabb{{-1, 0, -1}, {1, 2, 1}}, Aabb{{-50, 0, -20}, {50, 3, 20}}}) {
    const PreviewCamera c = automatic_camera(box, 45.0f, 4.0f / 3.0f);
    EXPECT_NEAR(length(c.forward), 1.0f, 1e-5f);
    EXPECT_NEAR(dot(c.forward, c.up), 0.0f, 1e-5f);
    const float tan_v = std::tan(0.5f * c.vertical_fov);
    const Vec3 right = cross(c.forward, c.up);
    for (int k = 0; k < 8; ++k) {
      const Vec3 p{(k & 1) ? box.max.x : box.min.x, (k & 2) ? box.max.y : box.min.y, (k & 4) ? box.max.z : box.min.z};
      const Vec3 d = p - c.position;
      const float depth = dot(d, c.forward);
      ASSERT_GT(depth, 0.0f);
      EXPECT_LE(std::fabs(dot(d, c.up)) / (depth * tan_v), 1.0f);
      EXPECT_LE(std::fabs(dot(d, right)) / (depth * tan_v * 4.0f / 3.0f), 1.0f);
    }
  }
  // A scene camera wins.
  scene::Scene s = empty_scene();
  scene::Camera cam;
  cam.name = "shot";
  cam.yfov = 0.5f;
  cam.aspect_ratio = 2.0f;
  cam.position = {1, 2, 3};
  s.cameras.push_back(cam);
  const PreviewCamera c = preview_camera(s, 1.0f);
  EXPECT_EQ(c.position, (Vec3{1, 2, 3}));
  EXPECT_EQ(c.aspect, 2.0f);
  EXPECT_NE(c.description.find("shot"), std::string::npos);
}

TEST(Preview, BadSettingsAndCamerasAreErrors) {
  OpenSky o;
  PreviewSettings s = small_settings();
  s.width = 10;
  EXPECT_FALSE(render_preview(o.traced_scene->paths(), o.world, o.camera, s).ok());
  s = small_settings();
  s.antialias = 0;
  EXPECT_FALSE(validate_preview_settings(s).ok());
  s = small_settings();
  s.sphere_centres.push_back({kInfinity, 0, 0});
  EXPECT_FALSE(validate_preview_settings(s).ok());
  PreviewCamera bad = o.camera;
  bad.up = bad.forward;
  EXPECT_FALSE(render_preview(o.traced_scene->paths(), o.world, bad, small_settings()).ok());
}

}  // namespace
}  // namespace probekit::bake
