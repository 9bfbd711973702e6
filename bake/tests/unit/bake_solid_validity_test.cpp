// Invalid probes in double-sided and open geometry: the closed-solid survey and the enclosure
// test (validity.h, closed_solids.h) on small scenes built in code. Thick decks, closed tubes and
// blocks made of double-sided materials hide their inside from the back-face share; thin decks,
// open tubes, foliage cards and water must not invalidate the probes around them.
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "bake_test_scenes.h"
#include "probekit/bake/bake.h"
#include "probekit/bake/closed_solids.h"
#include "probekit/bake/validity.h"
#include "probekit/scene/track.h"

namespace probekit::bake {
namespace {

using testing::add_box;
using testing::add_material;
using testing::add_quad;
using testing::finish;
using testing::grid_volume;

constexpr bool kDoubleSided = true;

// A mesh of planar quads given as corner lists (counter-clockwise seen from the front).
void add_quads(scene::Scene& s, std::uint32_t material, const std::vector<std::array<Vec3, 4>>& quads) {
  scene::Mesh mesh;
  mesh.name = "quads" + std::to_string(s.meshes.size());
  mesh.material = material;
  for (const auto& q : quads) {
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    for (const Vec3& p : q) mesh.positions.push_back(p);
    mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  s.meshes.push_back(std::move(mesh));
}

// A double-sided material whose base colour texture is a checker of opaque and transparent
// texels, alpha-tested (MASK) like foliage cards.
std::uint32_t add_foliage_material(scene::Scene& s) {
  scene::TextureImage tex;
  tex.name = "checker";
  tex.image.width = 2;
  tex.image.height = 2;
  tex.image.pixels = {40, 120, 30, 255, 0, 0, 0, 0, 0, 0, 0, 0, 40, 120, 30, 255};
  s.textures.push_back(tex);
  const std::uint32_t m = add_material(s, {1, 1, 1}, {}, kDoubleSided);
  scene::Material& mat = s.materials[m];
  mat.alpha_mode = scene::AlphaMode::mask;
  mat.base_color_texture.texture = static_cast<std::int32_t>(s.textures.size() - 1);
  mat.base_color_texture.sampler.filter = scene::TextureFilter::nearest;
  return m;
}

// A card with UVs repeating the texture `tiles` times along each edge.
void add_card(scene::Scene& s, std::uint32_t material, const Vec3& corner, const Vec3& u, const Vec3& v, float tiles) {
  add_quad(s, material, corner, u, v);
  s.meshes.back().uvs[0] = {{0, 0}, {tiles, 0}, {tiles, tiles}, {0, tiles}};
}

BakeSettings detection_settings() {
  BakeSettings s;
  s.capture.face_size = 6;
  s.capture.samples_per_texel = 1;
  s.path.max_bounces = 0;
  s.validity.relocate = false;
  s.validity.fill = false;
  return s;
}

// Bakes the volume over the scene and returns its validity flags, probe by probe.
std::vector<int> validity_of(const scene::Scene& s, const scene::VolumeDescription& volume,
                             const BakeSettings& settings = detection_settings(), VolumeReport* report = nullptr) {
  BakeInputs in;
  in.scene = &s;
  in.volumes = {volume};
  in.sky = Sky::uniform({0.5f, 0.5f, 0.5f});
  auto r = bake(in, settings);
  EXPECT_TRUE(r.ok()) << r.error().to_string();
  if (!r.ok()) return {};
  if (report != nullptr) *report = r->report.volumes[0];
  const ProbeVolume& v = r->world.volumes[0];
  std::vector<int> out;
  for (std::size_t i = 0; i < v.probe_count(); ++i) out.push_back(v.is_valid(i) ? 1 : 0);
  return out;
}

void add_ground(scene::Scene& s, float y) {
  const auto m = add_material(s, {0.3f, 0.3f, 0.3f});
  add_quad(s, m, {-30.0f, y, -30.0f}, {0.0f, 0.0f, 60.0f}, {60.0f, 0.0f, 0.0f});  // faces up
}

// A 1.4 m road deck as a closed double-sided box over the ground.
scene::Scene thick_deck() {
  scene::Scene s;
  add_ground(s, -3.0f);
  add_box(s, add_material(s, {0.4f, 0.4f, 0.4f}, {}, kDoubleSided), {-10, 0, -10}, {10, 1.4f, 10}, false);
  finish(s);
  return s;
}

TEST(SolidValidity, ProbesInsideAThickDoubleSidedDeckAreInvalid) {
  const scene::Scene s = thick_deck();
  // Probes at y = -0.35 (under the deck), 0.7 (inside it) and 1.75 (above), three across.
  const auto valid = validity_of(s, grid_volume("deck", {0, 0.7f, 0}, {4, 1.05f, 0.5f}, {3, 3, 1}));
  ASSERT_EQ(valid.size(), 9u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(valid[static_cast<std::size_t>(i)], 1) << "under the deck, probe " << i;
    EXPECT_EQ(valid[static_cast<std::size_t>(3 + i)], 0) << "inside the deck, probe " << i;
    EXPECT_EQ(valid[static_cast<std::size_t>(6 + i)], 1) << "above the deck, probe " << i;
  }
}

TEST(SolidValidity, ProbesAboveAndBelowAThinDoubleSidedDeckStayValid) {
  scene::Scene s;
  add_ground(s, 0.0f);
  add_quad(s, add_material(s, {0.4f, 0.4f, 0.4f}, {}, kDoubleSided), {-10.0f, 1.0f, -10.0f}, {0.0f, 0.0f, 20.0f},
           {20.0f, 0.0f, 0.0f});
  finish(s);
  // y = 0.5 (between the ground and the deck, in open air) and 1.5 (on the deck).
  const auto valid = validity_of(s, grid_volume("deck", {0, 1.0f, 0}, {4, 0.5f, 0.5f}, {3, 2, 1}));
  ASSERT_EQ(valid.size(), 6u);
  for (std::size_t i = 0; i < valid.size(); ++i) EXPECT_EQ(valid[i], 1) << "probe " << i;
}

// A square tube along z with walls 1 m thick (outer half size 3, inner 2), closed at both ends
// by annular caps: one closed double-sided solid, with a free passage through its middle.
scene::Scene thick_tube() {
  scene::Scene s;
  const auto m = add_material(s, {0.5f, 0.5f, 0.5f}, {}, kDoubleSided);
  const float o = 3.0f, n = 2.0f, z0 = -10.0f, z1 = 10.0f;
  // The square's corners counter-clockwise seen from +z.
  const std::array<Vec3, 4> outer = {Vec3{o, -o, 0}, Vec3{o, o, 0}, Vec3{-o, o, 0}, Vec3{-o, -o, 0}};
  const std::array<Vec3, 4> inner = {Vec3{n, -n, 0}, Vec3{n, n, 0}, Vec3{-n, n, 0}, Vec3{-n, -n, 0}};
  const auto at = [](const Vec3& p, float z) { return Vec3{p.x, p.y, z}; };
  std::vector<std::array<Vec3, 4>> quads;
  for (std::size_t k = 0; k < 4; ++k) {
    const std::size_t l = (k + 1) % 4;
    // Outer wall facing out, inner wall facing the passage.
    quads.push_back({at(outer[k], z0), at(outer[l], z0), at(outer[l], z1), at(outer[k], z1)});
    quads.push_back({at(inner[l], z0), at(inner[k], z0), at(inner[k], z1), at(inner[l], z1)});
    // The caps: facing +z at z1, -z at z0.
    quads.push_back({at(outer[k], z1), at(outer[l], z1), at(inner[l], z1), at(inner[k], z1)});
    quads.push_back({at(outer[l], z0), at(outer[k], z0), at(inner[k], z0), at(inner[l], z0)});
  }
  add_quads(s, m, quads);
  finish(s);
  return s;
}

TEST(SolidValidity, ProbesInsideTheWallsOfAClosedTubeAreInvalidAndItsPassageIsValid) {
  const scene::Scene s = thick_tube();
  // x = -2.5 (in a wall), 0 (the passage), 2.5 (in the other wall), 5 (outside).
  const auto valid = validity_of(s, grid_volume("tube", {1.25f, 0, 0}, {3.75f, 0.5f, 0.5f}, {4, 1, 1}));
  ASSERT_EQ(valid.size(), 4u);
  EXPECT_EQ(valid[0], 0);
  EXPECT_EQ(valid[1], 1);
  EXPECT_EQ(valid[2], 0);
  EXPECT_EQ(valid[3], 1);
}

TEST(SolidValidity, ProbesInsideAnOpenThinTubeStayValid) {
  scene::Scene s;
  const auto m = add_material(s, {0.5f, 0.5f, 0.5f}, {}, kDoubleSided);
  add_quads(s, m,
            {{Vec3{2, -2, -10}, Vec3{2, 2, -10}, Vec3{2, 2, 10}, Vec3{2, -2, 10}},
             {Vec3{2, 2, -10}, Vec3{-2, 2, -10}, Vec3{-2, 2, 10}, Vec3{2, 2, 10}},
             {Vec3{-2, 2, -10}, Vec3{-2, -2, -10}, Vec3{-2, -2, 10}, Vec3{-2, 2, 10}},
             {Vec3{-2, -2, -10}, Vec3{2, -2, -10}, Vec3{2, -2, 10}, Vec3{-2, -2, 10}}});
  finish(s);
  // x = 0, 1.5 (inside), 3 (outside).
  const auto valid = validity_of(s, grid_volume("tube", {1.5f, 0, 0}, {1.5f, 0.5f, 0.5f}, {3, 1, 1}));
  ASSERT_EQ(valid.size(), 3u);
  for (std::size_t i = 0; i < valid.size(); ++i) EXPECT_EQ(valid[i], 1) << "probe " << i;
}

TEST(SolidValidity, ProbesAmongFoliageCardsStayValid) {
  scene::Scene s;
  add_ground(s, 0.0f);
  const auto leaves = add_foliage_material(s);
  // A tree's three crossed cards around the y axis, 5 m wide, from 1 to 6 m up.
  for (int k = 0; k < 3; ++k) {
    const float a = static_cast<float>(k) * kPi / 3.0f;
    const Vec3 half{2.5f * std::cos(a), 0.0f, 2.5f * std::sin(a)};
    add_card(s, leaves, Vec3{0, 1, 0} - half, half * 2.0f, {0, 5, 0}, 8.0f);
  }
  // A hedge: a closed cube of cards, 2 m, beside it.
  const Vec3 lo{4, 0.5f, -1}, hi{6, 2.5f, 1};
  const Vec3 X{2, 0, 0}, Y{0, 2, 0}, Z{0, 0, 2};
  add_card(s, leaves, {hi.x, lo.y, lo.z}, Y, Z, 4.0f);
  add_card(s, leaves, lo, Z, Y, 4.0f);
  add_card(s, leaves, {lo.x, hi.y, lo.z}, Z, X, 4.0f);
  add_card(s, leaves, lo, X, Z, 4.0f);
  add_card(s, leaves, {lo.x, lo.y, hi.z}, X, Y, 4.0f);
  add_card(s, leaves, lo, Y, X, 4.0f);
  finish(s);
  // Probes between the cards (x = 0.3, 1.7), beside them (3.1) and in the hedge (4.5, 5.9).
  const auto valid = validity_of(s, grid_volume("tree", {3.1f, 1.5f, 0.2f}, {2.8f, 0.5f, 0.5f}, {5, 1, 1}));
  ASSERT_EQ(valid.size(), 5u);
  for (std::size_t i = 0; i < valid.size(); ++i) EXPECT_EQ(valid[i], 1) << "probe " << i;
}

TEST(SolidValidity, ProbesAboveAndUnderBlendedWaterStayValid) {
  scene::Scene s;
  add_ground(s, -3.0f);  // the lake bed
  // The water body: a closed double-sided box, blended, mostly opaque to rays (alpha 0.8).
  const auto water = add_material(s, {0.05f, 0.1f, 0.15f}, {}, kDoubleSided);
  s.materials[water].alpha_mode = scene::AlphaMode::blend;
  s.materials[water].base_color_factor.a = 0.8f;
  add_box(s, water, {-10, -3.0f, -10}, {10, 0, 10}, false);
  finish(s);
  // y = -0.5 (under the surface) and 0.5 (above it).
  const auto valid = validity_of(s, grid_volume("lake", {0, 0, 0}, {2, 0.5f, 0.5f}, {3, 2, 1}));
  ASSERT_EQ(valid.size(), 6u);
  for (std::size_t i = 0; i < valid.size(); ++i) EXPECT_EQ(valid[i], 1) << "probe " << i;
}

TEST(SolidValidity, ARoomModelledFromInsideKeepsItsProbesAndABlockInItDoesNot) {
  scene::Scene s;
  const auto m = add_material(s, {0.6f, 0.6f, 0.6f}, {}, kDoubleSided);
  add_box(s, m, {-4, -4, -4}, {4, 4, 4}, /*inward=*/true);
  add_box(s, m, {-1, -1, -1}, {1, 1, 1}, /*inward=*/false);
  finish(s);
  // x = -3, -1.5 (in the room), 0 (in the block), 1.5, 3 (in the room).
  const auto valid = validity_of(s, grid_volume("room", {0, 0, 0}, {3, 0.5f, 0.5f}, {5, 1, 1}));
  ASSERT_EQ(valid.size(), 5u);
  EXPECT_EQ(valid[0], 1);
  EXPECT_EQ(valid[1], 1);
  EXPECT_EQ(valid[2], 0);
  EXPECT_EQ(valid[3], 1);
  EXPECT_EQ(valid[4], 1);
}

TEST(SolidValidity, APocketSmallerThanACellIsEnclosedWhenItsEdgesDoNotPairUp) {
  scene::Scene s;
  const auto m = add_material(s, {0.5f, 0.5f, 0.5f}, {}, kDoubleSided);
  // A 0.6 m box whose top is split in two (a T-junction on two of its edges): watertight, but
  // not a closed solid by edge matching.
  const float h = 0.3f;
  add_quads(s, m,
            {{Vec3{h, -h, -h}, Vec3{h, h, -h}, Vec3{h, h, h}, Vec3{h, -h, h}},
             {Vec3{-h, -h, h}, Vec3{-h, h, h}, Vec3{-h, h, -h}, Vec3{-h, -h, -h}},
             {Vec3{-h, -h, h}, Vec3{h, -h, h}, Vec3{h, h, h}, Vec3{-h, h, h}},
             {Vec3{h, -h, -h}, Vec3{-h, -h, -h}, Vec3{-h, h, -h}, Vec3{h, h, -h}},
             {Vec3{-h, -h, -h}, Vec3{h, -h, -h}, Vec3{h, -h, h}, Vec3{-h, -h, h}},
             {Vec3{-h, h, h}, Vec3{0, h, h}, Vec3{0, h, -h}, Vec3{-h, h, -h}},
             {Vec3{0, h, h}, Vec3{h, h, h}, Vec3{h, h, -h}, Vec3{0, h, -h}}});
  add_ground(s, -1.0f);
  finish(s);
  EXPECT_TRUE(ClosedSolids::find(s).empty());
  // x = 0 (inside the pocket) and 1.5 (outside); cells of 1.5 x 2 x 2 m, so enclosure is 0.75 m.
  const auto valid = validity_of(s, grid_volume("pocket", {0.75f, 0, 0}, {0.75f, 1, 1}, {2, 1, 1}));
  ASSERT_EQ(valid.size(), 2u);
  EXPECT_EQ(valid[0], 0);
  EXPECT_EQ(valid[1], 1);
}

TEST(SolidValidity, InvalidProbesAreCountedByTheirReason) {
  VolumeReport deck;
  validity_of(thick_deck(), grid_volume("deck", {0, 0.7f, 0}, {4, 1.05f, 0.5f}, {3, 3, 1}), detection_settings(),
              &deck);
  EXPECT_EQ(deck.inside_solid, 3u);
  EXPECT_EQ(deck.inside_geometry, 0u);
  EXPECT_EQ(deck.enclosed, 0u);
  EXPECT_EQ(deck.invalid_found(), 3u);
  // With the test off, as before it: the double-sided deck hides its inside.
  BakeSettings off = detection_settings();
  off.validity.detect_solids = false;
  off.validity.enclosure_cells = 0.0f;
  validity_of(thick_deck(), grid_volume("deck", {0, 0.7f, 0}, {4, 1.05f, 0.5f}, {3, 3, 1}), off, &deck);
  EXPECT_EQ(deck.invalid_found(), 0u);
}

TEST(SolidValidity, AProbeJustInsideASolidIsRelocatedOutAndADeepOneIsFilled) {
  scene::Scene s;
  add_ground(s, -3.0f);
  add_box(s, add_material(s, {0.4f, 0.4f, 0.4f}, {}, kDoubleSided), {-10, 0, -10}, {10, 2, 10}, false);
  finish(s);
  // y = 1.0 (1 m deep), 1.8 (0.2 m under the top) and 2.6 (above); 0.8 m cells, so a probe
  // may move 0.36 m.
  BakeSettings st = detection_settings();
  st.validity.relocate = true;
  st.validity.fill = true;
  VolumeReport vr;
  const auto valid = validity_of(s, grid_volume("deck", {0, 1.8f, 0}, {1, 0.8f, 0.5f}, {2, 3, 1}), st, &vr);
  ASSERT_EQ(valid.size(), 6u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(valid[static_cast<std::size_t>(i)], 0) << "deep inside, probe " << i;
    EXPECT_EQ(valid[static_cast<std::size_t>(2 + i)], 1) << "relocated out through the top, probe " << i;
    EXPECT_EQ(valid[static_cast<std::size_t>(4 + i)], 1) << "above, probe " << i;
  }
  EXPECT_EQ(vr.invalid_found(), 4u);
  EXPECT_EQ(vr.relocated, 2u);
  EXPECT_EQ(vr.filled, 2u);
}

// The closed-solid finder on its own.
TEST(ClosedSolids, FindsClosedConsistentlyWoundSetsAcrossMeshes) {
  {
    scene::Scene s;  // a box of six quads, each its own mesh, two materials
    const auto a = add_material(s, {0.5f, 0.5f, 0.5f});
    const auto b = add_material(s, {0.5f, 0.5f, 0.5f}, {}, kDoubleSided);
    add_box(s, a, {0, 0, 0}, {1, 2, 3}, false);
    for (std::size_t m = 0; m < 3; ++m) s.meshes[m].material = b;
    add_quad(s, a, {5, 0, 0}, {1, 0, 0}, {0, 0, 1});  // an open quad beside it
    finish(s);
    const ClosedSolids solids = ClosedSolids::find(s);
    EXPECT_EQ(solids.count(), 1u);
    for (std::uint32_t m = 0; m < 6; ++m) EXPECT_EQ(solids.solid(m, 0), 0u);
    EXPECT_EQ(solids.solid(6, 0), kNoSolid);
  }
  {
    scene::Scene s;  // one face turned round: mixed winding is no solid
    const auto a = add_material(s, {0.5f, 0.5f, 0.5f}, {}, kDoubleSided);
    add_box(s, a, {0, 0, 0}, {1, 1, 1}, false);
    std::swap(s.meshes[2].indices[1], s.meshes[2].indices[2]);
    std::swap(s.meshes[2].indices[4], s.meshes[2].indices[5]);
    finish(s);
    EXPECT_TRUE(ClosedSolids::find(s).empty());
  }
  {
    scene::Scene s;  // a cut-out box bounds nothing
    const auto leaves = add_foliage_material(s);
    add_box(s, leaves, {0, 0, 0}, {1, 1, 1}, false);
    for (scene::Mesh& m : s.meshes) m.uvs[0] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    finish(s);
    EXPECT_TRUE(ClosedSolids::find(s).empty());
  }
  EXPECT_EQ(ClosedSolids::find(thick_tube()).count(), 1u);
}

// The track generator's hard cases, probed where real exports go wrong: under a thick double-sided deck, in a thin open
// tunnel, over water.
TEST(SolidValidity, TrackHardCasesAreFoundWhereTheyShouldBe) {
  scene::TrackSettings ts;
  ts.length_m = 400.0f;
  ts.seed = 7;
  ts.prop_density = 0.0f;
  ts.double_sided_deck = true;
  ts.open_tunnel = true;
  ts.bridge_over_water = true;
  const scene::TrackWorld track = scene::generate_track(ts).value();
  ASSERT_GT(track.bridge.s_end, track.bridge.s_begin);
  const ClosedSolids solids = ClosedSolids::find(track.scene);
  ASSERT_FALSE(solids.empty());
  auto tracer = Tracer::create(track.scene);
  ASSERT_TRUE(tracer.ok());
  ValiditySettings vs;
  std::uint64_t key = 1;
  const auto reason_at = [&](float s, float lateral, float height) {
    const scene::TrackFrame f = track.centreline.frame(s);
    const Vec3 p = track.centreline.surface_point(s, lateral) + f.up * height;
    RayCounts counts;
    CaptureStats stats = survey_probe(**tracer, p, 8, kInfinity, ++key, counts, 0.5f);
    survey_solids(**tracer, solids, p, ++key, stats, counts);
    return classify_probe(stats, vs);
  };
  const scene::TrackTunnel& tunnel = track.tunnels[0];
  for (const float s :
       {20.0f, 0.5f * (tunnel.s_begin + tunnel.s_end), 0.5f * (track.bridge.s_begin + track.bridge.s_end)}) {
    SCOPED_TRACE(s);
    // Half a metre under the asphalt: inside the double-sided deck.
    EXPECT_EQ(reason_at(s, 0.0f, -0.5f), InvalidReason::inside_solid);
    EXPECT_EQ(reason_at(s, 3.0f, -0.7f), InvalidReason::inside_solid);
    // Over the road: free.
    EXPECT_EQ(reason_at(s, 0.0f, 1.5f), InvalidReason::none);
  }
  // Outside the open tunnel's thin wall, and under the bridge's deck above the water: free.
  const float mid = 0.5f * (tunnel.s_begin + tunnel.s_end);
  EXPECT_EQ(reason_at(mid, tunnel.half_width + 0.5f, 1.5f), InvalidReason::none);
  const float bridge = 0.5f * (track.bridge.s_begin + track.bridge.s_end);
  const float under = track.bridge.water_y + 0.5f - track.centreline.frame(bridge).position.y;
  ASSERT_LT(under, -ts.deck_thickness_m - 0.3f) << "the water must lie well under the deck";
  EXPECT_EQ(reason_at(bridge, 0.0f, under), InvalidReason::none);
}

}  // namespace
}  // namespace probekit::bake
