// The procedural race track (track.h): layout, centreline and every piece of geometry.
//
// The centreline is a centripetal Catmull-Rom spline (Yuksel, Schaefer and Keyser, "On the
// parameterization of Catmull-Rom curves", 2009: alpha = 1/2 never forms cusps or
// self-intersections within a segment) through control points on a perturbed circle. The
// control points advance monotonically in angle around the origin with a bounded radial
// perturbation, so the loop is star-shaped and never crosses itself; the one crossing the track
// has is the separate overpass road. Centripetal Catmull-Rom commutes with scaling, so the
// dense polyline is scaled to the requested plan length exactly.
#include "probekit/scene/track.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "probekit/runtime/sh/lights.h"
#include "probekit/scene/track_rng.h"
#include "track_mesh_builder.h"

namespace probekit::scene {
namespace {

using detail::MeshBatch;
using detail::MeshBatches;

constexpr Vec3 kUp{0.0f, 1.0f, 0.0f};
constexpr float kChunkLength = 200.0f;  // metres of track per mesh (keeps meshes local for a BVH)
constexpr float kCentrelineSpacing = 0.5f;

float smoothstep(float e0, float e1, float x) {
  if (!(e1 > e0)) return x >= e1 ? 1.0f : 0.0f;
  return fade_curve((x - e0) / (e1 - e0));
}
float lerp(float a, float b, float t) { return a + (b - a) * t; }

// ---- materials --------------------------------------------------------------------------

enum MaterialId : std::uint32_t {
  kAsphalt,
  kShoulder,
  kBarrier,
  kGrass,
  kGround,
  kTunnel,
  kBridge,
  kWallA,
  kWallB,
  kWallC,
  kRoof,
  kBark,
  kFoliage,
  kSeats,
  kMetal,
  kGantryLight,
  kTunnelLamp,
  kPaddock,
  kGarage,
  kMaterialCount
};

Material make_material(const char* name, Vec3 albedo, float roughness, bool double_sided = false) {
  Material m;
  m.name = name;
  m.base_color_factor = {albedo.x, albedo.y, albedo.z, 1.0f};
  m.metallic_factor = 0.0f;
  m.roughness_factor = roughness;
  m.double_sided = double_sided;
  return m;
}

// Albedos are linear reflectances of the real materials (asphalt 0.05-0.10, concrete 0.3-0.5,
// grass 0.15-0.25 in green, foliage texture about 0.1-0.3): the bounce light in the probes
// depends on them.
std::vector<Material> track_materials() {
  std::vector<Material> m(kMaterialCount);
  m[kAsphalt] = make_material("asphalt", {0.07f, 0.07f, 0.075f}, 0.9f);
  m[kShoulder] = make_material("shoulder concrete", {0.32f, 0.31f, 0.29f}, 0.85f);
  m[kBarrier] = make_material("barrier", {0.55f, 0.55f, 0.53f}, 0.7f, true);
  m[kGrass] = make_material("grass", {0.09f, 0.17f, 0.05f}, 0.95f);
  m[kGround] = make_material("ground", {0.10f, 0.15f, 0.06f}, 0.95f);
  m[kTunnel] = make_material("tunnel concrete", {0.30f, 0.29f, 0.27f}, 0.85f, true);
  m[kBridge] = make_material("bridge concrete", {0.42f, 0.41f, 0.39f}, 0.8f, true);
  m[kWallA] = make_material("wall sandstone", {0.55f, 0.45f, 0.33f}, 0.85f);
  m[kWallB] = make_material("wall grey render", {0.45f, 0.46f, 0.48f}, 0.85f);
  m[kWallC] = make_material("wall white render", {0.70f, 0.69f, 0.66f}, 0.85f);
  m[kRoof] = make_material("roof tiles", {0.22f, 0.10f, 0.07f}, 0.8f);
  m[kBark] = make_material("bark", {0.16f, 0.10f, 0.06f}, 0.95f);
  m[kFoliage] = make_material("foliage", {1.0f, 1.0f, 1.0f}, 0.9f, true);
  m[kFoliage].alpha_mode = AlphaMode::mask;
  m[kFoliage].alpha_cutoff = 0.5f;
  m[kFoliage].base_color_texture.texture = 0;  // the foliage image, Scene::textures[0]
  m[kFoliage].base_color_texture.sampler = {WrapMode::clamp_to_edge, WrapMode::clamp_to_edge, TextureFilter::linear};
  m[kSeats] = make_material("grandstand seats", {0.10f, 0.16f, 0.45f}, 0.6f);
  m[kMetal] = make_material("gantry steel", {0.35f, 0.35f, 0.37f}, 0.5f);
  m[kMetal].metallic_factor = 0.6f;
  m[kGantryLight] = make_material("gantry lights", {0.1f, 0.02f, 0.02f}, 0.4f);
  m[kGantryLight].emissive_factor = {1.0f, 0.12f, 0.05f};
  m[kGantryLight].emissive_strength = 8.0f;
  m[kTunnelLamp] = make_material("tunnel lamps", {0.8f, 0.8f, 0.8f}, 0.4f);
  m[kTunnelLamp].emissive_factor = {1.0f, 0.85f, 0.6f};
  m[kTunnelLamp].emissive_strength = 4.0f;
  m[kPaddock] = make_material("paddock concrete", {0.38f, 0.37f, 0.35f}, 0.85f);
  m[kGarage] = make_material("garage", {0.50f, 0.46f, 0.40f}, 0.85f, true);
  return m;
}

// The foliage cut-out: a leafy crown on a transparent background, 128 x 128, sRGB. The same for
// every seed (it is a material, not part of the layout).
TextureImage foliage_texture() {
  constexpr int kSize = 128;
  TextureImage tex;
  tex.name = "foliage";
  tex.encoding = ColorEncoding::srgb;
  tex.image.width = kSize;
  tex.image.height = kSize;
  tex.image.pixels.resize(static_cast<std::size_t>(kSize) * kSize * 4);
  auto cell_value = [](int cx, int cy) {
    const std::uint64_t h = TrackRng::mix(static_cast<std::uint64_t>(cx * 7919 + cy * 104729 + 12345));
    return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
  };
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const float u = (static_cast<float>(x) + 0.5f) / kSize, v = (static_cast<float>(y) + 0.5f) / kSize;
      // Crown: an ellipse in the upper part of the card, ragged by 6-texel leaf cells.
      const float du = (u - 0.5f) / 0.46f, dv = (v - 0.45f) / 0.44f;
      const float r = std::sqrt(du * du + dv * dv);
      const float leaf = cell_value(x / 6, y / 6);
      const bool opaque = r < 0.75f + 0.35f * leaf && leaf > 0.18f;
      const float shade = 0.55f + 0.45f * cell_value(x / 3 + 1000, y / 3);
      std::uint8_t* px = &tex.image.pixels[(static_cast<std::size_t>(y) * kSize + static_cast<std::size_t>(x)) * 4];
      px[0] = static_cast<std::uint8_t>(std::lround(60.0f * shade));
      px[1] = static_cast<std::uint8_t>(std::lround(120.0f * shade));
      px[2] = static_cast<std::uint8_t>(std::lround(35.0f * shade));
      px[3] = opaque ? 255 : 0;
    }
  }
  return tex;
}

