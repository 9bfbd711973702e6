// Import of the Khronos glTF sample assets in ../shared/data/scenes/khronos-gltf-sample-assets:
// counts, bounds, materials, emissive strength, texture decoding and encodings, lights,
// instancing and orientation.
//
// Expected counts and bounds come from an independent flattening of each file (a short Python
// script: default scene, TRS/matrix hierarchy, EXT_mesh_gpu_instancing, triangles with exactly
// zero area in double precision counted as degenerate), not from this importer; texel values
// from a hand-written PNG decoder. They are quoted with the file they belong to.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "probekit/scene/gltf_import.h"
#include "probekit/scene/surface.h"
#include "probekit/testing/shared_data.h"

namespace probekit::scene {
namespace {

const std::string kDir = "data/scenes/khronos-gltf-sample-assets/";

Scene load(const std::string& relative) {
  auto scene = import_gltf(probekit::testing::shared_path(kDir + relative));
  EXPECT_TRUE(scene.ok()) << scene.error().to_string();
  if (!scene.ok()) return {};
  auto valid = validate_scene(*scene);
  EXPECT_TRUE(valid.ok()) << valid.error().to_string();
  return std::move(*scene);
}

void expect_bounds(const Scene& s, const Vec3& lo, const Vec3& hi, float eps = 1e-4f) {
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(s.bounds.min[a], lo[a], eps) << "axis " << a;
    EXPECT_NEAR(s.bounds.max[a], hi[a], eps) << "axis " << a;
  }
}

Vec3 centroid(const Mesh& m, std::size_t t) {
  return (m.positions[m.indices[3 * t]] + m.positions[m.indices[3 * t + 1]] + m.positions[m.indices[3 * t + 2]]) *
         (1.0f / 3.0f);
}

// Every triangle's winding (geometric normal) agrees with the file's vertex normals.
void expect_winding_matches_normals(const Scene& s) {
  for (const Mesh& m : s.meshes) {
    ASSERT_FALSE(m.normals.empty()) << m.name;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
      const SurfacePoint p = surface_point(m, t, 1.0f / 3.0f, 1.0f / 3.0f);
      EXPECT_GT(dot(p.geometric_normal, p.shading_normal), 0.9f) << m.name << " triangle " << t;
    }
  }
}

// A convex solid: every face points away from its centre (the middle of its bounds).
void expect_faces_point_outwards(const Mesh& m) {
  const Vec3 centre = (m.bounds.min + m.bounds.max) * 0.5f;
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const SurfacePoint p = surface_point(m, t, 1.0f / 3.0f, 1.0f / 3.0f);
    EXPECT_GT(dot(p.geometric_normal, centroid(m, t) - centre), 0.0f) << m.name << " triangle " << t;
  }
}

// The mesh whose name (node name/mesh name) starts with `prefix`.
const Mesh* find_mesh(const Scene& s, const std::string& prefix) {
  for (const Mesh& m : s.meshes) {
    if (m.name.rfind(prefix, 0) == 0) return &m;
  }
  ADD_FAILURE() << "no mesh " << prefix;
  return nullptr;
}

TEST(KhronosSamples, Box) {
  for (const char* file : {"Box/glTF/Box.gltf", "Box/glTF-Binary/Box.glb"}) {
    PROBEKIT_REQUIRE_SHARED(kDir + file);
    const Scene s = load(file);
    ASSERT_EQ(s.meshes.size(), 1u) << file;
    EXPECT_EQ(s.triangle_count(), 12u);
    expect_bounds(s, {-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f});
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].name, "Red");
    EXPECT_NEAR(s.materials[0].base_color_factor.r, 0.8f, 1e-6f);
    EXPECT_EQ(s.materials[0].base_color_factor.g, 0.0f);
    EXPECT_EQ(s.materials[0].metallic_factor, 0.0f);
    EXPECT_TRUE(s.lights.empty());
    EXPECT_TRUE(s.report.warnings.empty());
    expect_winding_matches_normals(s);
    expect_faces_point_outwards(s.meshes[0]);
    // The root node turns the mesh's +Y into -Z: the face whose centroid is at z = -0.5 faces -Z.
    std::size_t facing_back = 0;
    for (std::size_t t = 0; t < 12; ++t) {
      if (std::fabs(centroid(s.meshes[0], t).z + 0.5f) < 1e-5f) {
        const Vec3 n = surface_point(s.meshes[0], t, 0.3f, 0.3f).geometric_normal;
        EXPECT_NEAR(n.z, -1.0f, 1e-5f);
        ++facing_back;
      }
    }
    EXPECT_EQ(facing_back, 2u);
  }
}

