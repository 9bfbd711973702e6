// Automatic volume placement along the track (volume_placement.h): boxes fitted to sampled
// points of the road surface in a frame rotated to the road.
#include "probekit/scene/volume_placement.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "probekit/runtime/world/probe_world.h"
#include "transform.h"

namespace probekit::scene {
namespace {

constexpr Vec3 kUp{0.0f, 1.0f, 0.0f};
constexpr float kSampleStep = 0.5f;  // metres along the road between fitted points
constexpr float kSlack = 0.05f;      // added to every fitted inner half extent

// Fits a volume to points in the frame (ax, ay, az): inner box = the points' bounding box in
// that frame plus kSlack, outer box = inner + fade.
class BoxFit {
 public:
  BoxFit(const Vec3& origin, const Vec3& ax, const Vec3& ay, const Vec3& az)
      : origin_(origin), rot_(Mat3::from_columns(ax, ay, az)) {}
  void add(const Vec3& p) {
    const Vec3 l = transpose(rot_) * (p - origin_);
    lo_ = min(lo_, l);
    hi_ = max(hi_, l);
  }
  VolumeDescription volume(const std::string& name, const Vec3& fade) const {
    VolumeDescription v;
    v.name = name;
    v.source = "volume placement";
    const Vec3 inner = (hi_ - lo_) * 0.5f + Vec3{kSlack, kSlack, kSlack};
    v.box.centre = origin_ + rot_ * ((lo_ + hi_) * 0.5f);
    v.box.rotation = detail::quat_from_rotation(rot_);
    v.box.half_extents = inner + fade;
    v.fade_distance = fade;
    v.environment_capture_point = v.box.centre;
    return v;
  }

 private:
  Vec3 origin_;
  Mat3 rot_;
  Vec3 lo_{1e30f, 1e30f, 1e30f};
  Vec3 hi_{-1e30f, -1e30f, -1e30f};
};

void set_spacing(VolumeDescription& v, const Vec3& spacing) {
  v.spacing = spacing;
  v.density = {density_for_spacing(v.box.half_extents.x, spacing.x),
               density_for_spacing(v.box.half_extents.y, spacing.y),
               density_for_spacing(v.box.half_extents.z, spacing.z)};
}

std::uint32_t along_count(float half_extent, float spacing) {
  return std::max(1u, density_for_spacing(half_extent, spacing));
}

std::string numbered(const char* prefix, std::size_t i) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%s %04zu", prefix, i);
  return buf;
}

}  // namespace

Status validate_volume_placement_settings(const VolumePlacementSettings& s) {
  auto check = [](float v, float lo, float hi, const char* name) -> Status {
    if (!(std::isfinite(v) && v >= lo && v <= hi)) {
      return Error{"", name, "must be a finite number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]"};
    }
    return Ok{};
  };
  for (const Status& st :
       {check(s.segment_length_m, 5.0f, 500.0f, "segment_length_m"),
        check(s.spacing_across_m, 0.25f, 50.0f, "spacing_across_m"),
        check(s.spacing_up_m, 0.25f, 50.0f, "spacing_up_m"), check(s.spacing_along_m, 0.25f, 50.0f, "spacing_along_m"),
        check(s.height_m, 0.5f, 50.0f, "height_m"), check(s.below_m, 0.0f, 10.0f, "below_m"),
        check(s.side_margin_m, 0.0f, 20.0f, "side_margin_m"), check(s.fade_along_m, 0.05f, 50.0f, "fade_along_m"),
        check(s.fade_across_m, 0.05f, 50.0f, "fade_across_m"), check(s.fade_up_m, 0.05f, 50.0f, "fade_up_m")}) {
    if (!st.ok()) return st;
  }
  return Ok{};
}

const char* to_string(PlacedVolumeKind kind) {
  switch (kind) {
    case PlacedVolumeKind::road: return "road";
    case PlacedVolumeKind::tunnel: return "tunnel";
    case PlacedVolumeKind::overpass_line: return "overpass line (1D)";
    case PlacedVolumeKind::paddock_sheet: return "paddock sheet (2D)";
    case PlacedVolumeKind::garage_point: return "garage point";
  }
  return "?";
}

