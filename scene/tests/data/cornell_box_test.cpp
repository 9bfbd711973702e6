// Import of ../shared/data/scenes/cornell-box/CornellBox-Original.gltf (see its README.md):
// eight meshes, 36 triangles, the measured albedos, the light's radiance through
// KHR_materials_emissive_strength, and every wall facing into the box.
#include <gtest/gtest.h>

#include "probekit/scene/gltf_import.h"
#include "probekit/scene/surface.h"
#include "probekit/testing/shared_data.h"

namespace probekit::scene {
namespace {

const char* kFile = "data/scenes/cornell-box/CornellBox-Original.gltf";

const Mesh& mesh_named(const Scene& s, const std::string& name) {
  for (const Mesh& m : s.meshes) {
    if (m.name == name + "/" + name) return m;
  }
  ADD_FAILURE() << "no mesh " << name;
  return s.meshes.front();
}

TEST(CornellBox, ImportsGeometryMaterialsAndTheLight) {
  PROBEKIT_REQUIRE_SHARED(kFile);
  auto imported = import_gltf(probekit::testing::shared_path(kFile));
  ASSERT_TRUE(imported.ok()) << imported.error().to_string();
  const Scene& s = *imported;
  ASSERT_TRUE(validate_scene(s).ok());
  EXPECT_EQ(s.meshes.size(), 8u);
  EXPECT_EQ(s.triangle_count(), 36u);
  EXPECT_TRUE(s.report.warnings.empty());
  EXPECT_TRUE(s.lights.empty());  // the light is an emissive quad
  const Vec3 lo{-1.02f, 0.0f, -1.04f}, hi{1.0f, 1.99f, 0.99f};
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(s.bounds.min[a], lo[a], 1e-6f);
    EXPECT_NEAR(s.bounds.max[a], hi[a], 1e-6f);
  }
  struct Wall {
    const char* name;
    Vec3 normal;  // into the box
    Rgba albedo;
  };
  const Wall walls[] = {
      {"floor", {0, 1, 0}, {0.725f, 0.71f, 0.68f, 1}},      {"ceiling", {0, -1, 0}, {0.725f, 0.71f, 0.68f, 1}},
      {"backWall", {0, 0, 1}, {0.725f, 0.71f, 0.68f, 1}},   {"leftWall", {1, 0, 0}, {0.63f, 0.065f, 0.05f, 1}},
      {"rightWall", {-1, 0, 0}, {0.14f, 0.45f, 0.091f, 1}}, {"light", {0, -1, 0}, {0.78f, 0.78f, 0.78f, 1}}};
  for (const Wall& w : walls) {
    const Mesh& m = mesh_named(s, w.name);
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
      const SurfacePoint p = surface_point(m, t, 0.25f, 0.25f);
      EXPECT_GT(dot(p.geometric_normal, w.normal), 0.999f) << w.name << " triangle " << t;
      EXPECT_GT(dot(p.shading_normal, w.normal), 0.999f) << w.name << " triangle " << t;
    }
    const Rgba c = base_color(s, s.materials[m.material], surface_point(m, 0, 0.25f, 0.25f));
    EXPECT_NEAR(c.r, w.albedo.r, 1e-6f) << w.name;
    EXPECT_NEAR(c.g, w.albedo.g, 1e-6f) << w.name;
    EXPECT_NEAR(c.b, w.albedo.b, 1e-6f) << w.name;
  }
  // The light keeps the radiance Ke = (17, 12, 4) of the original .mtl.
  const Mesh& light = mesh_named(s, "light");
  const Material& lm = s.materials[light.material];
  EXPECT_FLOAT_EQ(lm.emissive_strength, 17.0f);
  const Vec3 e = emission(s, lm, surface_point(light, 0, 0.3f, 0.3f));
  EXPECT_NEAR(e.x, 17.0f, 1e-4f);
  EXPECT_NEAR(e.y, 12.0f, 1e-4f);
  EXPECT_NEAR(e.z, 4.0f, 1e-4f);
  std::size_t emissive = 0;
  for (const Material& m : s.materials) emissive += m.emissive() ? 1 : 0;
  EXPECT_EQ(emissive, 1u);
  // The blocks stand on the floor, inside the box.
  for (const char* block : {"shortBox", "tallBox"}) {
    const Mesh& m = mesh_named(s, block);
    EXPECT_EQ(m.triangle_count(), 12u) << block;
    EXPECT_NEAR(m.bounds.min.y, 0.0f, 1e-6f) << block;
  }
  EXPECT_NEAR(mesh_named(s, "tallBox").bounds.max.y, 1.2f, 1e-6f);
  EXPECT_NEAR(mesh_named(s, "shortBox").bounds.max.y, 0.6f, 1e-6f);
}

}  // namespace
}  // namespace probekit::scene
