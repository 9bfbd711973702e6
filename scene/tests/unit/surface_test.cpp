// Hit-point interpolation and material lookups (surface.h) on hand-built meshes.
#include "probekit/scene/surface.h"

#include <cmath>

#include <gtest/gtest.h>

namespace probekit::scene {
namespace {

Mesh triangle() {
  Mesh m;
  m.positions = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}};
  m.indices = {0, 1, 2};
  return m;
}

TEST(SurfacePoint, InterpolatesWithEmbreeBarycentrics) {
  Mesh m = triangle();
  m.uvs[0] = {{0, 0}, {1, 0}, {0, 1}};
  m.colors = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 0}};
  const SurfacePoint p = surface_point(m, 0, 0.25f, 0.5f);  // 0.25 of p1, 0.5 of p2
  EXPECT_EQ(p.position, (Vec3{0.5f, 1.0f, 0.0f}));
  EXPECT_EQ(p.geometric_normal, (Vec3{0, 0, 1}));
  EXPECT_EQ(p.shading_normal, (Vec3{0, 0, 1}));  // no normals: the geometric one
  EXPECT_FLOAT_EQ(p.uv[0].u, 0.25f);
  EXPECT_FLOAT_EQ(p.uv[0].v, 0.5f);
  EXPECT_EQ(p.uv[1], Uv{});
  EXPECT_FLOAT_EQ(p.color.r, 0.25f);
  EXPECT_FLOAT_EQ(p.color.g, 0.25f);
  EXPECT_FLOAT_EQ(p.color.b, 0.5f);
  EXPECT_FLOAT_EQ(p.color.a, 0.5f);
}

TEST(SurfacePoint, InterpolatesNormalsAndFallsBackWhenTheyCancel) {
  Mesh m = triangle();
  const float r = std::sqrt(0.5f);
  m.normals = {{r, 0, r}, {-r, 0, r}, {0, 0, 1}};
  SurfacePoint p = surface_point(m, 0, 0.5f, 0.0f);  // half way between the first two
  EXPECT_NEAR(p.shading_normal.x, 0.0f, 1e-6f);
  EXPECT_NEAR(p.shading_normal.z, 1.0f, 1e-6f);
  m.normals = {{1, 0, 0}, {-1, 0, 0}, {0, 0, 1}};
  p = surface_point(m, 0, 0.5f, 0.0f);
  EXPECT_EQ(p.shading_normal, p.geometric_normal);
}

TEST(Materials, CombineFactorsTexturesAndVertexColours) {
  Scene scene;
  TextureImage t;
  t.image = {1, 1, {255, 255, 255, 64}};
  t.encoding = ColorEncoding::srgb;
  scene.textures.push_back(t);
  Material m;
  m.base_color_factor = {0.5f, 1.0f, 1.0f, 1.0f};
  m.base_color_texture.texture = 0;
  m.alpha_mode = AlphaMode::mask;
  m.alpha_cutoff = 0.3f;
  m.emissive_factor = {1, 0.5f, 0};
  m.emissive_strength = 4;
  Mesh mesh = triangle();
  mesh.uvs[0] = {{0, 0}, {1, 0}, {0, 1}};
  mesh.colors = {{1, 1, 1, 1}, {1, 1, 1, 1}, {1, 1, 1, 1}};
  const SurfacePoint p = surface_point(mesh, 0, 0.2f, 0.2f);
  const Rgba c = base_color(scene, m, p);
  EXPECT_FLOAT_EQ(c.r, 0.5f);
  EXPECT_NEAR(c.a, 64.0f / 255.0f, 1e-6f);
  EXPECT_TRUE(is_cut_out(scene, m, p));  // 0.25 < 0.3
  m.alpha_cutoff = 0.2f;
  EXPECT_FALSE(is_cut_out(scene, m, p));
  m.alpha_mode = AlphaMode::blend;
  m.alpha_cutoff = 0.9f;
  EXPECT_FALSE(is_cut_out(scene, m, p));  // only MASK cuts out
  EXPECT_EQ(emission(scene, m, p), (Vec3{4, 2, 0}));
  m.emissive_texture.texture = 0;  // white texture: the same emission
  EXPECT_EQ(emission(scene, m, p), (Vec3{4, 2, 0}));
}

TEST(Scene, ValidateSceneCatchesBrokenInvariants) {
  Scene scene;
  scene.materials.push_back(Material{});
  scene.meshes.push_back(triangle());
  update_bounds(scene);
  ASSERT_TRUE(validate_scene(scene).ok());
  EXPECT_EQ(scene.bounds.max, (Vec3{2, 2, 0}));
  Scene broken = scene;
  broken.meshes[0].indices[2] = 7;
  EXPECT_EQ(validate_scene(broken).error().element, "meshes[0].indices");
  broken = scene;
  broken.meshes[0].material = 3;
  EXPECT_EQ(validate_scene(broken).error().element, "meshes[0].material");
  broken = scene;
  broken.meshes[0].positions.push_back({5, 5, 5});  // unused vertex
  EXPECT_FALSE(validate_scene(broken).ok());
  broken = scene;
  broken.meshes[0].normals = {{0, 0, 2}, {0, 0, 1}, {0, 0, 1}};
  EXPECT_FALSE(validate_scene(broken).ok());
  broken = scene;
  broken.materials[0].base_color_texture.texture = 0;  // no textures
  EXPECT_EQ(validate_scene(broken).error().element, "materials[0].base_color_texture");
}

}  // namespace
}  // namespace probekit::scene
