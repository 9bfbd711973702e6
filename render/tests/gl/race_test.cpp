// The race frame on a small procedural track: split-screen views cull the track, a rerun gives
// the same bytes, pre-exposure brings each view's stored average to where it should be, and the
// three lighting modes of the cars agree with each other under uniform light while each of them
// follows the probe world (twice the light, clearly brighter cars).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "gl/gl_test_util.h"
#include "probekit/render/hdr_target.h"
#include "probekit/render/race.h"
#include "probekit/runtime/sh/lights.h"
#include "probekit/scene/car.h"
#include "probekit/scene/track.h"

namespace probekit::render {
namespace {

struct Fixture {
  scene::TrackWorld track;
  std::vector<scene::Scene> cars;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture out;
    scene::TrackSettings ts;
    ts.length_m = 400.0f;
    ts.prop_density = 0.5f;
    out.track = *scene::generate_track(ts);
    for (std::size_t i = 0; i < 2; ++i) {
      scene::CarSettings c;
      c.paint = scene::car_palette_colour(i);
      out.cars.push_back(scene::make_car(c));
    }
    return out;
  }();
  return f;
}

// One volume over the whole track whose probes all hold the same light, over a global probe of
// that light: the lighting is the same everywhere, so the modes must agree.
ProbeWorld uniform_world(const scene::Scene& scene, float scale) {
  RadianceSh sh = sh_hemisphere_light({0, 1, 0}, {0.3f, 0.35f, 0.45f}, {0.1f, 0.09f, 0.08f});
  sh += sh_directional_light(normalize(Vec3{0.3f, 0.8f, 0.5f}), {2.0f, 1.9f, 1.7f});
  sh *= scale;
  ProbeWorld w;
  w.global_probe = sh;
  const Vec3 centre = (scene.bounds.min + scene.bounds.max) * 0.5f;
  const Vec3 half = scene.bounds.size() * 0.5f + Vec3{1, 1, 1};
  ProbeVolume v = make_probe_volume({centre, Quat{}, half}, {4, 2, 4}, half * 0.1f);
  for (auto& p : v.probes) p = sh;
  w.volumes.push_back(std::move(v));
  return w;
}

std::unique_ptr<RaceRenderer> make(const ProbeWorld* world, const RaceSettings& s, bool cars = true) {
  const Fixture& f = fixture();
  std::span<const scene::Scene> models = cars ? std::span<const scene::Scene>(f.cars) : std::span<const scene::Scene>();
  Result<std::unique_ptr<RaceRenderer>> r =
      RaceRenderer::create(f.track.scene, world, models, testing::shared_context()->info(), s);
  EXPECT_TRUE(r.ok()) << r.error().to_string();
  return r ? std::move(*r) : nullptr;
}

RaceSettings small(int players) {
  RaceSettings s;
  s.size = {320, 180};
  s.players = players;
  s.cars = 4;
  return s;
}

TEST(Race, FourPlayersCullTheTrackAndRerunsGiveTheSameBytes) {
  PROBEKIT_REQUIRE_GL();
  const ProbeWorld world = uniform_world(fixture().track.scene, 1.0f);
  std::vector<std::uint8_t> first;
  for (int run = 0; run < 2; ++run) {
    auto r = make(&world, small(4));
    ASSERT_TRUE(r);
    ASSERT_TRUE(r->has_track());
    Result<RaceFrame> frame = r->render_frame();
    ASSERT_TRUE(frame.ok()) << frame.error().to_string();
    ASSERT_EQ(frame->views.size(), 4u);
    for (const ViewStats& v : frame->views) {
      EXPECT_GT(v.culled, 0u);
      EXPECT_LT(v.static_draws, r->static_draw_count());
      EXPECT_GT(v.draws, v.static_draws);  // a car is in view
      EXPECT_GT(v.triangles, 0u);
    }
    const io::ImageRgb8 image = r->display_image();
    ASSERT_EQ(image.width, 320);
    if (run == 0) {
      first = image.pixels;
    } else {
      EXPECT_TRUE(image.pixels == first) << "the same settings gave different bytes";
    }
  }
}

TEST(Race, PreExposurePutsEachViewsStoredAverageAtTheExpectedValue) {
  PROBEKIT_REQUIRE_GL();
  const ProbeWorld world = uniform_world(fixture().track.scene, 40.0f);  // far from 1 on purpose
  auto r = make(&world, small(4));
  ASSERT_TRUE(r);
  for (int f = 0; f < 3; ++f) {
    Result<RaceFrame> frame = r->render_frame();
    ASSERT_TRUE(frame.ok());
    for (std::size_t v = 0; v < 4; ++v) {
      const float stored = frame->pre_exposure[v] * frame->average[v];
      EXPECT_GT(stored, 0.8f) << "frame " << f << " view " << v;
      EXPECT_LT(stored, 1.25f) << "frame " << f << " view " << v;
      EXPECT_LT(frame->pre_exposure[v], 0.8f);  // the bright world is scaled down
    }
  }
}

double mean_over(const io::ImageRgb8& a, const std::vector<bool>& mask) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    sum += a.pixels[3 * i] + a.pixels[3 * i + 1] + a.pixels[3 * i + 2];
    n += 3;
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

double mean_abs_diff(const io::ImageRgb8& a, const io::ImageRgb8& b, const std::vector<bool>& mask) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    for (std::size_t c = 0; c < 3; ++c) sum += std::abs(static_cast<int>(a.pixels[3 * i + c]) - static_cast<int>(b.pixels[3 * i + c]));
    n += 3;
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

io::ImageRgb8 frame_of(const ProbeWorld& world, LightingMode mode, bool cars) {
  RaceSettings s = small(1);
  s.lighting = mode;
  s.exposure = 1.0f;  // fixed, so that twice the light is brighter
  auto r = make(&world, s, cars);
  EXPECT_TRUE(r && r->render_frame().ok());
  return r ? r->display_image() : io::ImageRgb8{};
}

TEST(Race, LightingModesAgreeOnTheCarsAndFollowTheProbes) {
  PROBEKIT_REQUIRE_GL();
  const ProbeWorld world = uniform_world(fixture().track.scene, 1.0f);
  const ProbeWorld brighter = uniform_world(fixture().track.scene, 2.0f);
  const io::ImageRgb8 empty = frame_of(world, LightingMode::object, false);
  const io::ImageRgb8 object = frame_of(world, LightingMode::object, true);
  std::vector<bool> car(object.pixels.size() / 3);
  std::size_t car_pixels = 0;
  for (std::size_t i = 0; i < car.size(); ++i) {
    car[i] = object.pixels[3 * i] != empty.pixels[3 * i] || object.pixels[3 * i + 1] != empty.pixels[3 * i + 1] ||
             object.pixels[3 * i + 2] != empty.pixels[3 * i + 2];
    car_pixels += car[i];
  }
  ASSERT_GT(car_pixels, 500u) << "the chase camera should see its car";
  for (const LightingMode mode : {LightingMode::vertex, LightingMode::pixel}) {
    const io::ImageRgb8 other = frame_of(world, mode, true);
    EXPECT_LT(mean_abs_diff(object, other, car), 2.0) << to_string(mode);
    const io::ImageRgb8 bright = frame_of(brighter, mode, true);
    EXPECT_GT(mean_over(bright, car), mean_over(other, car) + 15.0) << to_string(mode);
  }
}

// Every target encoding draws the same race: the scene pass encodes, the exposure and
// tone-mapping passes decode, pre-exposure aims at the format's preferred average. Against the
// RGBA16F frame, each display picture differs by less than one 8-bit step on average (measured
// on llvmpipe: 0.09 to 0.15); sRGB8 clips what pre-exposure puts above 1 and quantises the
// darks, so it gets four steps (measured 0.9).
TEST(Race, EveryTargetEncodingDrawsTheSameRace) {
  PROBEKIT_REQUIRE_GL();
  const ProbeWorld world = uniform_world(fixture().track.scene, 1.0f);
  auto frame_in = [&](HdrFormat target) {
    RaceSettings s = small(2);
    s.target = target;
    auto r = make(&world, s);
    EXPECT_TRUE(r && r->render_frame().ok()) << to_string(target);
    return r ? r->display_image() : io::ImageRgb8{};
  };
  const io::ImageRgb8 reference = frame_in(HdrFormat::rgba16f);
  const std::vector<bool> all(reference.pixels.size() / 3, true);
  for (const HdrTarget& t : hdr_targets()) {
    if (t.format == HdrFormat::rgba16f) continue;
    const io::ImageRgb8 image = frame_in(t.format);
    ASSERT_EQ(image.pixels.size(), reference.pixels.size());
    const double diff = mean_abs_diff(reference, image, all);
    std::printf("%-11s mean |display - rgba16f display| = %.2f of 255\n", std::string(t.name).c_str(), diff);
    EXPECT_LT(diff, t.format == HdrFormat::srgb8 ? 4.0 : 1.0) << t.name;
  }
}

}  // namespace
}  // namespace probekit::render
