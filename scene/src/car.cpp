// The procedural low-poly car (car.h): convex prisms and planar polygons, flat shaded. Each
// face is a convex planar polygon fan-triangulated from its first vertex, with its own vertices
// and its Newell normal (Newell's method: the area-weighted normal of a polygon, exact for
// planar ones).
#include "probekit/scene/car.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "probekit/runtime/core/assert.h"

namespace probekit::scene {
namespace {

constexpr float kBodyHalfWidth = 0.84f;  // the body's sides; the tyres stand 5.5 cm proud
constexpr float kTyreOuter = 0.895f;     // |x| of a tyre's outer face
constexpr float kRimOuter = 0.899f;      // |x| of a rim disc
constexpr float kSkin = 0.006f;          // glass and lamps stand this far proud of their face
constexpr int kTyreSegments = 14;
constexpr int kRimSegments = 8;

enum Part : std::uint32_t { kPaint, kGlass, kTyre, kRim, kHeadlight, kTaillight };

Vec3 newell_normal(const std::vector<Vec3>& poly) {
  Vec3 n{};
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec3& a = poly[i];
    const Vec3& b = poly[(i + 1) % poly.size()];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return normalize(n) + Vec3{};  // + 0 turns -0 components into +0
}

Vec3 centroid(const std::vector<Vec3>& points) {
  Vec3 c{};
  for (const Vec3& p : points) c += p;
  return c * (1.0f / static_cast<float>(points.size()));
}

class FlatMesh {
 public:
  // A convex planar polygon, turned so that its front faces away from `inside`.
  void face_away(std::vector<Vec3> poly, const Vec3& inside) {
    Vec3 n = newell_normal(poly);
    if (dot(n, centroid(poly) - inside) < 0.0f) {
      std::reverse(poly.begin(), poly.end());
      n = -n;
    }
    const auto base = static_cast<std::uint32_t>(positions_.size());
    for (const Vec3& p : poly) {
      positions_.push_back(p);
      normals_.push_back(n);
    }
    for (std::uint32_t i = 1; i + 1 < poly.size(); ++i) indices_.insert(indices_.end(), {base, base + i, base + i + 1});
  }

  // A convex prism: the polygon `profile` (points (u, v) in order around it) in the plane
  // spanned by axes u and v through `origin`, extruded along w from w0 to w1. Closed.
  void prism(const std::vector<std::pair<float, float>>& profile, const Vec3& origin, const Vec3& u, const Vec3& v,
             const Vec3& w, float w0, float w1) {
    std::vector<Vec3> cap0, cap1;
    for (const auto& [a, b] : profile) {
      cap0.push_back(origin + u * a + v * b + w * w0);
      cap1.push_back(origin + u * a + v * b + w * w1);
    }
    std::vector<Vec3> all = cap0;
    all.insert(all.end(), cap1.begin(), cap1.end());
    const Vec3 inside = centroid(all);  // inside, because the prism is convex
    face_away(cap0, inside);
    face_away(cap1, inside);
    for (std::size_t i = 0; i < profile.size(); ++i) {
      const std::size_t j = (i + 1) % profile.size();
      face_away({cap0[i], cap0[j], cap1[j], cap1[i]}, inside);
    }
  }

  Mesh finish(std::string name, std::uint32_t material) && {
    Mesh mesh;
    mesh.name = std::move(name);
    mesh.source = "procedural car";
    mesh.material = material;
    mesh.positions = std::move(positions_);
    mesh.normals = std::move(normals_);
    mesh.indices = std::move(indices_);
    return mesh;
  }

