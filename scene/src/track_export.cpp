// The track world as one .glb (track_export.h).
#include "probekit/scene/track_export.h"

#include <nlohmann/json.hpp>

#include "probekit/scene/gltf_export.h"

namespace probekit::scene {

std::string track_sky_extras_json(const TrackSky& sky) {
  using Json = nlohmann::ordered_json;
  auto v = [](const Vec3& a) { return Json::array({a.x, a.y, a.z}); };
  const Json extras = {{"probekit_sky",
                        {{"sun_direction", v(sky.sun_direction)},
                         {"sun_colour", v(sky.sun_colour)},
                         {"sun_illuminance", sky.sun_illuminance},
                         {"sky_radiance", v(sky.sky_radiance)},
                         {"ground_radiance", v(sky.ground_radiance)},
                         {"global_probe", "sky"}}}};
  return extras.dump();
}

Scene track_scene_with_volumes(const TrackWorld& world, const VolumePlacement& placement) {
  Scene scene = world.scene;
  scene.volumes = placement.volumes;
  return scene;
}

Result<std::vector<std::uint8_t>> export_track_glb(const TrackWorld& world, const VolumePlacement& placement) {
  GltfExportOptions options;
  options.generator = "probekit track";
  options.scene_extras_json = track_sky_extras_json(world.sky);
  return export_glb(track_scene_with_volumes(world, placement), options);
}

}  // namespace probekit::scene