std::uint64_t VolumePlacement::probe_count() const {
  std::uint64_t n = 0;
  for (const VolumeDescription& v : volumes) n += v.density.count();
  return n;
}

std::size_t VolumePlacement::count(PlacedVolumeKind kind) const {
  return static_cast<std::size_t>(std::count(kinds.begin(), kinds.end(), kind));
}

bool inside_inner_box(const VolumeDescription& volume, const Vec3& p, float tolerance) {
  const Vec3 l = world_to_local(volume.box, p);
  const Vec3 inner = volume.box.half_extents - volume.fade_distance;
  for (int a = 0; a < 3; ++a) {
    if (!(std::fabs(l[a]) <= inner[a] + tolerance)) return false;
  }
  return true;
}

namespace {

void add_volume(VolumePlacement& out, VolumeDescription v, PlacedVolumeKind kind) {
  out.volumes.push_back(std::move(v));
  out.kinds.push_back(kind);
}

// The road chain: segments of about segment_length_m, cut at tunnel mouths.
void place_road_chain(const TrackWorld& world, const VolumePlacementSettings& st, VolumePlacement& out) {
  const TrackCentreline& line = world.centreline;
  const float length = line.length();
  const float reach = 0.5f * world.settings.road_width_m + world.settings.shoulder_m + st.side_margin_m;
  std::vector<float> cuts = {0.0f, length};
  for (const TrackTunnel& t : world.tunnels) cuts.insert(cuts.end(), {t.s_begin, t.s_end});
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  const Vec3 fade{st.fade_across_m, st.fade_up_m, st.fade_along_m};
  const Vec3 spacing{st.spacing_across_m, st.spacing_up_m, st.spacing_along_m};
  std::size_t road_index = 0;
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    const float a = cuts[c], b = cuts[c + 1];
    if (b - a < 1e-3f) continue;
    const bool tunnel = world.in_tunnel(0.5f * (a + b));
    const auto parts = static_cast<std::size_t>(std::max(1.0f, std::round((b - a) / st.segment_length_m)));
    for (std::size_t k = 0; k < parts; ++k) {
      const float s0 = a + (b - a) * static_cast<float>(k) / static_cast<float>(parts);
      const float s1 = a + (b - a) * static_cast<float>(k + 1) / static_cast<float>(parts);
      const TrackFrame mid = line.frame(0.5f * (s0 + s1));
      const Vec3 ax = mid.right, ay = mid.up, az = cross(ax, ay);
      BoxFit fit(mid.position, ax, ay, az);
      const auto steps = static_cast<std::size_t>(std::ceil((s1 - s0) / kSampleStep));
      for (std::size_t i = 0; i <= steps; ++i) {
        const float s = s0 + (s1 - s0) * static_cast<float>(i) / static_cast<float>(steps);
        const TrackFrame f = line.frame(s);
        for (const float lateral : {-reach, reach}) {
          const Vec3 p = f.position + f.right * lateral;
          fit.add(p - f.up * st.below_m);
          fit.add(p + f.up * st.height_m);
        }
      }
      VolumeDescription v = fit.volume(numbered(tunnel ? "tunnel" : "road", road_index++), fade);
      set_spacing(v, spacing);
      if (tunnel) {
        v.priority = st.tunnel_priority;
        v.environment_map = st.tunnel_environment_maps;
      }
      out.segment_starts.push_back(s0);
      add_volume(out, std::move(v), tunnel ? PlacedVolumeKind::tunnel : PlacedVolumeKind::road);
    }
  }
}

