// The procedural car (car.h): valid by scene.h's invariants, the stated size and frame, flat
// outward normals, the stated materials, deterministic, and a valid glTF asset once exported.
#include "probekit/scene/car.h"

#include <cmath>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "probekit/scene/gltf_export.h"
#include "probekit/scene/gltf_import.h"

namespace probekit::scene {
namespace {

const Mesh& mesh_named(const Scene& scene, const std::string& name) {
  for (const Mesh& m : scene.meshes) {
    if (m.name == name) return m;
  }
  ADD_FAILURE() << "no mesh " << name;
  return scene.meshes.front();
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

Vec3 vertex_centroid(const Mesh& m) {
  Vec3 c{};
  for (const Vec3& p : m.positions) c += p;
  return c * (1.0f / static_cast<float>(m.positions.size()));
}

TEST(Car, IsAValidLowPolySceneOfThirteenParts) {
  const Scene car = make_car();
  const Status valid = validate_scene(car);
  ASSERT_TRUE(valid.ok()) << valid.error().to_string();
  EXPECT_EQ(car.meshes.size(), 13u);
  EXPECT_GE(car.triangle_count(), 200u);
  EXPECT_LE(car.triangle_count(), 2000u);
  std::set<std::string> names;
  for (const Mesh& m : car.meshes) {
    EXPECT_EQ(m.name.rfind("car/", 0), 0u) << m.name;
    names.insert(m.name);
    ASSERT_EQ(m.normals.size(), m.positions.size()) << m.name;
  }
  EXPECT_EQ(names.size(), car.meshes.size());
  for (const char* part : {"car/body", "car/cabin", "car/glass", "car/headlights", "car/taillights",
                           "car/wheel_fl/tyre", "car/wheel_rr/rim"}) {
    EXPECT_EQ(names.count(part), 1u) << part;
  }
  EXPECT_FALSE(car.track.has_value());
  EXPECT_TRUE(car.lights.empty());
  std::printf("car: %zu meshes, %zu triangles, %zu vertices\n", car.meshes.size(), car.triangle_count(),
              car.vertex_count());
}

TEST(Car, HasTheStatedSizeAndStandsOnTheOrigin) {
  const Scene car = make_car();
  const Aabb& b = car.bounds;
  EXPECT_NEAR(b.max.z - b.min.z, kCarLength, 0.05f);
  EXPECT_NEAR(b.max.x - b.min.x, kCarWidth, 0.01f);
  EXPECT_NEAR(b.max.y - b.min.y, kCarHeight, 1e-5f);
  EXPECT_NEAR(b.min.y, 0.0f, 1e-6f);  // the tyres touch the ground
  EXPECT_NEAR(b.min.x + b.max.x, 0.0f, 1e-5f);
  EXPECT_NEAR(b.min.z + b.max.z, 0.0f, 1e-5f);
  // Each tyre touches the ground under its wheel centre; the axles are kCarWheelbase apart.
  const std::array<Vec3, 4> centres = car_wheel_centres();
  EXPECT_NEAR(centres[2].z - centres[0].z, kCarWheelbase, 1e-6f);
  for (const auto& [w, wheel] : {std::pair{0, "fl"}, std::pair{1, "fr"}, std::pair{2, "rl"}, std::pair{3, "rr"}}) {
    const Mesh& tyre = mesh_named(car, std::string("car/wheel_") + wheel + "/tyre");
    const Vec3 c = centres[static_cast<std::size_t>(w)];
    EXPECT_NEAR(tyre.bounds.min.y, 0.0f, 1e-6f) << wheel;
    EXPECT_NEAR(tyre.bounds.max.y, 2.0f * kCarWheelRadius, 1e-5f) << wheel;
    EXPECT_NEAR(0.5f * (tyre.bounds.min.x + tyre.bounds.max.x), c.x, 1e-5f) << wheel;
    EXPECT_NEAR(0.5f * (tyre.bounds.min.z + tyre.bounds.max.z), c.z, 1e-5f) << wheel;
    EXPECT_NEAR(tyre.bounds.max.x - tyre.bounds.min.x, kCarWheelWidth, 1e-5f) << wheel;
  }
  EXPECT_LT(centres[0].x, 0.0f);  // front left is on the driver's left (-X)
  EXPECT_LT(centres[0].z, 0.0f);  // the front is at -Z
}

TEST(Car, FacesMinusZ) {
  const Scene car = make_car();
  const Mesh& head = mesh_named(car, "car/headlights");
  const Mesh& tail = mesh_named(car, "car/taillights");
  EXPECT_LT(head.bounds.max.z, -2.0f);
  EXPECT_GT(tail.bounds.min.z, 2.0f);
  for (const Vec3& n : head.normals) EXPECT_EQ(n, (Vec3{0.0f, 0.0f, -1.0f}));
  for (const Vec3& n : tail.normals) EXPECT_EQ(n, (Vec3{0.0f, 0.0f, 1.0f}));
  // The windscreen (the glass facing forward) sits ahead of the rear window.
  const Mesh& glass = mesh_named(car, "car/glass");
  float forward_z = 0.0f, backward_z = 0.0f;
  for (std::size_t v = 0; v < glass.positions.size(); ++v) {
    if (glass.normals[v].z < -0.5f) forward_z = glass.positions[v].z;
    if (glass.normals[v].z > 0.5f) backward_z = glass.positions[v].z;
  }
  EXPECT_LT(forward_z, backward_z);
}

TEST(Car, NormalsAreUnitFlatAndOutward) {
  const Scene car = make_car();
  const Vec3 car_centre{0.0f, 0.5f * kCarHeight, 0.0f};
  for (const Mesh& m : car.meshes) {
    // Closed convex parts: away from the part's own centre. Surface parts (glass, lamps, rims,
    // which lie on the outside of the car): away from the car's centre.
    const bool convex = m.name == "car/body" || m.name == "car/cabin" || ends_with(m.name, "/tyre");
    const Vec3 inside = convex ? vertex_centroid(m) : car_centre;
    for (std::size_t t = 0; t < m.indices.size(); t += 3) {
      const Vec3& a = m.positions[m.indices[t]];
      const Vec3& b = m.positions[m.indices[t + 1]];
      const Vec3& c = m.positions[m.indices[t + 2]];
      const Vec3 geometric = normalize(cross(b - a, c - a));
      const Vec3 centre = (a + b + c) * (1.0f / 3.0f);
      for (std::size_t k = 0; k < 3; ++k) {
        const Vec3& n = m.normals[m.indices[t + k]];
        EXPECT_NEAR(length(n), 1.0f, 1e-5f) << m.name;
        // Flat: every vertex of a triangle carries the triangle's own normal (the winding agrees).
        EXPECT_GT(dot(n, geometric), 0.9999f) << m.name << " triangle " << t / 3;
      }
      EXPECT_GT(dot(geometric, centre - inside), 0.0f) << m.name << " triangle " << t / 3 << " faces inwards";
    }
  }
}

TEST(Car, MaterialsAreAsStated) {
  CarSettings settings;
  settings.paint = car_palette_colour(2);
  const Scene car = make_car(settings);
  auto material_of = [&](const std::string& mesh) -> const Material& {
    return car.materials[mesh_named(car, mesh).material];
  };
  const Material& paint = material_of("car/body");
  EXPECT_EQ(paint.base_color_factor, settings.paint);
  EXPECT_FLOAT_EQ(paint.metallic_factor, 0.6f);
  EXPECT_FLOAT_EQ(paint.roughness_factor, 0.35f);
  EXPECT_EQ(&material_of("car/cabin"), &paint);
  const Material& glass = material_of("car/glass");
  EXPECT_EQ(glass.metallic_factor, 0.0f);
  EXPECT_LE(glass.roughness_factor, 0.1f);
  EXPECT_LT(glass.base_color_factor.r + glass.base_color_factor.g + glass.base_color_factor.b, 0.15f);
  EXPECT_EQ(glass.alpha_mode, AlphaMode::opaque);
  const Material& tyre = material_of("car/wheel_rl/tyre");
  EXPECT_EQ(tyre.metallic_factor, 0.0f);
  EXPECT_GE(tyre.roughness_factor, 0.8f);
  EXPECT_LT(tyre.base_color_factor.r, 0.05f);
  EXPECT_GE(material_of("car/wheel_rl/rim").metallic_factor, 0.8f);
  EXPECT_TRUE(material_of("car/headlights").emissive());
  EXPECT_TRUE(material_of("car/taillights").emissive());
  EXPECT_GT(material_of("car/taillights").emissive_factor.x, 5.0f * material_of("car/taillights").emissive_factor.y);
  for (const Material& m : car.materials) {
    EXPECT_FALSE(m.double_sided) << m.name;
    EXPECT_EQ(m.alpha_mode, AlphaMode::opaque) << m.name;
    if (&m != &material_of("car/headlights") && &m != &material_of("car/taillights")) {
      EXPECT_FALSE(m.emissive()) << m.name;
    }
  }
}

TEST(Car, IsDeterministicAndTakesItsNameAndColour) {
  const Scene a = make_car(), b = make_car();
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (std::size_t i = 0; i < a.meshes.size(); ++i) {
    EXPECT_EQ(a.meshes[i].name, b.meshes[i].name);
    EXPECT_EQ(a.meshes[i].positions, b.meshes[i].positions);
    EXPECT_EQ(a.meshes[i].normals, b.meshes[i].normals);
    EXPECT_EQ(a.meshes[i].indices, b.meshes[i].indices);
    EXPECT_EQ(a.meshes[i].material, b.meshes[i].material);
  }
  EXPECT_EQ(export_glb(a).value(), export_glb(b).value());
  CarSettings blue{"blue_car", car_palette_colour(1)};
  const Scene c = make_car(blue);
  EXPECT_EQ(c.meshes[0].name.rfind("blue_car/", 0), 0u);
  EXPECT_EQ(c.materials[c.meshes[0].material].base_color_factor, car_palette_colour(1));
  EXPECT_EQ(c.meshes[0].positions, a.meshes[0].positions);
}

TEST(Car, PaletteColoursAreDistinct) {
  for (std::size_t i = 0; i < kCarPaletteSize; ++i) {
    const Rgba a = car_palette_colour(i);
    EXPECT_EQ(a.a, 1.0f);
    EXPECT_EQ(car_palette_colour(i + kCarPaletteSize), a);
    for (std::size_t j = i + 1; j < kCarPaletteSize; ++j) {
      const Rgba b = car_palette_colour(j);
      const float d = std::sqrt((a.r - b.r) * (a.r - b.r) + (a.g - b.g) * (a.g - b.g) + (a.b - b.b) * (a.b - b.b));
      EXPECT_GT(d, 0.2f) << i << " vs " << j;
    }
  }
}

TEST(Car, RoundTripsThroughGlb) {
  const Scene car = make_car({"car", car_palette_colour(3)});
  Result<std::vector<std::uint8_t>> glb = export_glb(car);
  ASSERT_TRUE(glb.ok()) << glb.error().to_string();
  Result<Scene> back = import_gltf_from_memory(*glb, "car.glb", no_resource_reader());
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  for (const ImportWarning& w : back->report.warnings) ADD_FAILURE() << w.element << ": " << w.message;
  ASSERT_EQ(back->meshes.size(), car.meshes.size());
  EXPECT_EQ(back->bounds, car.bounds);
  for (std::size_t i = 0; i < car.meshes.size(); ++i) {
    EXPECT_EQ(back->meshes[i].positions, car.meshes[i].positions);
    EXPECT_EQ(back->meshes[i].indices, car.meshes[i].indices);
    // The importer renormalises normals, which may move their last bit.
    ASSERT_EQ(back->meshes[i].normals.size(), car.meshes[i].normals.size());
    for (std::size_t v = 0; v < car.meshes[i].normals.size(); ++v) {
      EXPECT_LT(length(back->meshes[i].normals[v] - car.meshes[i].normals[v]), 1e-6f) << car.meshes[i].name;
    }
    const Material& a = car.materials[car.meshes[i].material];
    const Material& b = back->materials[back->meshes[i].material];
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.base_color_factor, a.base_color_factor);
    EXPECT_EQ(b.metallic_factor, a.metallic_factor);
    EXPECT_EQ(b.roughness_factor, a.roughness_factor);
    EXPECT_EQ(b.emissive_factor, a.emissive_factor);
    EXPECT_EQ(b.emissive_strength, a.emissive_strength);
  }
  EXPECT_LT(glb->size(), 64u * 1024u);
  std::printf("car glb: %zu bytes\n", glb->size());
}

TEST(Car, StandsOnTheRoadFacingTheDirectionOfTravel) {
  // A banked, climbing frame from a small centreline.
  std::vector<Vec3> points;
  std::vector<float> banks;
  for (int i = 0; i < 32; ++i) {
    const float a = 2.0f * kPi * static_cast<float>(i) / 32.0f;
    points.push_back({30.0f * std::cos(a), 2.0f * std::sin(a), -30.0f * std::sin(a)});
    banks.push_back(0.1f);
  }
  const TrackCentreline line(points, banks, 2.0f * kPi * 30.0f);
  const TrackFrame f = line.frame(20.0f);
  const Mat3 r = car_rotation_on_road(f);
  EXPECT_NEAR(determinant(r), 1.0f, 1e-5f);
  EXPECT_LT(length(r * Vec3{0.0f, 0.0f, -1.0f} - f.tangent), 1e-5f);  // the nose leads
  EXPECT_LT(length(r * Vec3{0.0f, 1.0f, 0.0f} - f.up), 1e-5f);
  EXPECT_LT(length(r * Vec3{1.0f, 0.0f, 0.0f} - f.right), 1e-5f);
}

TEST(Car, AnAssetFacingPlusZMovesIntoTheCarFrame) {
  const Scene car = make_car();
  // The car as a user's asset might come: facing +Z, standing somewhere else.
  Scene asset = car;
  for (Mesh& m : asset.meshes) {
    for (Vec3& p : m.positions) p = Vec3{-p.x, p.y, -p.z} + Vec3{5.0f, 2.0f, -3.0f};
    for (Vec3& n : m.normals) n = Vec3{-n.x, n.y, -n.z};
  }
  Light lamp;
  lamp.position = Vec3{0.0f, 1.0f, -2.0f} + Vec3{5.0f, 2.0f, -3.0f};  // 1 m up, 2 m ahead of the nose
  lamp.direction = {0.0f, 0.0f, -1.0f};                               // shining backwards along the car
  asset.lights.push_back(lamp);
  Camera camera;
  camera.orientation = Mat3::from_columns({1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  asset.cameras.push_back(camera);
  update_bounds(asset);
  move_into_car_frame(asset, /*faces_plus_z=*/true);
  ASSERT_TRUE(validate_scene(asset).ok());
  for (std::size_t i = 0; i < car.meshes.size(); ++i) {
    for (std::size_t v = 0; v < car.meshes[i].positions.size(); ++v) {
      EXPECT_LT(length(asset.meshes[i].positions[v] - car.meshes[i].positions[v]), 1e-5f) << car.meshes[i].name;
      EXPECT_EQ(asset.meshes[i].normals[v], car.meshes[i].normals[v]) << car.meshes[i].name;
    }
  }
  EXPECT_LT(length(asset.lights[0].position - Vec3{0.0f, 1.0f, 2.0f}), 1e-5f);
  EXPECT_EQ(asset.lights[0].direction, (Vec3{0.0f, 0.0f, 1.0f}));
  EXPECT_EQ(asset.cameras[0].forward(), (Vec3{0.0f, 0.0f, 1.0f}));  // it looked down -Z: now +Z
  // Already facing -Z, it is only moved.
  Scene moved = car;
  for (Mesh& m : moved.meshes) {
    for (Vec3& p : m.positions) p += Vec3{1.0f, -4.0f, 7.0f};
  }
  move_into_car_frame(moved, /*faces_plus_z=*/false);
  EXPECT_LT(length(moved.bounds.min - car.bounds.min), 1e-5f);
  EXPECT_LT(length(moved.bounds.max - car.bounds.max), 1e-5f);
}

}  // namespace
}  // namespace probekit::scene

namespace probekit::scene {
namespace {

TEST(Car, PaletteCarsTakeTheirColoursAndNamesInOrder) {
  const std::vector<Scene> cars = make_palette_cars(3);
  ASSERT_EQ(cars.size(), 3u);
  for (std::size_t i = 0; i < cars.size(); ++i) {
    EXPECT_EQ(cars[i].materials.front().base_color_factor, car_palette_colour(i)) << i;
    EXPECT_EQ(cars[i].meshes.front().name.rfind("car" + std::to_string(i) + "/", 0), 0u) << cars[i].meshes.front().name;
  }
  EXPECT_TRUE(make_palette_cars(0).empty());
}

}  // namespace
}  // namespace probekit::scene
