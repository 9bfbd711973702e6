// The top-down volume picture: where volumes, fades, outlines and probe dots land.
#include "probekit/io/world_picture.h"

#include <algorithm>

#include <gtest/gtest.h>

namespace probekit::io {
namespace {

ProbeWorld two_volumes() {
  ProbeWorld w;
  ProbeVolume a = make_probe_volume({{0, 0, 0}, Quat{}, {10, 2, 5}}, {3, 2, 3}, {4, 1, 2});
  a.validity[a.probe_index(2, 1, 2)] = 0;  // the column at corner (10, 5): both probes invalid, red
  a.validity[a.probe_index(2, 0, 2)] = 0;
  a.validity[a.probe_index(0, 1, 0)] = 0;  // the column at (-10, -5): one of two invalid, amber
  ProbeVolume b =
      make_probe_volume({{15, 0, 0}, quat_from_axis_angle({0, 1, 0}, 0.5f), {4, 2, 2}}, {2, 2, 2}, {1, 1, 1});
  b.priority = 1;
  w.volumes = {a, b};
  EXPECT_TRUE(validate_world(w).ok());
  return w;
}

struct Px {
  int x, y;
};
Px pixel_of(const WorldPicture& p, float x, float z) {
  return {static_cast<int>((x - p.min_x) / p.metres_per_pixel), static_cast<int>((z - p.min_z) / p.metres_per_pixel)};
}

TEST(WorldPicture, VolumesFadesOutlinesAndProbesLandWhereTheyShould) {
  const ProbeWorld w = two_volumes();
  const WorldPicture pic = render_world_top_down(w, {400, 0.05f, true, {}});
  EXPECT_EQ(pic.image.width, 400);
  EXPECT_GT(pic.image.height, 100);
  EXPECT_LT(pic.image.height, 250);  // the world is wider than deep
  ASSERT_TRUE(pic.probes_drawn);
  const Vec3 ca = pic.volume_colours[0];
  // Inside volume a's inner box, away from probes and lines: tinted with its colour.
  const Px in = pixel_of(pic, -2.5f, 1.3f);
  const Vec3 c_in = pic.image.at(in.x, in.y);
  EXPECT_GT(c_in.x, 0.3f);
  EXPECT_NEAR(c_in.x / c_in.z, ca.x / ca.z, 0.3f);
  // In its fade region (x = 8.5 m: weight ~0.1) the tint is weaker; outside, background.
  const Px fade = pixel_of(pic, 8.5f, 1.3f);
  EXPECT_LT(pic.image.at(fade.x, fade.y).x, c_in.x);
  EXPECT_GT(pic.image.at(fade.x, fade.y).x, 0.1f);
  // z = 8 m lies past the picture's lower edge: take the last row (background margin) instead of
  // reading outside the image.
  Px out = pixel_of(pic, 0.0f, 8.0f);
  out.y = std::min(out.y, pic.image.height - 1);
  ASSERT_GE(out.y, 0);
  EXPECT_LT(pic.image.at(out.x, out.y).x, 0.2f);
  // Probe dots, one per column: all valid green, all invalid red, mixed amber.
  const Px valid = pixel_of(pic, 0.0f, 0.0f);
  EXPECT_GT(pic.image.at(valid.x, valid.y).y, 0.9f);
  EXPECT_LT(pic.image.at(valid.x, valid.y).x, 0.5f);
  const Px bad = pixel_of(pic, 9.99f, 4.99f);
  EXPECT_GT(pic.image.at(bad.x, bad.y).x, 0.9f);
  EXPECT_LT(pic.image.at(bad.x, bad.y).y, 0.3f);
  const Px mixed = pixel_of(pic, -9.99f, -4.99f);
  EXPECT_GT(pic.image.at(mixed.x, mixed.y).x, 0.9f);
  EXPECT_GT(pic.image.at(mixed.x, mixed.y).y, 0.5f);
  EXPECT_LT(pic.image.at(mixed.x, mixed.y).z, 0.3f);
  // Deterministic.
  EXPECT_EQ(render_world_top_down(w, {400, 0.05f, true, {}}).image.pixels, pic.image.pixels);
  // 8-bit conversion.
  const ImageRgb8 png = to_rgb8(pic.image);
  EXPECT_EQ(png.pixels.size(), pic.image.pixels.size());
}

TEST(WorldPicture, ARegionZoomsIn) {
  const ProbeWorld w = two_volumes();
  WorldPictureSettings zoom{200, 0.0f, true, Aabb{{-5, 0, -5}, {5, 0, 5}}};
  const WorldPicture pic = render_world_top_down(w, zoom);
  EXPECT_EQ(pic.image.width, 200);
  EXPECT_EQ(pic.image.height, 200);
  EXPECT_NEAR(pic.metres_per_pixel, 0.05f, 1e-4f);
  EXPECT_NEAR(pic.min_x, -5.0f, 1e-3f);
  EXPECT_NEAR(pic.min_z, -5.0f, 1e-3f);
  // Volume a covers the whole region; its probe at the origin is a dot in the middle.
  EXPECT_GT(pic.image.at(100, 100).y, 0.9f);
}

TEST(WorldPicture, TiltedVerticalAxesDoNotHideTheProbes) {
  // A banked road volume: its up axis leans 8 degrees, so its layers are 0.3 m apart seen from
  // above, but they are one column; the 4 m spacing along the road decides.
  ProbeWorld w;
  w.volumes.push_back(
      make_probe_volume({{0, 0, 0}, quat_from_axis_angle({0, 0, 1}, 0.14f), {10, 3, 20}}, {6, 4, 11}, {1, 1, 1}));
  EXPECT_TRUE(render_world_top_down(w, {400, 0.05f, true, {}}).probes_drawn);
}

TEST(WorldPicture, DenseProbesAreLeftOut) {
  ProbeWorld w;
  w.volumes.push_back(make_probe_volume({{0, 0, 0}, Quat{}, {100, 1, 100}}, {150, 1, 150}, {1, 1, 1}));
  EXPECT_FALSE(render_world_top_down(w, {200, 0.05f, true, {}}).probes_drawn);
  ProbeWorld empty;
  const WorldPicture p = render_world_top_down(empty, {64, 0.05f, true, {}});
  EXPECT_EQ(p.image.width, 64);
}

// Volumes stacked on one spot: every volume covers every pixel, so drawing them at the size asked
// for costs pixels x volumes (4096 volumes at 1024 pixels took five minutes). The picture is
// drawn smaller instead, and says so; an ordinary world is drawn at the size asked for.
TEST(WorldPicture, StackedVolumesAreDrawnSmallerInsteadOfTakingMinutes) {
  ProbeWorld stacked;
  for (int k = 0; k < 4096; ++k)
    stacked.volumes.push_back(make_probe_volume({{0, 0, 0}, Quat{}, {1, 1, 1}}, {1, 1, 1}, {0.5f, 0.5f, 0.5f}));
  ASSERT_TRUE(validate_world(stacked).ok());
  const WorldPicture pic = render_world_top_down(stacked, {1024, 0.05f, true, {}});
  EXPECT_TRUE(pic.reduced);
  EXPECT_LT(pic.image.width, 1024);
  EXPECT_GE(pic.image.width, 16);
  EXPECT_FALSE(render_world_top_down(two_volumes(), {1024, 0.05f, true, {}}).reduced);
}

}  // namespace
}  // namespace probekit::io