TEST(KhronosSamples, BoxTexturedDecodesItsExternalPng) {
  PROBEKIT_REQUIRE_SHARED(kDir + "BoxTextured/glTF/BoxTextured.gltf");
  const Scene s = load("BoxTextured/glTF/BoxTextured.gltf");
  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.triangle_count(), 12u);
  expect_bounds(s, {-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f});
  expect_winding_matches_normals(s);
  ASSERT_EQ(s.textures.size(), 1u);
  const TextureImage& t = s.textures[0];
  EXPECT_EQ(t.name, "CesiumLogoFlat.png");
  EXPECT_EQ(t.image.width, 256);
  EXPECT_EQ(t.image.height, 256);
  EXPECT_EQ(t.encoding, ColorEncoding::srgb);
  const Material& m = s.materials[0];
  ASSERT_TRUE(m.base_color_texture.present());
  EXPECT_EQ(m.base_color_texture.sampler.wrap_s, WrapMode::repeat);
  EXPECT_EQ(m.base_color_texture.sampler.filter, TextureFilter::linear);
  // Texel (200, 50) of CesiumLogoFlat.png is sRGB (108, 173, 223); (0, 0) is (220, 220, 220).
  auto linear = [](float v) { return std::pow((v / 255.0f + 0.055f) / 1.055f, 2.4f); };
  SurfacePoint p = surface_point(s.meshes[0], 0, 0.2f, 0.2f);
  p.uv[0] = {200.5f / 256.0f, 50.5f / 256.0f};
  const Rgba c = base_color(s, m, p);
  EXPECT_NEAR(c.r, linear(108), 1e-5f);
  EXPECT_NEAR(c.g, linear(173), 1e-5f);
  EXPECT_NEAR(c.b, linear(223), 1e-5f);
  EXPECT_FLOAT_EQ(c.a, 1.0f);
  EXPECT_NEAR(texel(t, 0, 0).r, linear(220), 1e-6f);
}

TEST(KhronosSamples, EmissiveStrength) {
  PROBEKIT_REQUIRE_SHARED(kDir + "EmissiveStrengthTest/glTF-Binary/EmissiveStrengthTest.glb");
  const Scene s = load("EmissiveStrengthTest/glTF-Binary/EmissiveStrengthTest.glb");
  EXPECT_EQ(s.meshes.size(), 6u);
  EXPECT_EQ(s.triangle_count(), 90u);
  expect_bounds(s, {-8.002613f, -6.001067f, -2.0f}, {8.001114f, 4.009398f, 1.998933f});
  for (const auto& [name, strength] : std::vector<std::pair<std::string, float>>{
           {"Emit1", 1.0f}, {"Emit2", 2.0f}, {"Emit4", 4.0f}, {"Emit8", 8.0f}, {"Emit16", 16.0f}}) {
    const auto it =
        std::find_if(s.materials.begin(), s.materials.end(), [&](const Material& m) { return m.name == name; });
    ASSERT_NE(it, s.materials.end()) << name;
    EXPECT_FLOAT_EQ(it->emissive_strength, strength) << name;
    const Vec3 e = it->emission_factor();
    EXPECT_NEAR(e.x, 0.1f * strength, 1e-5f);
    EXPECT_NEAR(e.y, 0.5f * strength, 1e-5f);
    EXPECT_NEAR(e.z, 0.9f * strength, 1e-5f);
  }
  // The cube named Cube16 emits 16 times what Cube1 does, at any point on it.
  const Mesh* bright = find_mesh(s, "Cube16/");
  ASSERT_NE(bright, nullptr);
  EXPECT_NEAR(emission(s, s.materials[bright->material], surface_point(*bright, 0, 0.3f, 0.3f)).z, 0.9f * 16.0f, 1e-4f);
  EXPECT_EQ(s.textures.size(), 1u);  // the backdrop grid
}