// ---- centreline -------------------------------------------------------------------------

struct Vec2d {
  double x = 0.0, z = 0.0;
};

// Centripetal Catmull-Rom between p1 and p2 (Barry-Goldman pyramid), u in [0, 1].
Vec2d catmull_rom(const Vec2d& p0, const Vec2d& p1, const Vec2d& p2, const Vec2d& p3, double u) {
  auto knot = [](const Vec2d& a, const Vec2d& b) {
    const double d = std::hypot(b.x - a.x, b.z - a.z);
    return std::max(std::sqrt(d), 1e-9);
  };
  const double t0 = 0.0, t1 = t0 + knot(p0, p1), t2 = t1 + knot(p1, p2), t3 = t2 + knot(p2, p3);
  const double t = t1 + (t2 - t1) * u;
  auto mix = [](const Vec2d& a, const Vec2d& b, double ta, double tb, double tt) {
    const double wa = (tb - tt) / (tb - ta), wb = (tt - ta) / (tb - ta);
    return Vec2d{a.x * wa + b.x * wb, a.z * wa + b.z * wb};
  };
  const Vec2d a1 = mix(p0, p1, t0, t1, t), a2 = mix(p1, p2, t1, t2, t), a3 = mix(p2, p3, t2, t3, t);
  const Vec2d b1 = mix(a1, a2, t0, t2, t), b2 = mix(a2, a3, t1, t3, t);
  return mix(b1, b2, t1, t2, t);
}

struct Layout {
  float half_road = 0.0f;
  float barrier = 0.0f;         // centreline to barrier
  float width_side[2] = {};     // terrain width, [0] left (side -1), [1] right (side +1)
  int inner_side = 1;           // +1: the infield is on the right
  float grandstand[2] = {};     // s range, outer side
  float paddock[2] = {};        // s range, inner side
  float paddock_depth = 0.0f;   // from barrier + 1 m
  std::vector<float> ground_k;  // natural terrain: (kx, kz, phase, amplitude) quadruples
  float fallback_y = 0.0f;      // the flat ground beyond the terrain strips: under the lowest barrier foot
};

int side_index(int side) { return side > 0 ? 1 : 0; }

std::vector<Vec3> build_plan(const TrackSettings& st, TrackRng rng, float* plan_length) {
  const double length = static_cast<double>(st.length_m);
  const auto n = static_cast<std::size_t>(std::clamp(std::lround(length / 180.0), 10L, 60L));
  const double r0 = length / (2.0 * kPiD);
  // Radial perturbation: a few smooth harmonics (whole curves) plus per-point jitter (corners).
  std::array<double, 3> amp{}, phase{};
  for (std::size_t k = 0; k < 3; ++k) {
    amp[k] = static_cast<double>(rng.uniform(0.04f, 0.12f)) / static_cast<double>(k + 1);
    phase[k] = rng.uniform_double() * 2.0 * kPiD;
  }
  std::vector<Vec2d> control(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double theta =
        2.0 * kPiD * (static_cast<double>(i) + 0.3 * (rng.uniform_double() - 0.5)) / static_cast<double>(n);
    double r = 1.0 + 0.08 * (rng.uniform_double() - 0.5) * 2.0;
    for (std::size_t k = 0; k < 3; ++k) r += amp[k] * std::sin(static_cast<double>(k + 2) * theta + phase[k]);
    control[i] = {r0 * r * std::cos(theta), r0 * r * std::sin(theta)};
  }
  // Dense polyline, then its length.
  constexpr int kSub = 64;
  std::vector<Vec2d> dense;
  dense.reserve(n * kSub);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2d& p0 = control[(i + n - 1) % n];
    const Vec2d& p1 = control[i];
    const Vec2d& p2 = control[(i + 1) % n];
    const Vec2d& p3 = control[(i + 2) % n];
    for (int k = 0; k < kSub; ++k) dense.push_back(catmull_rom(p0, p1, p2, p3, static_cast<double>(k) / kSub));
  }
  double total = 0.0;
  for (std::size_t i = 0; i < dense.size(); ++i) {
    const Vec2d& a = dense[i];
    const Vec2d& b = dense[(i + 1) % dense.size()];
    total += std::hypot(b.x - a.x, b.z - a.z);
  }
  const double scale = length / total;
  // Resample at uniform arc length.
  const auto count =
      static_cast<std::size_t>(std::max(8.0, std::round(length / static_cast<double>(kCentrelineSpacing))));
  const double step = length / static_cast<double>(count);
  std::vector<Vec3> out;
  out.reserve(count);
  double walked = 0.0;  // arc length at the start of dense segment `seg`
  std::size_t seg = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const double target = step * static_cast<double>(k);
    for (;;) {
      const Vec2d& a = dense[seg];
      const Vec2d& b = dense[(seg + 1) % dense.size()];
      const double len = std::hypot(b.x - a.x, b.z - a.z) * scale;
      if (walked + len >= target || seg + 1 == dense.size()) {
        const double t = len > 0.0 ? std::clamp((target - walked) / len, 0.0, 1.0) : 0.0;
        out.push_back({static_cast<float>((a.x + (b.x - a.x) * t) * scale), 0.0f,
                       static_cast<float>((a.z + (b.z - a.z) * t) * scale)});
        break;
      }
      walked += len;
      ++seg;
    }
  }
  *plan_length = st.length_m;
  return out;
}

}  // namespace

Status validate_track_settings(const TrackSettings& s) {
  auto check = [](float v, float lo, float hi, const char* name) -> Status {
    if (!(std::isfinite(v) && v >= lo && v <= hi)) {
      return Error{"", name, "must be a finite number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]"};
    }
    return Ok{};
  };
  for (const Status& st :
       {check(s.length_m, kMinTrackLength, kMaxTrackLength, "length_m"),
        check(s.road_width_m, 4.0f, 40.0f, "road_width_m"), check(s.shoulder_m, 0.2f, 10.0f, "shoulder_m"),
        check(s.barrier_height_m, 0.3f, 4.0f, "barrier_height_m"),
        check(s.max_elevation_m, 0.0f, 60.0f, "max_elevation_m"), check(s.max_bank_deg, 0.0f, 20.0f, "max_bank_deg"),
        check(s.terrain_width_m, 10.0f, 400.0f, "terrain_width_m"),
        check(s.sample_step_m, 0.5f, 10.0f, "sample_step_m"), check(s.prop_density, 0.0f, 4.0f, "prop_density"),
        check(s.tunnel_height_m, 4.0f, 20.0f, "tunnel_height_m"),
        check(s.overpass_clearance_m, 5.0f, 20.0f, "overpass_clearance_m"),
        check(s.deck_thickness_m, 0.2f, 5.0f, "deck_thickness_m")}) {
    if (!st.ok()) return st;
  }
  if (s.overpass_clearance_m < s.barrier_height_m + 4.0f) {
    return Error{"", "overpass_clearance_m", "must leave at least 4 m above the barriers"};
  }
  return Ok{};
}