// The overpass road: 1D lines on the deck and the ramps.
void place_overpass_lines(const TrackWorld& world, const VolumePlacementSettings& st, VolumePlacement& out) {
  const TrackOverpass& o = world.overpass;
  const Vec3 along_track = normalize(cross(kUp, o.direction));
  const Vec3 line_fade{0.5f, 0.5f, 2.0f};
  auto line_volume = [&](const Vec3& from, const Vec3& to, const std::string& name) {
    const Vec3 az = normalize(to - from);
    const Vec3 ax = along_track;
    const Vec3 ay = normalize(cross(az, ax));
    BoxFit fit(from, ax, ay, az);
    for (const Vec3& end : {from, to}) {
      for (const float side : {-1.0f, 1.0f}) {
        fit.add(end + ax * (side * o.half_width) - ay * 0.5f);
        fit.add(end + ax * (side * o.half_width) + ay * 3.5f);
      }
    }
    VolumeDescription v = fit.volume(name, line_fade);
    v.density = {1, 1, along_count(v.box.half_extents.z, st.spacing_along_m)};
    v.priority = 2;
    add_volume(out, std::move(v), PlacedVolumeKind::overpass_line);
  };
  const Vec3 deck_a = o.centre - o.direction * o.half_span, deck_b = o.centre + o.direction * o.half_span;
  line_volume(deck_a, deck_b, "overpass deck");
  line_volume(o.ramp_end[0] + kUp * 0.05f, deck_a, "overpass ramp 0");
  line_volume(deck_b, o.ramp_end[1] + kUp * 0.05f, "overpass ramp 1");
}

// The paddock: a 2D sheet.
void place_paddock_sheet(const TrackWorld& world, const VolumePlacementSettings& st, VolumePlacement& out) {
  const TrackCentreline& line = world.centreline;
  const TrackPaddock& pad = world.paddock;
  const float sf = static_cast<float>(pad.side);
  const TrackFrame mid = line.frame(0.5f * (pad.s_begin + pad.s_end));
  const Vec3 az = normalize(cross(mid.flat_right, kUp));
  BoxFit fit(mid.position, mid.flat_right, kUp, az);
  const float barrier = 0.5f * world.settings.road_width_m + world.settings.shoulder_m;
  for (float s = pad.s_begin; s <= pad.s_end + 1e-3f; s += 1.0f) {
    const TrackFrame f = line.frame(s);
    const float y = (f.position + f.right * (sf * barrier)).y + 0.02f;
    for (const float d : {pad.d_begin, pad.d_end}) {
      Vec3 p = f.position + f.flat_right * (sf * (barrier + d));
      p.y = y + 0.3f;
      fit.add(p);
      p.y = y + 3.0f;
      fit.add(p);
    }
  }
  VolumeDescription v = fit.volume("paddock sheet", {1.0f, 0.5f, 1.0f});
  v.density = {along_count(v.box.half_extents.x, st.spacing_along_m), 1,
               along_count(v.box.half_extents.z, st.spacing_along_m)};
  v.priority = 1;
  add_volume(out, std::move(v), PlacedVolumeKind::paddock_sheet);
}

// The garage: a point.
void place_garage_point(const TrackWorld& world, VolumePlacement& out) {
  VolumeDescription v;
  v.name = "garage point";
  v.source = "volume placement";
  v.box = world.paddock.garage;
  v.box.half_extents = max(v.box.half_extents - Vec3{0.1f, 0.1f, 0.1f}, Vec3{0.2f, 0.2f, 0.2f});
  v.fade_distance = min(Vec3{0.5f, 0.5f, 0.5f}, v.box.half_extents);
  v.density = {1, 1, 1};
  v.priority = 3;
  v.environment_capture_point = v.box.centre;
  add_volume(out, std::move(v), PlacedVolumeKind::garage_point);
}

}  // namespace

Result<VolumePlacement> place_volumes(const TrackWorld& world, const VolumePlacementSettings& st) {
  if (Status s = validate_volume_placement_settings(st); !s.ok()) {
    Error e = s.error();
    e.file = "volume placement settings";
    return e;
  }
  VolumePlacement out;
  out.global_probe = sky_global_probe(world.sky);
  place_road_chain(world, st, out);
  if (st.overpass_lines) place_overpass_lines(world, st, out);
  if (st.paddock_sheet) place_paddock_sheet(world, st, out);
  if (st.garage_point) place_garage_point(world, out);
  return out;
}

}  // namespace probekit::scene