TEST(KhronosSamples, LightsPunctualLamp) {
  PROBEKIT_REQUIRE_SHARED(kDir + "LightsPunctualLamp/glTF/LightsPunctualLamp.gltf");
  const Scene s = load("LightsPunctualLamp/glTF/LightsPunctualLamp.gltf");
  EXPECT_EQ(s.meshes.size(), 3u);
  EXPECT_EQ(s.triangle_count(), 6000u);
  expect_bounds(s, {-0.312009f, 0.011062f, -0.361917f}, {0.814978f, 1.874625f, 0.359687f});
  struct Expected {
    const char* name;
    float intensity;
    Vec3 color;
    Vec3 position;
  };
  const Expected expected[] = {
      {"Point", 15.0f, {1.0f, 0.631875f, 0.2390998f}, {0.0462236f, 0.9077973f, 0.0066966f}},
      {"Point.002", 1.5f, {1.0f, 1.0f, 1.0f}, {0.1754562f, -0.7642199f, -0.0057041f}},
      {"Point.003", 80.0f, {0.2122308f, 0.5906190f, 0.5583405f}, {0.1376182f, 2.0669837f, -1.1789864f}},
      {"Point.001", 80.0f, {0.2122308f, 0.5906190f, 0.5583405f}, {0.0442890f, 0.2543644f, -1.2090324f}},
      {"Point.004", 180.0f, {1.0f, 0.6278365f, 0.5012404f}, {0.2920210f, 1.0323999f, 1.5589160f}},
  };
  ASSERT_EQ(s.lights.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const Light& l = s.lights[i];
    EXPECT_EQ(l.name, expected[i].name);
    EXPECT_EQ(l.type, LightType::point);
    EXPECT_FLOAT_EQ(l.intensity, expected[i].intensity);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(l.color[a], expected[i].color[a], 1e-6f);
      EXPECT_NEAR(l.position[a], expected[i].position[a], 1e-6f);
    }
    EXPECT_TRUE(std::isinf(l.range));
    EXPECT_TRUE(l.baked);
    EXPECT_NEAR(l.direction.y, -1.0f, 1e-6f);  // the "_Orientation" nodes turn -Z to -Y
  }
  ASSERT_EQ(s.materials.size(), 3u);
  EXPECT_EQ(s.materials[1].alpha_mode, AlphaMode::blend);
  EXPECT_TRUE(s.materials[0].double_sided);
  EXPECT_TRUE(s.materials[0].emissive_texture.present());
  EXPECT_TRUE(s.materials[0].base_color_texture.present());
  // material0_basecolor.jpeg, material0_emissive.jpeg and material1_basecolor.png; the normal,
  // metallic-roughness and transmission images are not decoded.
  EXPECT_EQ(s.textures.size(), 3u);
  bool warned = false;
  for (const auto& w : s.report.warnings) warned |= w.message.find("KHR_materials_transmission") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(KhronosSamples, MetalRoughSpheresDropsOnlyDegenerateTriangles) {
  PROBEKIT_REQUIRE_SHARED(kDir + "MetalRoughSpheresNoTextures/glTF-Binary/MetalRoughSpheresNoTextures.glb");
  const Scene s = load("MetalRoughSpheresNoTextures/glTF-Binary/MetalRoughSpheresNoTextures.glb");
  // 1,040,409 triangles in the file, 196 of them with exactly zero area in double precision.
  // Float world positions may round a few more or fewer to zero, so the split is checked loosely
  // and the sum exactly.
  EXPECT_EQ(s.triangle_count() + s.report.degenerate_triangles_dropped, 1040409u);
  EXPECT_NEAR(static_cast<double>(s.report.degenerate_triangles_dropped), 196.0, 20.0);
  EXPECT_EQ(s.report.nonfinite_triangles_dropped, 0u);
  EXPECT_LE(s.meshes.size(), 123u);
  EXPECT_GE(s.meshes.size(), 120u);
  ASSERT_EQ(s.materials.size(), 99u);  // 98 in the file, and the default for 25 primitives without one
  EXPECT_TRUE(s.materials[98].is_default);
  expect_bounds(s, {-0.000924f, -0.00101f, -0.00335f}, {0.006477f, 0.006494f, 0.00035f}, 1e-6f);
}

TEST(KhronosSamples, OrientationArrowsPointAtTheirTargets) {
  PROBEKIT_REQUIRE_SHARED(kDir + "OrientationTest/glTF-Binary/OrientationTest.glb");
  const Scene s = load("OrientationTest/glTF-Binary/OrientationTest.glb");
  EXPECT_EQ(s.meshes.size(), 13u);
  EXPECT_EQ(s.triangle_count(), 524u);
  expect_bounds(s, {-5.330651f, -5.330651f, -5.330651f}, {5.330651f, 5.330651f, 5.330651f});
  expect_winding_matches_normals(s);
  // Arrows X1, Y1, Z1 are placed by quaternions, X2, Y2, Z2 by matrices. The arrow's tip is the
  // vertex farthest from its node's origin; it must touch the target box of the same name. A
  // transposed rotation turns the arrow the other way, about 3.5 m off.
  for (const char* axis : {"X1", "X2", "Y1", "Y2", "Z1", "Z2"}) {
    const Mesh* arrow = find_mesh(s, std::string("Arrow") + axis + "/ArrowMesh" + axis);
    const Mesh* target = find_mesh(s, std::string("Target") + axis + "/TargetMesh" + axis);
    ASSERT_TRUE(arrow != nullptr && target != nullptr);
    const auto& node_positions = arrow->positions;
    // The arrow's node sits 5 m out on its axis (+ for 1, - for 2); the mesh's origin is there.
    Vec3 base{};
    for (int a = 0; a < 3; ++a) {
      if (std::string(axis)[0] == "XYZ"[a]) base[a] = std::string(axis)[1] == '1' ? 5.0f : -5.0f;
    }
    Vec3 tip = node_positions[0];
    for (const Vec3& p : node_positions) {
      if (length(p - base) > length(tip - base)) tip = p;
    }
    const Vec3 centre = (target->bounds.min + target->bounds.max) * 0.5f;
    EXPECT_LT(length(tip - centre), 1.0f) << axis << ": tip (" << tip.x << ", " << tip.y << ", " << tip.z << ")";
  }
}

