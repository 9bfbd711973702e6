// The procedural track: determinism, scene invariants, the features a race track needs
// (tunnel, overpass, alpha-tested foliage, emissive gantry, sun), and size at 8 km.
#include "probekit/scene/track.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

namespace probekit::scene {
namespace {

TrackSettings short_track(std::uint64_t seed = 7) {
  TrackSettings s;
  s.length_m = 400.0f;
  s.seed = seed;
  return s;
}

const TrackWorld& shared_world() {
  static const TrackWorld world = std::move(generate_track(short_track()).value());
  return world;
}

// A ray against a triangle (Moller-Trumbore), both sides; returns the distance or -1.
float ray_triangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, p = cross(d, e2);
  const float det = dot(e1, p);
  if (std::fabs(det) < 1e-9f) return -1.0f;
  const float inv = 1.0f / det;
  const Vec3 t = o - a;
  const float u = dot(t, p) * inv;
  if (u < 0.0f || u > 1.0f) return -1.0f;
  const Vec3 q = cross(t, e1);
  const float v = dot(d, q) * inv;
  if (v < 0.0f || u + v > 1.0f) return -1.0f;
  const float dist = dot(e2, q) * inv;
  return dist > 1e-4f ? dist : -1.0f;
}

// The nearest hit of an upward ray from p over every mesh whose name starts with `prefix`.
float first_hit_up(const Scene& scene, const Vec3& p, const std::string& prefix) {
  float best = -1.0f;
  const Vec3 d{0.0f, 1.0f, 0.0f};
  for (const Mesh& m : scene.meshes) {
    if (m.name.rfind(prefix, 0) != 0) continue;
    if (p.x < m.bounds.min.x || p.x > m.bounds.max.x || p.z < m.bounds.min.z || p.z > m.bounds.max.z) continue;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
      const float h = ray_triangle(p, d, m.positions[m.indices[3 * t]], m.positions[m.indices[3 * t + 1]],
                                   m.positions[m.indices[3 * t + 2]]);
      if (h > 0.0f && (best < 0.0f || h < best)) best = h;
    }
  }
  return best;
}

TEST(Track, SettingsAreChecked) {
  TrackSettings s = short_track();
  s.length_m = 50.0f;
  Result<TrackWorld> r = generate_track(s);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().element, "length_m");
  s = short_track();
  s.sample_step_m = std::nanf("");
  EXPECT_FALSE(generate_track(s).ok());
  EXPECT_TRUE(validate_track_settings(TrackSettings{}).ok());
}

TEST(Track, SceneKeepsTheInvariants) {
  const TrackWorld& w = shared_world();
  const Status s = validate_scene(w.scene);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().to_string());
  EXPECT_GT(w.scene.triangle_count(), 10000u);
}

TEST(Track, CentrelineIsClosedAndHasTheLength) {
  const TrackWorld& w = shared_world();
  const TrackCentreline& c = w.centreline;
  EXPECT_FLOAT_EQ(c.length(), 400.0f);
  EXPECT_GT(c.length_3d(), 400.0f);
  EXPECT_LT(c.length_3d(), 401.0f);  // grades below 5 %: at most 0.125 % longer
  // Closed and smooth: consecutive samples never jump or turn sharply, also across s = 0.
  for (float s = 0.0f; s < c.length(); s += 0.25f) {
    const TrackFrame a = c.frame(s), b = c.frame(s + 0.25f);
    EXPECT_LT(length(b.position - a.position), 0.3f) << s;
    EXPECT_GT(dot(a.tangent, b.tangent), 0.999f) << s;
    EXPECT_NEAR(length(a.up), 1.0f, 1e-4f);
    EXPECT_NEAR(dot(a.up, a.tangent), 0.0f, 1e-3f);
    EXPECT_LT(std::fabs(a.bank), 7.01f * kPi / 180.0f);
  }
}

TEST(Track, SameSeedSameWorldOtherSeedOtherWorld) {
  const Result<TrackWorld> a = generate_track(short_track(7));
  const Result<TrackWorld> b = generate_track(short_track(7));
  const Result<TrackWorld> c = generate_track(short_track(8));
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  ASSERT_EQ(a->scene.meshes.size(), b->scene.meshes.size());
  for (std::size_t i = 0; i < a->scene.meshes.size(); ++i) {
    EXPECT_EQ(a->scene.meshes[i].positions, b->scene.meshes[i].positions);
    EXPECT_EQ(a->scene.meshes[i].indices, b->scene.meshes[i].indices);
  }
  EXPECT_NE(a->centreline.frame(100.0f).position, c->centreline.frame(100.0f).position);
}