 private:
  std::vector<Vec3> positions_;
  std::vector<Vec3> normals_;
  std::vector<std::uint32_t> indices_;
};

Material material(const char* name, Rgba base, float metallic, float roughness) {
  Material m;
  m.name = name;
  m.base_color_factor = base;
  m.metallic_factor = metallic;
  m.roughness_factor = roughness;
  return m;
}

std::vector<Material> car_materials(const Rgba& paint) {
  std::vector<Material> out;
  out.push_back(material("car paint", paint, 0.6f, 0.35f));
  out.push_back(material("car glass", {0.02f, 0.025f, 0.03f, 1.0f}, 0.0f, 0.05f));
  out.push_back(material("car tyre", {0.025f, 0.025f, 0.025f, 1.0f}, 0.0f, 0.9f));
  out.push_back(material("car rim", {0.55f, 0.55f, 0.56f, 1.0f}, 0.9f, 0.3f));
  Material head = material("car headlight", {0.9f, 0.9f, 0.9f, 1.0f}, 0.0f, 0.2f);
  head.emissive_factor = {1.0f, 0.95f, 0.85f};
  head.emissive_strength = 3.0f;
  out.push_back(head);
  Material tail = material("car taillight", {0.35f, 0.01f, 0.01f, 1.0f}, 0.0f, 0.3f);
  tail.emissive_factor = {1.0f, 0.04f, 0.02f};
  tail.emissive_strength = 2.0f;
  out.push_back(tail);
  return out;
}

const Vec3 kX{1.0f, 0.0f, 0.0f}, kY{0.0f, 1.0f, 0.0f}, kZ{0.0f, 0.0f, 1.0f};

// The lower body: a side profile in (z, y), nose at -z, extruded across the car.
Mesh body(const std::string& name) {
  const std::vector<std::pair<float, float>> profile = {{-2.10f, 0.30f}, {-2.10f, 0.62f}, {-1.95f, 0.78f},
                                                        {-0.80f, 0.90f}, {1.55f, 0.92f},  {2.10f, 0.85f},
                                                        {2.10f, 0.30f},  {1.95f, 0.20f},  {-1.95f, 0.20f}};
  FlatMesh m;
  m.prism(profile, {}, kZ, kY, kX, -kBodyHalfWidth, kBodyHalfWidth);
  return std::move(m).finish(name + "/body", kPaint);
}

// The cabin's corners: bottom (y 0.89, sunk 1 cm into the body) and roof (y = kCarHeight).
struct Cabin {
  // [0..3] bottom: front left, front right, back right, back left; [4..7] the roof, the same.
  std::array<Vec3, 8> c;
  Vec3 inside() const { return centroid(std::vector<Vec3>(c.begin(), c.end())); }
};

Cabin cabin_corners() {
  const float yb = 0.89f, zf = -0.80f, zb = 1.45f, xb = 0.78f;
  const float yt = kCarHeight, tzf = -0.05f, tzb = 0.95f, xt = 0.62f;
  return {{{{-xb, yb, zf},
            {xb, yb, zf},
            {xb, yb, zb},
            {-xb, yb, zb},  // bottom
            {-xt, yt, tzf},
            {xt, yt, tzf},
            {xt, yt, tzb},
            {-xt, yt, tzb}}}};
}

// The cabin's four sloping faces (front, back, left, right) as corner indices.
constexpr std::array<std::array<std::size_t, 4>, 4> kCabinSides = {
    {{0, 1, 5, 4}, {2, 3, 7, 6}, {3, 0, 4, 7}, {1, 2, 6, 5}}};

Mesh cabin(const std::string& name, const Cabin& k) {
  FlatMesh m;
  const Vec3 inside = k.inside();
  m.face_away({k.c[4], k.c[5], k.c[6], k.c[7]}, inside);  // the roof; the floor is inside the body
  for (const auto& f : kCabinSides) m.face_away({k.c[f[0]], k.c[f[1]], k.c[f[2]], k.c[f[3]]}, inside);
  return std::move(m).finish(name + "/cabin", kPaint);
}

// Each window: its cabin face shrunk towards the face's centre (a paint frame stays round it)
// and lifted off the face along its outward normal.
Mesh glass(const std::string& name, const Cabin& k) {
  FlatMesh m;
  const Vec3 inside = k.inside();
  for (std::size_t s = 0; s < kCabinSides.size(); ++s) {
    const auto& f = kCabinSides[s];
    std::vector<Vec3> face = {k.c[f[0]], k.c[f[1]], k.c[f[2]], k.c[f[3]]};
    const Vec3 c = centroid(face);
    Vec3 n = newell_normal(face);
    if (dot(n, c - inside) < 0.0f) n = -n;
    const float keep = s < 2 ? 0.82f : 0.86f;  // windscreen and rear window, then the sides
    for (Vec3& p : face) p = c + (p - c) * keep + n * kSkin;
    m.face_away(std::move(face), inside);
  }
  return std::move(m).finish(name + "/glass", kGlass);
}

// Two lamps on the plane z = z_face, mirrored about x = 0.
Mesh lamps(const std::string& name, std::uint32_t material, float z_face, float x0, float x1, float y0, float y1) {
  FlatMesh m;
  const Vec3 inside{0.0f, 0.6f, 0.0f};
  const float z = z_face + (z_face < 0.0f ? -kSkin : kSkin);
  for (const float side : {-1.0f, 1.0f}) {
    m.face_away({{side * x0, y0, z}, {side * x1, y0, z}, {side * x1, y1, z}, {side * x0, y1, z}}, inside);
  }
  return std::move(m).finish(name, material);
}

std::vector<std::pair<float, float>> ring(int segments, float radius, float cz, float cy) {
  std::vector<std::pair<float, float>> out;
  for (int k = 0; k < segments; ++k) {
    // The first vertex at the bottom, so the tyre touches y = 0 exactly.
    const double a = -kPiD / 2.0 + 2.0 * kPiD * k / segments;
    const auto r = static_cast<double>(radius);
    out.emplace_back(static_cast<float>(static_cast<double>(cz) + r * std::cos(a)),
                     static_cast<float>(static_cast<double>(cy) + r * std::sin(a)));
  }
  return out;
}

}  // namespace

Rgba car_palette_colour(std::size_t i) {
  static constexpr std::array<Rgba, kCarPaletteSize> kPalette = {{
      {0.72f, 0.03f, 0.02f, 1.0f},  // red
      {0.02f, 0.10f, 0.65f, 1.0f},  // blue
      {0.85f, 0.60f, 0.02f, 1.0f},  // yellow
      {0.03f, 0.40f, 0.07f, 1.0f},  // green
      {0.88f, 0.22f, 0.01f, 1.0f},  // orange
      {0.80f, 0.80f, 0.78f, 1.0f},  // white
  }};
  return kPalette[i % kCarPaletteSize];
}

std::array<Vec3, 4> car_wheel_centres() {
  const float x = kTyreOuter - 0.5f * kCarWheelWidth, z = 0.5f * kCarWheelbase, y = kCarWheelRadius;
  return {{{-x, y, -z}, {x, y, -z}, {-x, y, z}, {x, y, z}}};
}

Mat3 car_rotation_on_road(const TrackFrame& frame) { return Mat3::from_columns(frame.right, frame.up, -frame.tangent); }

std::vector<Scene> make_palette_cars(std::size_t count) {
  std::vector<Scene> cars;
  for (std::size_t i = 0; i < count; ++i) {
    CarSettings c;
    c.name = "car" + std::to_string(i);
    c.paint = car_palette_colour(i);
    cars.push_back(make_car(c));
  }
  return cars;
}

Scene make_car(const CarSettings& settings) {
  const Rgba& p = settings.paint;
  PROBEKIT_ASSERT(p.r >= 0.0f && p.r <= 1.0f && p.g >= 0.0f && p.g <= 1.0f && p.b >= 0.0f && p.b <= 1.0f &&
                      p.a >= 0.0f && p.a <= 1.0f,
                  "car paint components must lie in [0, 1]");
  Scene scene;
  scene.source = "procedural car";
  scene.materials = car_materials(settings.paint);
  const std::string& name = settings.name;
  const Cabin k = cabin_corners();
  scene.meshes.push_back(body(name));
  scene.meshes.push_back(cabin(name, k));
  scene.meshes.push_back(glass(name, k));
  scene.meshes.push_back(lamps(name + "/headlights", kHeadlight, -0.5f * kCarLength, 0.50f, 0.78f, 0.46f, 0.58f));
  scene.meshes.push_back(lamps(name + "/taillights", kTaillight, 0.5f * kCarLength, 0.48f, 0.80f, 0.64f, 0.78f));
  const std::array<const char*, 4> wheel_names = {"wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr"};
  const std::array<Vec3, 4> centres = car_wheel_centres();
  for (std::size_t w = 0; w < 4; ++w) {
    const Vec3& c = centres[w];
    const float side = c.x < 0.0f ? -1.0f : 1.0f;
    FlatMesh tyre;
    tyre.prism(ring(kTyreSegments, kCarWheelRadius, c.z, c.y), {}, kZ, kY, kX, side * (kTyreOuter - kCarWheelWidth),
               side * kTyreOuter);
    scene.meshes.push_back(std::move(tyre).finish(name + "/" + wheel_names[w] + "/tyre", kTyre));
    FlatMesh rim;
    std::vector<Vec3> disc;
    for (const auto& [z, y] : ring(kRimSegments, 0.2f, c.z, c.y)) disc.push_back({side * kRimOuter, y, z});
    rim.face_away(std::move(disc), c);
    scene.meshes.push_back(std::move(rim).finish(name + "/" + wheel_names[w] + "/rim", kRim));
  }
  update_bounds(scene);
  return scene;
}

void move_into_car_frame(Scene& scene, bool faces_plus_z) {
  PROBEKIT_ASSERT(scene.volumes.empty() && !scene.track.has_value(), "a car asset carries no volumes and no track");
  update_bounds(scene);
  if (!scene.has_geometry()) return;
  const Aabb b = scene.bounds;
  const Vec3 offset{-0.5f * (b.min.x + b.max.x), -b.min.y, -0.5f * (b.min.z + b.max.z)};
  // Half a turn about +Y: (x, y, z) -> (-x, y, -z), a rotation, so windings stay as they are.
  const float flip = faces_plus_z ? -1.0f : 1.0f;
  auto turn = [flip](const Vec3& d) { return Vec3{flip * d.x, d.y, flip * d.z}; };
  auto place = [&](const Vec3& p) { return turn(p + offset); };
  for (Mesh& m : scene.meshes) {
    for (Vec3& p : m.positions) p = place(p);
    for (Vec3& n : m.normals) n = turn(n);
  }
  for (Light& l : scene.lights) {
    l.position = place(l.position);
    l.direction = turn(l.direction);
  }
  const Mat3 rotation = Mat3::from_columns(turn(kX), kY, turn(kZ));
  for (Camera& c : scene.cameras) {
    c.position = place(c.position);
    c.orientation = rotation * c.orientation;
  }
  update_bounds(scene);
}

}  // namespace probekit::scene