TEST(KhronosSamples, SimpleInstancingFlattensEveryInstance) {
  for (const char* file :
       {"SimpleInstancing/glTF/SimpleInstancing.gltf", "SimpleInstancing/glTF-Binary/SimpleInstancing.glb"}) {
    PROBEKIT_REQUIRE_SHARED(kDir + file);
    const Scene s = load(file);
    ASSERT_EQ(s.meshes.size(), 125u) << file;
    EXPECT_EQ(s.triangle_count(), 1500u);
    EXPECT_EQ(s.report.instances_expanded, 125u);
    expect_bounds(s, {-1.666667f, -1.666667f, -1.666667f}, {12.731707f, 12.731707f, 12.731707f});
    // The first instance is the unit cube as stored; the last one sits at (10, 10, 10), scaled
    // by 2 and turned about (1, 1, 1), which keeps its centre at (10, 10, 10) + (1, 1, 1).
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(s.meshes[0].bounds.min[a], 0.0f, 1e-6f);
      EXPECT_NEAR(s.meshes[0].bounds.max[a], 1.0f, 1e-6f);
      EXPECT_NEAR((s.meshes[124].bounds.min[a] + s.meshes[124].bounds.max[a]) * 0.5f, 11.0f, 1e-4f);
    }
    EXPECT_EQ(s.meshes[124].instance, 124u);
    EXPECT_TRUE(s.materials.size() == 1u && s.materials[0].is_default);
    for (const Mesh& m : s.meshes) expect_faces_point_outwards(m);
  }
}

TEST(KhronosSamples, TextureEncodingsDecodeSrgbForBaseColourAndEmissive) {
  PROBEKIT_REQUIRE_SHARED(kDir + "TextureEncodingTest/glTF-Binary/TextureEncodingTest.glb");
  const Scene s = load("TextureEncodingTest/glTF-Binary/TextureEncodingTest.glb");
  EXPECT_EQ(s.meshes.size(), 14u);
  EXPECT_EQ(s.triangle_count(), 3844u);
  // The backdrop node's rotation [0, 0, 0.707, 0.707] is 0.015% short of unit length; glTF
  // rotations are unit quaternions, so it is normalised (without that, -7.749094).
  expect_bounds(s, {-7.75f, -6.0f, -1.0f}, {7.75f, 6.0f, 1.0f});
  ASSERT_EQ(s.materials.size(), 14u);
  // Materials 1-3 store the green of material 0's factor (linear 0.2462) as the 8-bit sRGB value
  // 136 in 1 x 1 PNGs, with no metadata, a gAMA chunk, and an ICC profile: all three must give
  // the factor back, because glTF ignores image colour metadata. Materials 5-7 do the same for
  // emission against material 4.
  const float green = s.materials[0].base_color_factor.g;
  EXPECT_NEAR(green, 0.24620132f, 1e-7f);
  for (std::uint32_t m = 1; m <= 3; ++m) {
    const Material& mat = s.materials[m];
    ASSERT_TRUE(mat.base_color_texture.present()) << m;
    const Mesh* mesh = nullptr;
    for (const Mesh& candidate : s.meshes) {
      if (candidate.material == m) mesh = &candidate;
    }
    ASSERT_NE(mesh, nullptr);
    const Rgba c = base_color(s, mat, surface_point(*mesh, 0, 0.3f, 0.3f));
    EXPECT_NEAR(c.g, green, 1e-6f) << m;
    EXPECT_EQ(c.r, 0.0f);
  }
  const float emissive_green = s.materials[4].emission_factor().y;
  for (std::uint32_t m = 5; m <= 7; ++m) {
    const Mesh* mesh = nullptr;
    for (const Mesh& candidate : s.meshes) {
      if (candidate.material == m) mesh = &candidate;
    }
    ASSERT_NE(mesh, nullptr);
    EXPECT_NEAR(emission(s, s.materials[m], surface_point(*mesh, 0, 0.3f, 0.3f)).y, emissive_green, 1e-6f) << m;
  }
  // Metallic-roughness images (3-5) are not decoded; the two MASK materials' images are.
  EXPECT_EQ(s.textures.size(), 5u);
  EXPECT_EQ(s.materials[12].alpha_mode, AlphaMode::mask);
  EXPECT_EQ(s.materials[12].base_color_texture.sampler.wrap_s, WrapMode::clamp_to_edge);
}

}  // namespace
}  // namespace probekit::scene