TEST(Track, HasATunnelWithARoofOverTheRoad) {
  const TrackWorld& w = shared_world();
  ASSERT_GE(w.tunnels.size(), 1u);
  const TrackTunnel& t = w.tunnels[0];
  EXPECT_GT(t.s_end - t.s_begin, 30.0f);
  // Inside: the roof is overhead at the tunnel height; outside: open sky over the road.
  const Vec3 inside = w.centreline.frame(0.5f * (t.s_begin + t.s_end)).position + Vec3{0, 1, 0};
  const float roof = first_hit_up(w.scene, inside, "tunnel0/");
  EXPECT_NEAR(roof, t.height - 1.0f, 0.05f);
  const Vec3 outside = w.centreline.frame(t.s_end + 30.0f).position + Vec3{0, 1, 0};
  EXPECT_LT(first_hit_up(w.scene, outside, ""), 0.0f);
  EXPECT_TRUE(w.in_tunnel(0.5f * (t.s_begin + t.s_end)));
  EXPECT_FALSE(w.in_tunnel(t.s_end + 1.0f));
}

TEST(Track, HasAnOverpassWithClearance) {
  const TrackWorld& w = shared_world();
  const TrackOverpass& o = w.overpass;
  EXPECT_FALSE(w.in_tunnel(o.s));
  const Vec3 road = w.centreline.frame(o.s).position + Vec3{0, 0.5f, 0};
  const float deck = first_hit_up(w.scene, road, "overpass/");
  // The deck's underside: clearance minus its 0.8 m thickness, above the road.
  EXPECT_NEAR(deck, w.settings.overpass_clearance_m - 0.8f - 0.5f, 0.2f);
  // The crossing road runs across the track (horizontal, perpendicular to the tangent).
  EXPECT_NEAR(dot(o.direction, w.centreline.frame(o.s).tangent), 0.0f, 0.1f);
  EXPECT_LT(o.ramp_end[0].y, o.centre.y - 4.0f);
  EXPECT_LT(o.ramp_end[1].y, o.centre.y - 4.0f);
}

// The nearest hit of a ray from p over every mesh whose name starts with `prefix`, either side.
float first_hit(const Scene& scene, const Vec3& p, const Vec3& d, const std::string& prefix) {
  float best = -1.0f;
  for (const Mesh& m : scene.meshes) {
    if (m.name.rfind(prefix, 0) != 0) continue;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
      const float h = ray_triangle(p, d, m.positions[m.indices[3 * t]], m.positions[m.indices[3 * t + 1]],
                                   m.positions[m.indices[3 * t + 2]]);
      if (h > 0.0f && (best < 0.0f || h < best)) best = h;
    }
  }
  return best;
}