RadianceSh sky_global_probe(const TrackSky& sky) {
  return sh_hemisphere_light(kUp, sky.sky_radiance, sky.ground_radiance) +
         sh_directional_light(sky.sun_direction, sky.sun_colour * sky.sun_illuminance);
}

bool TrackWorld::in_tunnel(float s) const {
  for (const TrackTunnel& t : tunnels) {
    if (s >= t.s_begin && s <= t.s_end) return true;
  }
  return false;
}

namespace {

class TrackBuilder {
 public:
  TrackBuilder(const TrackSettings& st, TrackWorld& world) : st_(st), w_(world), rng_(st.seed) {}

  void build() {
    w_.settings = st_;
    build_centreline();
    w_.scene.materials = track_materials();
    if (st_.double_sided_deck) {
      w_.scene.materials[kAsphalt].double_sided = true;
      w_.scene.materials[kShoulder].double_sided = true;
    }
    if (st_.bridge_over_water) w_.scene.materials.push_back(water_material());
    w_.scene.textures.push_back(foliage_texture());
    build_road();
    build_props();
    fallback_ground();
    batches_.append_to(w_.scene);
    lights_and_camera();
    update_bounds(w_.scene);
  }

 private:
  float length() const { return w_.centreline.length(); }
  const TrackCentreline& line() const { return w_.centreline; }
  static std::string chunk_tag(float s0) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04d", static_cast<int>(s0 / kChunkLength));
    return buf;
  }

  // ---- layout ---------------------------------------------------------------------------

  void build_centreline() {
    float plan = 0.0f;
    std::vector<Vec3> pts = build_plan(st_, rng_.fork(1), &plan);
    const float spacing = plan / static_cast<float>(pts.size());
    add_elevation(pts, plan, spacing);
    place_tunnels(plan);
    std::vector<float> bank = bank_angles(pts, spacing);
    w_.centreline = TrackCentreline(std::move(pts), std::move(bank), plan);
    lay_out_sides();
    if (st_.bridge_over_water) place_bridge();
    lay_out_ground_waves();
    place_sun();
  }

  // Where the barriers stand, from the centreline.
  float barrier_offset() const { return 0.5f * st_.road_width_m + st_.shoulder_m; }

  // Elevation: three periodic harmonics of the lap, scaled so the steepest grade is at most 5%.
  void add_elevation(std::vector<Vec3>& pts, float plan, float spacing) {
    const std::size_t n = pts.size();
    TrackRng erng = rng_.fork(2);
    std::array<float, 3> amp{}, phase{};
    float max_grade = 0.0f;
    for (std::size_t k = 0; k < 3; ++k) {
      amp[k] = st_.max_elevation_m * erng.uniform(0.3f, 1.0f) / static_cast<float>(k + 1);
      phase[k] = erng.uniform(0.0f, 2.0f * kPi);
      max_grade += amp[k] * 2.0f * kPi * static_cast<float>(k + 1) / plan;
    }
    const float grade_scale = max_grade > 0.05f ? 0.05f / max_grade : 1.0f;
    for (std::size_t i = 0; i < n; ++i) {
      const float s = spacing * static_cast<float>(i);
      float y = 0.0f;
      for (std::size_t k = 0; k < 3; ++k)
        y += amp[k] * grade_scale * std::sin(2.0f * kPi * static_cast<float>(k + 1) * s / plan + phase[k]);
      pts[i].y = y;
    }
  }

  // Layout along the lap (fractions of the length, so short test tracks keep every feature).
  void place_tunnels(float plan) {
    const float tunnel_len = std::clamp(0.04f * plan, 40.0f, 220.0f);
    std::vector<float> tunnel_centres = {0.45f * plan};
    if (plan >= 5000.0f) tunnel_centres.push_back(0.22f * plan);
    std::sort(tunnel_centres.begin(), tunnel_centres.end());
    for (const float c : tunnel_centres) {
      w_.tunnels.push_back({c - 0.5f * tunnel_len, c + 0.5f * tunnel_len, st_.tunnel_height_m, barrier_offset()});
    }
  }

