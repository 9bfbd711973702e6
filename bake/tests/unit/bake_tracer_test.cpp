// The Embree tracer: closest hits, front and back faces, double-sided materials, alpha-mask
// cut-outs, occlusion, the stream interface and surface interactions.
#include <vector>

#include <gtest/gtest.h>

#include "bake_test_scenes.h"
#include "probekit/bake/tracer.h"

namespace probekit::bake {
namespace {

using testing::add_material;
using testing::add_quad;
using testing::finish;

// A unit quad in the plane z = 0 facing +Z, spanning [0, 1]^2 in x and y.
scene::Scene one_quad(bool double_sided) {
  scene::Scene s;
  const auto m = add_material(s, {0.5f, 0.25f, 1.0f}, {}, double_sided);
  add_quad(s, m, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  finish(s);
  return s;
}

Ray ray(const Vec3& o, const Vec3& d) {
  Ray r;
  r.origin = o;
  r.direction = normalize(d);
  return r;
}

TEST(Tracer, FindsTheClosestHitAndItsFace) {
  const scene::Scene s = one_quad(false);
  auto tracer = Tracer::create(s);
  ASSERT_TRUE(tracer.ok()) << tracer.error().to_string();
  const Tracer& t = **tracer;
  const Hit front = t.intersect(ray({0.25f, 0.5f, 2.0f}, {0, 0, -1}));
  ASSERT_TRUE(front.valid());
  EXPECT_EQ(front.mesh, 0u);
  EXPECT_NEAR(front.t, 2.0f, 1e-5f);
  const SurfaceInteraction si = t.interaction({0, 0, -1}, front);
  EXPECT_TRUE(si.front_face);
  EXPECT_FALSE(si.back_face_black);
  EXPECT_NEAR(si.position.x, 0.25f, 1e-5f);
  EXPECT_NEAR(si.position.y, 0.5f, 1e-5f);
  EXPECT_NEAR(si.geometric_normal.z, 1.0f, 1e-6f);
  EXPECT_NEAR(si.albedo.y, 0.25f, 1e-6f);

  const Hit back = t.intersect(ray({0.25f, 0.5f, -1.0f}, {0, 0, 1}));
  ASSERT_TRUE(back.valid());
  const SurfaceInteraction sb = t.interaction({0, 0, 1}, back);
  EXPECT_FALSE(sb.front_face);
  EXPECT_TRUE(sb.back_face_black);  // single-sided: the inside of geometry
  EXPECT_EQ(sb.albedo.x, 0.0f);

  EXPECT_FALSE(t.intersect(ray({2.0f, 0.5f, 1.0f}, {0, 0, -1})).valid());
  EXPECT_FALSE(t.intersect(ray({0.5f, 0.5f, 1.0f}, {0, 0, 1})).valid());
}

TEST(Tracer, DoubleSidedSurfacesShadeTheirBackFace) {
  const scene::Scene s = one_quad(true);
  auto tracer = Tracer::create(s);
  ASSERT_TRUE(tracer.ok());
  const Hit back = (*tracer)->intersect(ray({0.5f, 0.5f, -1.0f}, {0, 0, 1}));
  ASSERT_TRUE(back.valid());
  const SurfaceInteraction si = (*tracer)->interaction({0, 0, 1}, back);
  EXPECT_FALSE(si.front_face);
  EXPECT_FALSE(si.back_face_black);
  EXPECT_NEAR(si.geometric_normal.z, -1.0f, 1e-6f);  // turned towards the ray
  EXPECT_NEAR(si.shading_normal.z, -1.0f, 1e-6f);
  EXPECT_NEAR(si.albedo.x, 0.5f, 1e-6f);
}

TEST(Tracer, OcclusionRespectsTheSegment) {
  const scene::Scene s = one_quad(false);
  auto tracer = Tracer::create(s);
  ASSERT_TRUE(tracer.ok());
  Ray r = ray({0.5f, 0.5f, 1.0f}, {0, 0, -1});
  r.tfar = 2.0f;
  EXPECT_TRUE((*tracer)->occluded(r));
  r.tfar = 0.5f;  // stops before the quad
  EXPECT_FALSE((*tracer)->occluded(r));
}

TEST(Tracer, AlphaMaskCutsHolesInBothRayKinds) {
  scene::Scene s;
  const auto m = add_material(s, {1, 1, 1});
  s.materials[m].alpha_mode = scene::AlphaMode::mask;
  s.materials[m].alpha_cutoff = 0.5f;
  s.materials[m].base_color_texture.texture = 0;
  s.materials[m].base_color_texture.sampler.filter = scene::TextureFilter::nearest;
  s.materials[m].base_color_texture.sampler.wrap_s = scene::WrapMode::clamp_to_edge;
  s.materials[m].base_color_texture.sampler.wrap_t = scene::WrapMode::clamp_to_edge;
  scene::TextureImage tex;
  tex.name = "mask";
  tex.image.width = 2;
  tex.image.height = 1;
  tex.image.pixels = {255, 255, 255, 0, /* right texel opaque */ 255, 255, 255, 255};
  s.textures.push_back(tex);
  add_quad(s, m, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  s.meshes[0].uvs[0] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  // An opaque floor behind the quad, so a ray through the hole still hits something.
  const auto floor = add_material(s, {0.1f, 0.1f, 0.1f});
  add_quad(s, floor, {-5, -5, -1}, {10, 0, 0}, {0, 10, 0});
  finish(s);
  auto tracer = Tracer::create(s);
  ASSERT_TRUE(tracer.ok()) << tracer.error().to_string();
  const Tracer& t = **tracer;
  const Hit hole = t.intersect(ray({0.25f, 0.5f, 1.0f}, {0, 0, -1}));
  ASSERT_TRUE(hole.valid());
  EXPECT_EQ(hole.mesh, 1u);  // through the cut-out to the floor
  EXPECT_NEAR(hole.t, 2.0f, 1e-5f);
  const Hit solid = t.intersect(ray({0.75f, 0.5f, 1.0f}, {0, 0, -1}));
  ASSERT_TRUE(solid.valid());
  EXPECT_EQ(solid.mesh, 0u);
  Ray shadow = ray({0.25f, 0.5f, 1.0f}, {0, 0, -1});
  shadow.tfar = 1.5f;  // to just above the floor
  EXPECT_FALSE(t.occluded(shadow));
  shadow.origin.x = 0.75f;
  EXPECT_TRUE(t.occluded(shadow));

  // The stream interface gives the same answers as single rays.
  std::vector<RTCRayHit> rays(64);
  for (int i = 0; i < 64; ++i) {
    RTCRayHit& rh = rays[static_cast<std::size_t>(i)];
    rh = {};
    rh.ray.org_x = (static_cast<float>(i) + 0.5f) / 64.0f;
    rh.ray.org_y = 0.5f;
    rh.ray.org_z = 1.0f;
    rh.ray.dir_z = -1.0f;
    rh.ray.tfar = kInfinity;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  }
  t.intersect(rays, RayCoherence::coherent);
  for (int i = 0; i < 64; ++i) EXPECT_EQ(rays[static_cast<std::size_t>(i)].hit.geomID, i < 32 ? 1u : 0u) << i;
}

TEST(Tracer, AlbedoAndEmissionMultiplyFactorTextureAndVertexColour) {
  scene::Scene s;
  const auto m = add_material(s, {0.5f, 1.0f, 1.0f}, {2.0f, 2.0f, 2.0f});
  s.materials[m].base_color_texture.texture = 0;
  scene::TextureImage tex;
  tex.image.width = 1;
  tex.image.height = 1;
  tex.image.pixels = {255, 188, 0, 255};  // sRGB 188 is linear 0.5
  tex.encoding = scene::ColorEncoding::srgb;
  s.textures.push_back(tex);
  add_quad(s, m, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  s.meshes[0].colors.assign(4, scene::Rgba{1.0f, 1.0f, 0.5f, 1.0f});
  finish(s);
  auto tracer = Tracer::create(s);
  ASSERT_TRUE(tracer.ok());
  const Hit h = (*tracer)->intersect(ray({0.5f, 0.5f, 1.0f}, {0, 0, -1}));
  ASSERT_TRUE(h.valid());
  const SurfaceInteraction si = (*tracer)->interaction({0, 0, -1}, h);
  EXPECT_NEAR(si.albedo.x, 0.5f, 1e-3f);
  EXPECT_NEAR(si.albedo.y, scene::srgb8_to_linear(188), 1e-3f);
  EXPECT_NEAR(si.albedo.z, 0.0f, 1e-6f);
  EXPECT_NEAR(si.emission.x, 2.0f, 1e-5f);
}

TEST(Tracer, EmptyScenesTraceToMisses) {
  scene::Scene s;
  s.source = "empty";
  auto tracer = Tracer::create(s);
  ASSERT_TRUE(tracer.ok());
  EXPECT_FALSE((*tracer)->intersect(ray({0, 0, 0}, {0, 1, 0})).valid());
  EXPECT_FALSE((*tracer)->first_error().has_value());
}

TEST(Tracer, RefusesToBuildBeyondItsMemoryLimit) {
  const scene::Scene s = one_quad(false);
  TracerOptions options;
  options.memory_limit_bytes = 16;  // Embree's first allocation exceeds this
  auto tracer = Tracer::create(s, options);
  ASSERT_FALSE(tracer.ok());
  EXPECT_EQ(tracer.error().kind, ErrorKind::out_of_memory) << tracer.error().to_string();
}

}  // namespace
}  // namespace probekit::bake