TEST(Track, HardCasesOnRequest) {
  TrackSettings st = short_track();
  st.double_sided_deck = true;
  st.open_tunnel = true;
  st.bridge_over_water = true;
  const TrackWorld w = generate_track(st).value();
  ASSERT_TRUE(validate_scene(w.scene).ok());
  // The deck: under the asphalt, its underside deck_thickness_m down; every road material
  // double-sided.
  const TrackFrame f = w.centreline.frame(30.0f);
  EXPECT_NEAR(first_hit(w.scene, f.position - f.up * 0.5f, -f.up, "deck/"), st.deck_thickness_m - 0.5f, 0.01f);
  for (const Mesh& m : w.scene.meshes) {
    if (m.name.rfind("road/", 0) == 0 || m.name.rfind("shoulders/", 0) == 0 || m.name.rfind("deck/", 0) == 0) {
      EXPECT_TRUE(w.scene.materials[m.material].double_sided) << m.name;
    }
  }
  // The open tunnel: no earth over its roof, walls reaching below the road.
  const TrackTunnel& t = w.tunnels[0];
  const TrackFrame mid = w.centreline.frame(0.5f * (t.s_begin + t.s_end));
  const Vec3 beside = mid.position + mid.flat_right * (t.half_width + 1.0f) + Vec3{0, 1, 0};
  EXPECT_LT(first_hit(w.scene, beside, {0, 1, 0}, "terrain"), 0.0f);
  EXPECT_GT(first_hit(shared_world().scene, beside, {0, 1, 0}, "terrain"), 0.0f);  // the default's mound
  const Vec3 beside_low = mid.position - Vec3{0, 0.5f, 0};
  EXPECT_NEAR(first_hit(w.scene, beside_low, mid.flat_right, "tunnel0/"), t.half_width, 0.3f);
  // The bridge: blended water under the road, well below it.
  ASSERT_TRUE(w.on_bridge(0.5f * (w.bridge.s_begin + w.bridge.s_end)));
  const TrackFrame b = w.centreline.frame(0.5f * (w.bridge.s_begin + w.bridge.s_end));
  EXPECT_LT(w.bridge.water_y, b.position.y - 2.5f);
  EXPECT_NEAR(first_hit(w.scene, b.position - Vec3{0, st.deck_thickness_m + 0.1f, 0}, {0, -1, 0}, "bridge/water"),
              b.position.y - st.deck_thickness_m - 0.1f - w.bridge.water_y, 0.01f);
  bool blend = false;
  for (const Material& m : w.scene.materials) blend = blend || (m.alpha_mode == AlphaMode::blend && m.double_sided);
  EXPECT_TRUE(blend);
  // Off by default: the same world as before.
  EXPECT_FALSE(shared_world().on_bridge(0.5f * (w.bridge.s_begin + w.bridge.s_end)));
  for (const Mesh& m : shared_world().scene.meshes) EXPECT_NE(m.name.rfind("deck/", 0), 0u);
}

TEST(Track, MaterialsCoverTheBakersPaths) {
  const Scene& scene = shared_world().scene;
  bool mask = false, emissive = false;
  for (const Material& m : scene.materials) {
    if (m.alpha_mode == AlphaMode::mask) {
      mask = true;
      ASSERT_TRUE(m.base_color_texture.present());
      const ImageRgba8& img = scene.textures[static_cast<std::size_t>(m.base_color_texture.texture)].image;
      std::set<int> alphas;
      for (std::size_t i = 3; i < img.pixels.size(); i += 4) alphas.insert(img.pixels[i]);
      EXPECT_TRUE(alphas.count(0) && alphas.count(255));  // real cut-outs
    }
    if (m.emissive() && m.emissive_strength > 1.0f) emissive = true;
    EXPECT_LE(m.base_color_factor.r, 1.0f);
  }
  EXPECT_TRUE(mask);
  EXPECT_TRUE(emissive);
  ASSERT_EQ(scene.lights.size(), 1u);
  EXPECT_EQ(scene.lights[0].type, LightType::directional);
  EXPECT_LT(scene.lights[0].direction.y, -0.5f);  // the sun shines down
  const TrackStats& st = shared_world().stats;
  EXPECT_GT(st.trees, 0u);
  EXPECT_GT(st.grandstand_segments, 0u);
  EXPECT_EQ(st.gantry_lights, 5u);
}

TEST(Track, SkyGlobalProbeIsBrighterAbove) {
  const TrackSky sky;
  const RadianceSh sh = sky_global_probe(sky);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_GT(sh.ch[k][0], 0.0f);  // the mean radiance
    EXPECT_LT(sh.ch[k][1], 0.0f);  // Y_1 = -0.4886 y: more light from +y gives a negative c_1
  }
  // The sun adds exactly its delta: E Y_i(d) with the colour per channel.
  TrackSky no_sun = sky;
  no_sun.sun_illuminance = 0.0f;
  const RadianceSh diff = sh - sky_global_probe(no_sun);
  EXPECT_NEAR(diff.ch[0][0], 0.282095f * sky.sun_illuminance * sky.sun_colour.x, 1e-5f);
}

TEST(Track, EightKilometresAtReducedDetail) {
  TrackSettings s;
  s.length_m = 8000.0f;
  s.sample_step_m = 8.0f;
  s.prop_density = 0.25f;
  const Result<TrackWorld> w = generate_track(s);
  ASSERT_TRUE(w.ok());
  EXPECT_EQ(w->tunnels.size(), 2u);
  EXPECT_TRUE(validate_scene(w->scene).ok());
  EXPECT_GT(w->scene.bounds.size().x, 1500.0f);  // a loop of 8 km is about 2.5 km across
  RecordProperty("triangles", std::to_string(w->scene.triangle_count()));
}

}  // namespace
}  // namespace probekit::scene