  // Banking from the signed plan curvature, full bank at a 60 m radius, smoothed over 40 m
  // and faded to zero 30 m before tunnels (their walls and roof are level).
  std::vector<float> bank_angles(const std::vector<Vec3>& pts, float spacing) const {
    const std::size_t n = pts.size();
    std::vector<float> raw(n), bank(n);
    const float max_bank = st_.max_bank_deg * kPi / 180.0f;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 a = normalize(pts[i] - pts[(i + n - 1) % n]);
      const Vec3 b = normalize(pts[(i + 1) % n] - pts[i]);
      const float curvature = cross(a, b).y / spacing;  // > 0 turning left
      raw[i] = max_bank * std::clamp(curvature * 60.0f, -1.0f, 1.0f);
    }
    const auto half = static_cast<long>(std::lround(20.0f / spacing));
    const auto ln = static_cast<long>(n);
    // Running sum over a circular window (double: no drift over 16000 samples).
    double sum = 0.0;
    for (long k = -half; k <= half; ++k)
      sum += static_cast<double>(raw[static_cast<std::size_t>(((k % ln) + ln) % ln)]);
    for (long i = 0; i < ln; ++i) {
      float b = static_cast<float>(sum / static_cast<double>(2 * half + 1));
      const float s = spacing * static_cast<float>(i);
      for (const TrackTunnel& t : w_.tunnels) {
        const float d = std::max(t.s_begin - s, s - t.s_end);
        b *= smoothstep(0.0f, 30.0f, d - 5.0f);
      }
      bank[static_cast<std::size_t>(i)] = b;
      sum += static_cast<double>(raw[static_cast<std::size_t>(((i + half + 1) % ln + ln) % ln)]);
      sum -= static_cast<double>(raw[static_cast<std::size_t>(((i - half) % ln + ln) % ln)]);
    }
    return bank;
  }

  // Sides: the infield is where the origin is.
  void lay_out_sides() {
    double inner = 0.0;
    float r_min = 1e30f;
    // The fallback ground must lie under every part of the road: where the lap dips below it,
    // a plane at a fixed height would roof the road over (and every probe there would be
    // inside geometry). So it sits kFallbackDrop under the lowest barrier foot.
    constexpr float kFallbackDrop = 1.0f;
    float lowest = 0.0f;
    const float bo = barrier_offset();
    for (float s = 0.0f; s < length(); s += 10.0f) {
      const TrackFrame f = line().frame(s);
      inner += static_cast<double>(dot(f.flat_right, -f.position));
      r_min = std::min(r_min, std::hypot(f.position.x, f.position.z));
    }
    for (float s = 0.0f; s < length(); s += 1.0f) {
      const TrackFrame f = line().frame(s);
      for (const float side : {-1.0f, 1.0f}) lowest = std::min(lowest, (f.position + f.right * (side * bo)).y);
    }
    lay_.fallback_y = lowest - kFallbackDrop;
    lay_.half_road = 0.5f * st_.road_width_m;
    lay_.barrier = bo;
    lay_.inner_side = inner > 0.0 ? 1 : -1;
    const float inner_width = std::clamp(0.35f * (r_min - bo), 10.0f, st_.terrain_width_m);
    lay_.width_side[side_index(lay_.inner_side)] = inner_width;
    lay_.width_side[side_index(-lay_.inner_side)] = st_.terrain_width_m;
    lay_.grandstand[0] = 12.0f;
    lay_.grandstand[1] = 12.0f + std::min(60.0f, 0.12f * length());
    lay_.paddock[0] = 8.0f;
    lay_.paddock[1] = 8.0f + std::min(48.0f, 0.12f * length());
    lay_.paddock_depth = std::min(30.0f, inner_width - 4.0f);
  }

  // Natural ground: four plane waves of 80-300 m, 1.5 m in all.
  void lay_out_ground_waves() {
    TrackRng grng = rng_.fork(3);
    for (int k = 0; k < 4; ++k) {
      const float wavelength = grng.uniform(80.0f, 300.0f);
      const float angle = grng.uniform(0.0f, 2.0f * kPi);
      const float kk = 2.0f * kPi / wavelength;
      lay_.ground_k.insert(lay_.ground_k.end(),
                           {kk * std::cos(angle), kk * std::sin(angle), grng.uniform(0.0f, 2.0f * kPi), 0.4f});
    }
  }

  // Sky: the sun 35-60 degrees high, any azimuth.
  void place_sun() {
    TrackRng srng = rng_.fork(4);
    const float elevation = srng.uniform(35.0f, 60.0f) * kPi / 180.0f;
    const float azimuth = srng.uniform(0.0f, 2.0f * kPi);
    w_.sky.sun_direction = normalize(
        Vec3{std::cos(elevation) * std::cos(azimuth), std::sin(elevation), std::cos(elevation) * std::sin(azimuth)});
  }

  float natural_ground(float x, float z) const {
    float h = 0.0f;
    for (std::size_t k = 0; k + 3 < lay_.ground_k.size(); k += 4) {
      h += lay_.ground_k[k + 3] * std::sin(lay_.ground_k[k] * x + lay_.ground_k[k + 1] * z + lay_.ground_k[k + 2]);
    }
    return h;
  }

  // 1 where the terrain is levelled to the barrier foot (grandstand, paddock), 0 elsewhere.
  float flatten(float s, int side, float d) const {
    auto box = [&](const float range[2], float depth) {
      const float along = std::min(smoothstep(range[0] - 12.0f, range[0] - 4.0f, s),
                                   1.0f - smoothstep(range[1] + 4.0f, range[1] + 12.0f, s));
      return along * (1.0f - smoothstep(depth, depth + 8.0f, d));
    };
    if (side == lay_.inner_side) return box(lay_.paddock, lay_.paddock_depth + 2.0f);
    return box(lay_.grandstand, 12.0f);
  }

  // Horizontal position d metres beyond the barrier on `side`, with the terrain height there.
  Vec3 terrain_point(float s, int side, float d) const {
    const TrackFrame f = line().frame(s);
    const float yb = (f.position + f.right * (static_cast<float>(side) * lay_.barrier)).y;
    Vec3 p = f.position + f.flat_right * (static_cast<float>(side) * (lay_.barrier + d));
    const float width = lay_.width_side[side_index(side)];
    float y = lerp(yb - 0.05f, natural_ground(p.x, p.z), smoothstep(0.0f, 0.6f * width, d));
    y = lerp(y, lay_.fallback_y + 0.02f, smoothstep(0.7f * width, width, d));  // meets the fallback ground
    y = lerp(y, yb - 0.3f, flatten(s, side, d));
    for (const TrackTunnel& t : w_.tunnels) {
      if (s >= t.s_begin && s <= t.s_end && !st_.open_tunnel) {
        // The earth mound over the tunnel: at the roof by the wall, falling away outwards.
        y = std::max(y, yb + t.height * (1.0f - smoothstep(0.0f, 0.6f * width, d)));
      }
    }
    if (st_.bridge_over_water) y = lerp(y, w_.bridge.water_y - kBasinDepth, basin_weight(s, d, width));
    p.y = y;
    return p;
  }

  // ---- the bridge over water ----------------------------------------------------------------

  static constexpr float kBasinDepth = 1.5f;  // water surface to the basin's floor

  // The stretch of kBridgeLength around the lap's highest point, and the water 3 m under the
  // lowest barrier foot there.
  void place_bridge() {
    constexpr float kBridgeLength = 60.0f;
    const float margin = 0.5f * kBridgeLength + 10.0f;
    float best_s = 0.3f * length(), best_y = -1e30f;  // where it goes when nothing is clear
    for (float s = 0.0f; s < length(); s += 5.0f) {
      const bool clear = s > margin && s < length() - margin && !near_feature(s, margin);
      if (clear && line().frame(s).position.y > best_y) {
        best_y = line().frame(s).position.y;
        best_s = s;
      }
    }
    TrackBridge& b = w_.bridge;
    b.s_begin = best_s - 0.5f * kBridgeLength;
    b.s_end = best_s + 0.5f * kBridgeLength;
    float lowest = 1e30f;
    for (float s = b.s_begin; s <= b.s_end; s += 1.0f) {
      const TrackFrame f = line().frame(s);
      for (const float side : {-1.0f, 1.0f})
        lowest = std::min(lowest, (f.position + f.right * (side * lay_.barrier)).y);
    }
    b.water_y = lowest - 3.0f;
    // The flat ground goes under the basin's floor, or its plane would cover the water.
    lay_.fallback_y = std::min(lay_.fallback_y, b.water_y - kBasinDepth - 0.5f);
  }

  // Whether s is within margin of a tunnel, the start area or the overpass.
  bool near_feature(float s, float margin) const {
    for (const TrackTunnel& t : w_.tunnels) {
      if (s > t.s_begin - margin && s < t.s_end + margin) return true;
    }
    if (std::fabs(s - 0.72f * length()) < margin + 20.0f) return true;  // the overpass
    return s < lay_.grandstand[1] + margin;
  }

  // 1 in the basin (along the bridge, out to 40 % of the terrain width), 0 away from it.
  float basin_weight(float s, float d, float width) const {
    const TrackBridge& b = w_.bridge;
    const float along = std::min(smoothstep(b.s_begin - 10.0f, b.s_begin + 5.0f, s),
                                 1.0f - smoothstep(b.s_end - 5.0f, b.s_end + 10.0f, s));
    return along * (1.0f - smoothstep(0.4f * width, 0.6f * width, d));
  }

  // The water: one strip following the road over the basin, barrier to 50 % of the terrain width
  // on each side, a little below the basin's rim so its edge is under the ground.
  void water() {
    const TrackBridge& b = w_.bridge;
    const std::vector<float> ss = rows(b.s_begin - 5.0f, b.s_end + 5.0f);
    std::vector<Vec3> grid;
    const float reach = lay_.barrier + 0.5f * std::min(lay_.width_side[0], lay_.width_side[1]);
    for (const float s : ss) {
      const TrackFrame f = line().frame(s);
      for (const float side : {-1.0f, 1.0f}) {
        Vec3 p = f.position + f.flat_right * (side * reach);
        p.y = b.water_y;
        grid.push_back(p);
      }
    }
    batches_.get("bridge/water", static_cast<std::uint32_t>(kMaterialCount))
        .add_grid(grid, ss.size(), 2, true, 1.0f, 0.1f);
  }

  static Material water_material() {
    Material m = make_material("water", {0.02f, 0.05f, 0.06f}, 0.05f, true);
    m.base_color_factor.a = 0.7f;
    m.alpha_mode = AlphaMode::blend;
    return m;
  }

  // Rows from s0 to s1 (inclusive) at about sample_step_m.
  std::vector<float> rows(float s0, float s1) const {
    const auto n = static_cast<std::size_t>(std::max(1.0f, std::ceil((s1 - s0) / st_.sample_step_m)));
    std::vector<float> out(n + 1);
    for (std::size_t i = 0; i <= n; ++i) out[i] = s0 + (s1 - s0) * static_cast<float>(i) / static_cast<float>(n);
    return out;
  }

  // [s0, s1] minus the tunnels, as intervals.
  std::vector<std::array<float, 2>> open_intervals(float s0, float s1) const {
    std::vector<std::array<float, 2>> out = {{s0, s1}};
    for (const TrackTunnel& t : w_.tunnels) {
      std::vector<std::array<float, 2>> next;
      for (const auto& iv : out) {
        if (t.s_end <= iv[0] || t.s_begin >= iv[1]) {
          next.push_back(iv);
          continue;
        }
        if (t.s_begin > iv[0]) next.push_back({iv[0], t.s_begin});
        if (t.s_end < iv[1]) next.push_back({t.s_end, iv[1]});
      }
      out = std::move(next);
    }
    return out;
  }

  // ---- road, barriers, terrain ------------------------------------------------------------

  // The road with its barriers and terrain, chunk by chunk, then the tunnels and the overpass.
  void build_road() {
    for (float s0 = 0.0f; s0 < length(); s0 += kChunkLength) {
      const float s1 = std::min(length(), s0 + kChunkLength);
      const std::string tag = chunk_tag(s0);
      road_chunk(s0, s1, tag);
      for (const int side : {-1, 1}) terrain_chunk(s0, s1, side, tag);
    }
    tunnels();
    overpass();
    if (st_.bridge_over_water) water();
  }

  // Everything beside the road: the start area, buildings and trees.
  void build_props() {
    gantry();
    grandstand();
    paddock();
    buildings();
    trees();
  }

  void road_chunk(float s0, float s1, const std::string& tag) {
    const std::vector<float> ss = rows(s0, s1);
    const float h = lay_.half_road, bo = lay_.barrier;
    const std::array<float, 5> asphalt = {-h, -0.5f * h, 0.0f, 0.5f * h, h};
    std::vector<Vec3> road, left, right;
    for (const float s : ss) {
      for (const float x : asphalt) road.push_back(line().surface_point(s, x));
      left.push_back(line().surface_point(s, -bo));
      left.push_back(line().surface_point(s, -h));
      right.push_back(line().surface_point(s, h));
      right.push_back(line().surface_point(s, bo));
    }
    batches_.get("road/" + tag, kAsphalt).add_grid(road, ss.size(), asphalt.size(), true, 0.25f, 0.1f);
    batches_.get("shoulders/" + tag, kShoulder).add_grid(left, ss.size(), 2, true, 1.0f, 0.1f);
    batches_.get("shoulders/" + tag, kShoulder).add_grid(right, ss.size(), 2, true, 1.0f, 0.1f);
    if (st_.double_sided_deck) deck_under(ss, batches_.get("deck/" + tag, kBridge));
    // Barriers: one double-sided wall on each side, outside tunnels.
    for (const auto& iv : open_intervals(s0, s1)) {
      if (iv[1] - iv[0] < 0.05f) continue;
      const std::vector<float> bs = rows(iv[0], iv[1]);
      for (const int side : {-1, 1}) {
        std::vector<Vec3> wall;
        for (const float s : bs) {
          const TrackFrame f = line().frame(s);
          const Vec3 foot = f.position + f.right * (static_cast<float>(side) * bo);
          wall.push_back(side > 0 ? foot : foot + kUp * st_.barrier_height_m);
          wall.push_back(side > 0 ? foot + kUp * st_.barrier_height_m : foot);
        }
        batches_.get("barriers/" + tag, kBarrier).add_grid(wall, bs.size(), 2, true, 1.0f, 0.1f);
      }
    }
  }

  // The deck under a chunk of road: its sides, underside and end caps, wound so that with the
  // road and shoulders on top it is one closed solid facing out (a grid's front is
  // cross(column direction, row direction); rows run along the road).
  void deck_under(const std::vector<float>& ss, MeshBatch& deck) {
    const float bo = lay_.barrier, t = st_.deck_thickness_m;
    std::vector<Vec3> left, right, bottom;
    for (const float s : ss) {
      const Vec3 down = line().frame(s).up * (-t);
      const Vec3 tl = line().surface_point(s, -bo), tr = line().surface_point(s, bo);
      left.insert(left.end(), {tl + down, tl});             // columns bottom to top: faces left
      right.insert(right.end(), {tr, tr + down});           // top to bottom: faces right
      bottom.insert(bottom.end(), {tr + down, tl + down});  // right to left: faces down
    }
    deck.add_grid(left, ss.size(), 2, true, 1.0f, 0.1f);
    deck.add_grid(right, ss.size(), 2, true, 1.0f, 0.1f);
    deck.add_grid(bottom, ss.size(), 2, true, 1.0f, 0.1f);
    deck_cap(ss.front(), -1.0f, deck);
    deck_cap(ss.back(), 1.0f, deck);
  }

  // A deck's end at arc length s, facing along the road (facing = +1) or back (-1): a fan from
  // the bottom left corner over the road's cross-section points.
  void deck_cap(float s, float facing, MeshBatch& deck) {
    const float h = lay_.half_road, bo = lay_.barrier;
    const TrackFrame f = line().frame(s);
    const Vec3 down = f.up * (-st_.deck_thickness_m);
    std::vector<Vec3> ring;  // bottom left, the top from left to right, bottom right
    ring.push_back(line().surface_point(s, -bo) + down);
    for (const float x : {-bo, -h, -0.5f * h, 0.0f, 0.5f * h, h, bo}) ring.push_back(line().surface_point(s, x));
    ring.push_back(line().surface_point(s, bo) + down);
    const Vec3 n = f.tangent * facing;
    std::vector<std::uint32_t> ids;
    for (const Vec3& p : ring) ids.push_back(deck.add_vertex(p, n, {0.0f, 0.0f}));
    for (std::size_t i = 1; i + 1 < ids.size(); ++i) {
      if (facing > 0.0f) {
        deck.add_triangle(ids[0], ids[i], ids[i + 1]);
      } else {
        deck.add_triangle(ids[0], ids[i + 1], ids[i]);
      }
    }
  }

  void terrain_chunk(float s0, float s1, int side, const std::string& tag) {
    static constexpr std::array<float, 15> kRows = {0, 0.5f, 1.5f, 3, 5, 8, 12, 17, 23, 30, 38, 47, 57, 68, 80};
    const float width = lay_.width_side[side_index(side)];
    const std::vector<float> ss = rows(s0, s1);
    std::vector<Vec3> grid;
    grid.reserve(ss.size() * kRows.size());
    for (const float s : ss) {
      for (std::size_t c = 0; c < kRows.size(); ++c) {
        // Columns left to right, so the grid's front faces up on both sides.
        const float d = kRows[side > 0 ? c : kRows.size() - 1 - c] / 80.0f * width;
        grid.push_back(terrain_point(s, side, d));
      }
    }
    batches_.get(std::string(side > 0 ? "terrain_right/" : "terrain_left/") + tag, kGrass)
        .add_grid(grid, ss.size(), kRows.size(), true, 0.5f, 0.1f);
  }

  void fallback_ground() {
    Vec3 lo{1e30f, 0, 1e30f}, hi{-1e30f, 0, -1e30f};
    for (float s = 0.0f; s < length(); s += 10.0f) {
      const Vec3 p = line().frame(s).position;
      lo = min(lo, p);
      hi = max(hi, p);
    }
    const float m = st_.terrain_width_m + 300.0f;
    const float y = lay_.fallback_y;
    batches_.get("ground", kGround)
        .add_quad({lo.x - m, y, hi.z + m}, {hi.x + m, y, hi.z + m}, {hi.x + m, y, lo.z - m}, {lo.x - m, y, lo.z - m});
  }

  // ---- tunnels ------------------------------------------------------------------------------

  void tunnels() {
    for (std::size_t ti = 0; ti < w_.tunnels.size(); ++ti) {
      const TrackTunnel& t = w_.tunnels[ti];
      const std::string tag = "tunnel" + std::to_string(ti);
      const std::vector<float> ss = rows(t.s_begin, t.s_end);
      std::vector<Vec3> left, right, roof;
      for (const float s : ss) {
        const TrackFrame f = line().frame(s);
        const Vec3 l = f.position - f.right * t.half_width, r = f.position + f.right * t.half_width;
        // An open tunnel's walls stand on the flat ground, through the terrain and past the road.
        const float below = st_.open_tunnel ? f.position.y - lay_.fallback_y : 0.0f;
        left.push_back(l + kUp * t.height);
        left.push_back(l - kUp * below);
        right.push_back(r - kUp * below);
        right.push_back(r + kUp * t.height);
        roof.push_back(r + kUp * t.height);
        roof.push_back(f.position + kUp * t.height);
        roof.push_back(l + kUp * t.height);
      }
      MeshBatch& walls = batches_.get(tag + "/walls", kTunnel);
      walls.add_grid(left, ss.size(), 2, true, 1.0f, 0.1f);
      walls.add_grid(right, ss.size(), 2, true, 1.0f, 0.1f);
      walls.add_grid(roof, ss.size(), 3, true, 1.0f, 0.1f);  // faces down, into the tunnel
      // Lamps along the roof's centre every 12 m.
      MeshBatch& lamps = batches_.get(tag + "/lamps", kTunnelLamp);
      for (float s = t.s_begin + 6.0f; s < t.s_end - 3.0f; s += 12.0f) {
        const TrackFrame f = line().frame(s);
        const Vec3 az = normalize(cross(f.flat_right, kUp));
        lamps.add_box(f.position + kUp * (t.height - 0.08f), f.flat_right, kUp, az, {0.25f, 0.06f, 0.8f}, nullptr,
                      true);
        ++w_.stats.tunnel_lamps;
      }
    }
  }

  // ---- overpass ----------------------------------------------------------------------------

  void overpass() {
    TrackOverpass& o = w_.overpass;
    o.s = 0.72f * length();
    const TrackFrame f = line().frame(o.s);
    o.direction = f.flat_right;
    o.centre = f.position + kUp * st_.overpass_clearance_m;
    o.half_span = lay_.barrier + 2.5f;
    o.half_width = 3.5f;
    const float room = std::min(lay_.width_side[0], lay_.width_side[1]) - 4.0f - (o.half_span - lay_.barrier);
    o.ramp_length = std::clamp(room, 8.0f, 60.0f);
    const Vec3 ax = normalize(cross(kUp, o.direction));  // along the track
    const float deck_thickness = 0.8f;
    MeshBatch& concrete = batches_.get("overpass/structure", kBridge);
    MeshBatch& asphalt = batches_.get("overpass/road", kAsphalt);
    MeshBatch& rail = batches_.get("overpass/railings", kBarrier);
    concrete.add_box(o.centre - kUp * (0.5f * deck_thickness), ax, kUp, o.direction,
                     {o.half_width, 0.5f * deck_thickness, o.half_span}, &asphalt, true);
    for (const int side : {-1, 1}) {
      const float sf = static_cast<float>(side);
      const Vec3 deck_end = o.centre + o.direction * (sf * o.half_span);
      const Vec3 ground = terrain_point(o.s, side, o.half_span - lay_.barrier + o.ramp_length);
      o.ramp_end[side_index(side)] = ground;
      // The ramp: a sloping road from the deck's end down to the ground, on an embankment.
      std::vector<Vec3> top;
      std::vector<Vec3> flank_l, flank_r;
      constexpr int kSteps = 8;
      for (int k = 0; k <= kSteps; ++k) {
        const float t = static_cast<float>(k) / kSteps;
        Vec3 c = deck_end + o.direction * (sf * o.ramp_length * t);
        c.y = lerp(deck_end.y, ground.y + 0.05f, t);
        const Vec3 l = c - ax * (sf * o.half_width), r = c + ax * (sf * o.half_width);
        top.push_back(l);
        top.push_back(r);
        const float foot = std::min(ground.y, c.y) - 1.0f;
        flank_l.push_back({l.x, foot, l.z});
        flank_l.push_back(l);
        flank_r.push_back(r);
        flank_r.push_back({r.x, foot, r.z});
      }
      // l and r swap with the direction, so one winding faces up on both ramps.
      asphalt.add_grid(top, kSteps + 1, 2, false, 1.0f, 0.1f);
      concrete.add_grid(flank_l, kSteps + 1, 2, true, 1.0f, 0.1f);
      concrete.add_grid(flank_r, kSteps + 1, 2, true, 1.0f, 0.1f);
      // Pillar beyond the track barrier and railings along the deck.
      const Vec3 pillar_top = o.centre + o.direction * (sf * (lay_.barrier + 1.2f)) - kUp * deck_thickness;
      const float pillar_foot = terrain_point(o.s, side, 1.2f).y - 1.0f;
      const float pillar_half = 0.5f * (pillar_top.y - pillar_foot);
      concrete.add_box({pillar_top.x, pillar_foot + pillar_half, pillar_top.z}, ax, kUp, o.direction,
                       {o.half_width - 0.5f, pillar_half, 0.6f});
      const Vec3 rail_c = o.centre + ax * (sf * o.half_width) + kUp * 0.5f;
      rail.add_box(rail_c, ax, kUp, o.direction, {0.15f, 0.5f, o.half_span});
    }
  }

  // ---- start area ----------------------------------------------------------------------------

  void gantry() {
    const TrackFrame f = line().frame(0.0f);
    const Vec3 az = normalize(cross(f.flat_right, kUp));
    const float reach = lay_.barrier + 0.9f;
    MeshBatch& steel = batches_.get("gantry/steel", kMetal);
    MeshBatch& lights = batches_.get("gantry/lights", kGantryLight);
    for (const int side : {-1, 1}) {
      const Vec3 foot = f.position + f.flat_right * (static_cast<float>(side) * reach);
      steel.add_box(foot + kUp * 3.5f, f.flat_right, kUp, az, {0.3f, 4.0f, 0.3f});
    }
    steel.add_box(f.position + kUp * 7.2f, f.flat_right, kUp, az, {reach + 0.3f, 0.5f, 0.4f}, nullptr, true);
    for (int k = -2; k <= 2; ++k) {
      lights.add_box(f.position + f.flat_right * (2.0f * static_cast<float>(k)) + kUp * 6.5f, f.flat_right, kUp, az,
                     {0.35f, 0.2f, 0.12f}, nullptr, true);
      ++w_.stats.gantry_lights;
    }
  }

  void grandstand() {
    const int side = -lay_.inner_side;
    const float sf = static_cast<float>(side);
    MeshBatch& seats = batches_.get("grandstand/seats", kSeats);
    MeshBatch& steel = batches_.get("grandstand/structure", kMetal);
    constexpr float kSeg = 6.0f;
    for (float s = lay_.grandstand[0]; s + kSeg <= lay_.grandstand[1] + 0.01f; s += kSeg) {
      const TrackFrame f = line().frame(s + 0.5f * kSeg);
      const float yb = (f.position + f.right * (sf * lay_.barrier)).y;
      const Vec3 az = normalize(cross(f.flat_right, kUp));
      auto at = [&](float d, float y) {
        Vec3 p = f.position + f.flat_right * (sf * (lay_.barrier + d));
        p.y = y;
        return p;
      };
      const float bottom = yb - 1.0f;
      for (int k = 0; k < 6; ++k) {
        const float top = yb + 0.5f + 0.55f * static_cast<float>(k);
        seats.add_box(at(3.5f + static_cast<float>(k), 0.5f * (top + bottom)), f.flat_right, kUp, az,
                      {0.5f, 0.5f * (top - bottom), 0.5f * kSeg + 0.02f});
      }
      steel.add_box(at(9.15f, 0.5f * (bottom + yb + 6.5f)), f.flat_right, kUp, az,
                    {0.15f, 0.5f * (yb + 6.5f - bottom), 0.5f * kSeg + 0.02f});
      steel.add_box(at(5.9f, yb + 6.6f), f.flat_right, kUp, az, {3.4f, 0.1f, 0.5f * kSeg + 0.02f}, nullptr, true);
      ++w_.stats.grandstand_segments;
    }
  }

  void paddock() {
    const int side = lay_.inner_side;
    const float sf = static_cast<float>(side);
    TrackPaddock& pad = w_.paddock;
    const float d0 = 1.0f, d1 = 1.0f + lay_.paddock_depth;
    // The apron: a level grid at the barrier foot's height (+2 cm) following the curve.
    const std::vector<float> ss = rows(lay_.paddock[0], lay_.paddock[1]);
    std::vector<Vec3> grid;
    for (const float s : ss) {
      const TrackFrame f = line().frame(s);
      const float y = (f.position + f.right * (sf * lay_.barrier)).y + 0.02f;
      for (const float d : {side > 0 ? d0 : d1, side > 0 ? d1 : d0}) {
        Vec3 p = f.position + f.flat_right * (sf * (lay_.barrier + d));
        p.y = y;
        grid.push_back(p);
      }
    }
    batches_.get("paddock/apron", kPaddock).add_grid(grid, ss.size(), 2, true, 1.0f, 0.1f);
    pad.s_begin = lay_.paddock[0];
    pad.s_end = lay_.paddock[1];
    pad.side = side;
    pad.d_begin = d0;
    pad.d_end = d1;
    // The garage: an open-fronted shed at the back of the apron, facing the track.
    const float sg = lerp(lay_.paddock[0], lay_.paddock[1], 0.6f);
    const TrackFrame f = line().frame(sg);
    const float floor_y = (f.position + f.right * (sf * lay_.barrier)).y + 0.02f;
    const float half_depth = std::min(2.5f, 0.5f * (lay_.paddock_depth - 2.0f));
    const float half_len = 3.0f, half_h = 1.6f;
    Vec3 centre = f.position + f.flat_right * (sf * (lay_.barrier + d1 - 0.5f - half_depth));
    centre.y = floor_y + half_h;
    const Vec3 ax = f.flat_right * sf;  // towards the back wall
    const Vec3 az = normalize(cross(ax, kUp));
    pad.garage = {centre, {}, {half_depth, half_h, half_len}};
    pad.garage.rotation = quat_from_frame(ax, kUp, az);
    MeshBatch& g = batches_.get("paddock/garage", kGarage);
    g.add_box(centre + ax * (half_depth + 0.1f), ax, kUp, az, {0.1f, half_h, half_len + 0.2f});
    for (const float e : {-1.0f, 1.0f})
      g.add_box(centre + az * (e * (half_len + 0.1f)), ax, kUp, az, {half_depth, half_h, 0.1f});
    g.add_box(centre + kUp * (half_h + 0.1f), ax, kUp, az, {half_depth + 0.2f, 0.1f, half_len + 0.2f}, nullptr, true);
  }

  // The rotation whose matrix has columns ax, ay, az (orthonormal, right-handed).
  static Quat quat_from_frame(const Vec3& ax, const Vec3& ay, const Vec3& az) {
    const Mat3 m = Mat3::from_columns(ax, ay, az);
    const float tr = m.m[0][0] + m.m[1][1] + m.m[2][2];
    Quat q;
    if (tr > 0.0f) {
      const float s = 2.0f * std::sqrt(1.0f + tr);
      q = {(m.m[2][1] - m.m[1][2]) / s, (m.m[0][2] - m.m[2][0]) / s, (m.m[1][0] - m.m[0][1]) / s, 0.25f * s};
    } else if (m.m[0][0] > m.m[1][1] && m.m[0][0] > m.m[2][2]) {
      const float s = 2.0f * std::sqrt(1.0f + m.m[0][0] - m.m[1][1] - m.m[2][2]);
      q = {0.25f * s, (m.m[0][1] + m.m[1][0]) / s, (m.m[0][2] + m.m[2][0]) / s, (m.m[2][1] - m.m[1][2]) / s};
    } else if (m.m[1][1] > m.m[2][2]) {
      const float s = 2.0f * std::sqrt(1.0f + m.m[1][1] - m.m[0][0] - m.m[2][2]);
      q = {(m.m[0][1] + m.m[1][0]) / s, 0.25f * s, (m.m[1][2] + m.m[2][1]) / s, (m.m[0][2] - m.m[2][0]) / s};
    } else {
      const float s = 2.0f * std::sqrt(1.0f + m.m[2][2] - m.m[0][0] - m.m[1][1]);
      q = {(m.m[0][2] + m.m[2][0]) / s, (m.m[1][2] + m.m[2][1]) / s, 0.25f * s, (m.m[1][0] - m.m[0][1]) / s};
    }
    if (q.w < 0.0f) q = {-q.x, -q.y, -q.z, -q.w};
    return normalize(q);
  }

  // ---- buildings and trees -----------------------------------------------------------------

  struct Footprint {
    float s0, s1, d0, d1;
    int side;
  };

  // Places that props keep out of: the start area, tunnel mouths and the overpass corridor.
  bool blocked(float s, int side, float d, float margin) const {
    const float L = length();
    if (s < lay_.grandstand[1] + 15.0f || s > L - 25.0f) {
      // The start area: gantry, grandstand and paddock.
      if (d < (side == lay_.inner_side ? lay_.paddock_depth + 8.0f : 20.0f)) return true;
    }
    for (const TrackTunnel& t : w_.tunnels) {
      if (s > t.s_begin - 25.0f - margin && s < t.s_end + 25.0f + margin && d < 8.0f + margin) return true;
    }
    if (std::fabs(s - w_.overpass.s) < w_.overpass.half_width + 8.0f + margin) return true;
    if (st_.bridge_over_water && s > w_.bridge.s_begin - 15.0f - margin && s < w_.bridge.s_end + 15.0f + margin)
      return true;
    for (const Footprint& fp : footprints_) {
      if (fp.side == side && s > fp.s0 - margin && s < fp.s1 + margin && d > fp.d0 - margin && d < fp.d1 + margin)
        return true;
    }
    return false;
  }

  void buildings() {
    TrackRng rng = rng_.fork(5);
    if (st_.prop_density <= 0.0f) return;
    const float step = 90.0f / st_.prop_density;
    for (const int side : {-1, 1}) {
      const float width = lay_.width_side[side_index(side)];
      for (float s = 0.5f * step; s < length() - 10.0f; s += step) {
        const float along = rng.uniform(8.0f, 22.0f), depth = rng.uniform(8.0f, 16.0f),
                    height = rng.uniform(5.0f, 16.0f);
        const float accept = rng.uniform();
        const float sc = s + rng.uniform(-0.3f, 0.3f) * step;
        const float d = rng.uniform(14.0f, std::max(14.0f, width - depth - 4.0f));
        const auto material = static_cast<std::uint32_t>(kWallA + rng.below(3));
        if (accept > 0.55f || width < 14.0f + depth + 4.0f) continue;
        if (blocked(sc, side, d, along) || blocked(sc, side, d + depth, along) || sc < 0.0f || sc > length()) continue;
        const TrackFrame f = line().frame(sc);
        const Vec3 ground = terrain_point(sc, side, d + 0.5f * depth);
        float base = ground.y;
        for (const float dd : {d, d + depth}) base = std::min(base, terrain_point(sc, side, dd).y);
        base -= 1.5f;
        const float top = ground.y + height;
        Vec3 centre = ground;
        centre.y = 0.5f * (base + top);
        const Vec3 az = normalize(cross(f.flat_right, kUp));
        batches_.get("buildings/" + chunk_tag(sc), material)
            .add_box(centre, f.flat_right, kUp, az, {0.5f * depth, 0.5f * (top - base), 0.5f * along},
                     &batches_.get("buildings/" + chunk_tag(sc), kRoof));
        // Footprint in track coordinates (s, d); a curve makes it approximate, hence margins.
        footprints_.push_back({sc - 0.5f * along, sc + 0.5f * along, d, d + depth, side});
        ++w_.stats.buildings;
      }
    }
  }

  void trees() {
    TrackRng rng = rng_.fork(6);
    if (st_.prop_density <= 0.0f) return;
    const float step = 14.0f / st_.prop_density;
    for (const int side : {-1, 1}) {
      const float width = lay_.width_side[side_index(side)];
      if (width < 12.0f) continue;
      for (float s = 0.0f; s < length(); s += step) {
        const float sc = s + rng.uniform(0.0f, step);
        const float d = rng.uniform(6.0f, width - 4.0f);
        const float scale = rng.uniform(0.8f, 1.3f);
        const float turn = rng.uniform(0.0f, kPi / 3.0f);
        const float accept = rng.uniform();
        if (accept > 0.7f || sc >= length() || blocked(sc, side, d, 2.0f)) continue;
        const Vec3 base = terrain_point(sc, side, d) - kUp * 0.3f;
        const std::string tag = chunk_tag(sc);
        const TrackFrame f = line().frame(sc);
        const Vec3 az = normalize(cross(f.flat_right, kUp));
        batches_.get("trees/" + tag, kBark)
            .add_box(base + kUp * (1.9f * scale), f.flat_right, kUp, az, {0.2f * scale, 1.9f * scale, 0.2f * scale});
        MeshBatch& cards = batches_.get("trees/" + tag, kFoliage);
        for (int k = 0; k < 3; ++k) {
          const float a = turn + static_cast<float>(k) * kPi / 3.0f;
          const Vec3 dir{std::cos(a), 0.0f, std::sin(a)};
          const Vec3 half = dir * (2.5f * scale);
          const Vec3 lo = base + kUp * (2.0f * scale), hi = base + kUp * (7.0f * scale);
          cards.add_quad(lo - half, lo + half, hi + half, hi - half);
        }
        ++w_.stats.trees;
      }
    }
  }

  // ---- lights, camera ----------------------------------------------------------------------

  void lights_and_camera() {
    Light sun;
    sun.name = "sun";
    sun.type = LightType::directional;
    sun.color = w_.sky.sun_colour;
    sun.intensity = w_.sky.sun_illuminance;
    sun.direction = -w_.sky.sun_direction;
    w_.scene.lights.push_back(sun);
    Camera cam;
    cam.name = "start";
    cam.yfov = 0.9f;
    cam.aspect_ratio = 16.0f / 9.0f;
    cam.znear = 0.1f;
    const TrackFrame f = line().frame(length() - 30.0f);
    cam.position = f.position + kUp * 2.5f;
    const Vec3 back = -normalize(Vec3{f.tangent.x, 0.0f, f.tangent.z});
    const Vec3 right = normalize(cross(kUp, back));
    cam.orientation = Mat3::from_columns(right, cross(back, right), back);
    w_.scene.cameras.push_back(cam);
  }

  const TrackSettings& st_;
  TrackWorld& w_;
  TrackRng rng_;
  Layout lay_;
  MeshBatches batches_;
  std::vector<Footprint> footprints_;
};

}  // namespace

Result<TrackWorld> generate_track(const TrackSettings& settings) {
  if (Status s = validate_track_settings(settings); !s.ok()) {
    Error e = s.error();
    e.file = "track settings";
    return e;
  }
  TrackWorld world;
  TrackBuilder(settings, world).build();
  SceneTrack track;
  track.centreline = resample_centreline(world.centreline, kTrackRecordSpacing);
  track.road_width = settings.road_width_m;
  for (const TrackTunnel& t : world.tunnels) track.tunnels.push_back({t.s_begin, t.s_end});
  world.scene.track = std::move(track);
  world.scene.source = "procedural track (seed " + std::to_string(settings.seed) + ", " +
                       std::to_string(static_cast<int>(std::lround(settings.length_m))) + " m)";
  return world;
}

}  // namespace probekit::scene
