// Top-down map of the track and its volumes (track_map.h): the io volume picture, with the
// road drawn over it by stepping along the centreline at a third of a pixel.
#include "probekit/scene/track_map.h"

#include <cmath>

namespace probekit::scene {

ProbeWorld placement_world(const VolumePlacement& placement) {
  ProbeWorld world;
  world.global_probe = placement.global_probe;
  for (const VolumeDescription& v : placement.volumes) world.volumes.push_back(to_probe_volume(v));
  return world;
}

io::WorldPicture render_track_map(const TrackWorld& world, const VolumePlacement& placement, int max_size,
                                  bool draw_probes) {
  io::WorldPictureSettings settings;
  settings.max_size = max_size;
  settings.draw_probes = draw_probes;
  return render_track_map(world, placement_world(placement), settings);
}

io::WorldPicture render_track_map(const TrackWorld& world, const ProbeWorld& probes,
                                  const io::WorldPictureSettings& settings) {
  io::WorldPicture pic = io::render_world_top_down(probes, settings);
  auto plot = [&pic](const Vec3& p, const Vec3& colour) {
    const auto x = static_cast<int>(std::floor((p.x - pic.min_x) / pic.metres_per_pixel));
    const auto y = static_cast<int>(std::floor((p.z - pic.min_z) / pic.metres_per_pixel));
    if (x >= 0 && y >= 0 && x < pic.image.width && y < pic.image.height) pic.image.set(x, y, colour);
  };
  const TrackCentreline& line = world.centreline;
  const float half = 0.5f * world.settings.road_width_m;
  const float step = std::max(0.05f, pic.metres_per_pixel / 3.0f);
  for (float s = 0.0f; s < line.length(); s += step) {
    const Vec3 colour = world.in_tunnel(s) ? Vec3{1.0f, 0.55f, 0.1f} : Vec3{0.15f, 0.15f, 0.15f};
    plot(line.surface_point(s, -half), colour);
    plot(line.surface_point(s, half), colour);
  }
  const TrackOverpass& o = world.overpass;
  const Vec3 across = normalize(cross(Vec3{0.0f, 1.0f, 0.0f}, o.direction));
  const Vec3 a = o.ramp_end[0], b = o.ramp_end[1];
  const float len = length(b - a);
  for (float t = 0.0f; t <= len; t += step) {
    const Vec3 c = a + (b - a) * (t / len);
    plot(c - across * o.half_width, {1.0f, 1.0f, 1.0f});
    plot(c + across * o.half_width, {1.0f, 1.0f, 1.0f});
  }
  const OrientedBox& g = world.paddock.garage;
  for (float u = -1.0f; u <= 1.0f; u += step / std::max(g.half_extents.x, 0.1f)) {
    for (const float v : {-1.0f, 1.0f}) {
      plot(local_to_world(g, {u * g.half_extents.x, 0.0f, v * g.half_extents.z}), {1.0f, 0.0f, 1.0f});
      plot(local_to_world(g, {v * g.half_extents.x, 0.0f, u * g.half_extents.z}), {1.0f, 0.0f, 1.0f});
    }
  }
  return pic;
}

}  // namespace probekit::scene
