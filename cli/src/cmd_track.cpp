// probekit track: generates the procedural race track (probekit/scene/track.h), places probe
// volumes along it (volume_placement.h) and writes it as a .glb with the volumes as node extras
// (track_export.h), optionally with the volumes as a sidecar JSON and a top-down map. Thin glue.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cancel_signals.h"
#include "cli_args.h"
#include "command_registry.h"
#include "probekit/bake/publish.h"
#include "probekit/io/png.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/scene/gltf_export.h"
#include "probekit/scene/track.h"
#include "probekit/scene/track_export.h"
#include "probekit/scene/track_map.h"
#include "probekit/scene/volume_placement.h"

namespace probekit::cli {
namespace {

struct TrackOptions {
  scene::TrackSettings track;
  scene::VolumePlacementSettings volumes;
  std::string glb;
  std::string volumes_json;
  std::string picture;
  int picture_size = 1024;
};

// The track, its sidecar and its picture are published together (publish.h).
int run_track(const TrackOptions& o) {
  if (lower_extension(o.glb) != ".glb")
    throw UsageError(o.glb + ": the track is written as binary glTF (use a .glb name)");
  if (!o.picture.empty() && lower_extension(o.picture) != ".png")
    throw UsageError(o.picture + ": the map is written as PNG (use a .png name)");
  check_outputs({{"the track", o.glb}, {"--volumes-json", o.volumes_json}, {"--picture", o.picture}}, {});
  const bake::OutputLock lock = value_or_throw(bake::OutputLock::acquire(o.glb));
  std::atomic<bool> cancel{false};
  const CancelSignalGuard cancel_signals(cancel);
  const auto t0 = std::chrono::steady_clock::now();
  Result<scene::TrackWorld> generated = scene::generate_track(o.track);
  if (!generated.ok()) throw UsageError(generated.error().to_string());
  const scene::TrackWorld& world = *generated;
  Result<scene::VolumePlacement> placed = scene::place_volumes(world, o.volumes);
  if (!placed.ok()) throw UsageError(placed.error().to_string());
  const scene::VolumePlacement& placement = *placed;
  const auto t1 = std::chrono::steady_clock::now();
  const std::vector<std::uint8_t> glb = value_or_throw(scene::export_track_glb(world, placement));
  bake::Publication publication(std::filesystem::path(o.glb).stem().string());
  value_or_throw(publication.stage(o.glb, [&](const std::filesystem::path& p) { return write_file_atomic(p, glb); }));
  if (!o.volumes_json.empty()) {
    value_or_throw(publication.stage_text(o.volumes_json, scene::volumes_sidecar_json(placement.volumes)));
  }
  if (!o.picture.empty()) {
    const io::WorldPicture pic = scene::render_track_map(world, placement, o.picture_size);
    value_or_throw(publication.stage(o.picture, [&](const std::filesystem::path& p) {
      return io::write_png(p, io::to_rgb8(pic.image));
    }));
  }
  if (cancel.load()) return report_cancelled("track", o.glb);
  value_or_throw(publication.commit());
  const auto t2 = std::chrono::steady_clock::now();
  const double km = static_cast<double>(world.centreline.length()) / 1000.0;
  const std::uint64_t probes = placement.probe_count();
  std::printf("track: %.0f m (%.0f m along the road), seed %llu\n", static_cast<double>(world.centreline.length()),
              static_cast<double>(world.centreline.length_3d()), static_cast<unsigned long long>(o.track.seed));
  std::printf(
      "  scene: %zu meshes, %zu triangles, %zu materials; %zu tunnel(s), 1 overpass, %zu buildings, %zu trees, %zu "
      "grandstand segments\n",
      world.scene.meshes.size(), world.scene.triangle_count(), world.scene.materials.size(), world.tunnels.size(),
      world.stats.buildings, world.stats.trees, world.stats.grandstand_segments);
  std::printf("  volumes: %zu (road %zu, tunnel %zu, 1D %zu, 2D %zu, point %zu), %llu probes (%.0f per km)\n",
              placement.volumes.size(), placement.count(scene::PlacedVolumeKind::road),
              placement.count(scene::PlacedVolumeKind::tunnel), placement.count(scene::PlacedVolumeKind::overpass_line),
              placement.count(scene::PlacedVolumeKind::paddock_sheet),
              placement.count(scene::PlacedVolumeKind::garage_point), static_cast<unsigned long long>(probes),
              static_cast<double>(probes) / km);
  for (const auto& [name, bytes] : {std::pair{"float32", 108}, std::pair{"half", 54}, std::pair{"compact32", 32}}) {
    const double total = static_cast<double>(probes) * bytes;
    std::printf("  probe memory %-9s (%3d B a probe): %8.1f KiB, %7.1f KiB per km\n", name, bytes, total / 1024.0,
                total / 1024.0 / km);
  }
  std::printf("wrote %s (%zu bytes)%s%s%s%s\n", o.glb.c_str(), glb.size(), o.volumes_json.empty() ? "" : ", ",
              o.volumes_json.c_str(), o.picture.empty() ? "" : ", ", o.picture.c_str());
  std::fprintf(stderr, "generate + place %.2f s, export %.2f s\n", std::chrono::duration<double>(t1 - t0).count(),
               std::chrono::duration<double>(t2 - t1).count());
  return 0;
}

const CommandRegistration kTrackCommand(60, [](CLI::App& app, int& exit_code) {
  auto o = std::make_shared<TrackOptions>();
  CLI::App* cmd = app.add_subcommand(
      "track", "Generate the procedural race track with probe volumes along it and export it as .glb");
  cmd->add_option("--length", o->track.length_m, "lap length in metres (default 3000, 200..12000)");
  cmd->add_option("--seed", o->track.seed, "random seed: the same seed gives the same bytes (default 1)");
  cmd->add_option("--export", o->glb, "the .glb to write (volumes in node extras, sky in scene extras)")->required();
  cmd->add_option("--volumes-json", o->volumes_json,
                  "also write the volumes as a sidecar JSON (probekit bake --volumes)");
  cmd->add_option("--picture", o->picture, "also write a top-down map of the track and its volumes (.png)");
  cmd->add_option("--picture-size", o->picture_size, "pixels along the map's longer side (default 1024)")
      ->check(CLI::Range(16, 8192));
  cmd->add_option("--road-width", o->track.road_width_m, "asphalt width in metres (default 12)");
  cmd->add_option("--step", o->track.sample_step_m, "mesh resolution along the road in metres (default 2)");
  cmd->add_option("--props", o->track.prop_density, "tree and building density, 0..4 (default 1)");
  cmd->add_option("--segment", o->volumes.segment_length_m, "road volume length in metres (default 40)");
  cmd->add_option("--spacing-along", o->volumes.spacing_along_m, "probe spacing along the road, metres (default 4)");
  cmd->add_option("--spacing-across", o->volumes.spacing_across_m, "probe spacing across the road, metres (default 4)");
  cmd->add_option("--spacing-up", o->volumes.spacing_up_m, "probe spacing upwards, metres (default 3)");
  cmd->add_flag("--double-sided-deck", o->track.double_sided_deck,
                "hard case: the road is a closed deck of double-sided materials (--deck-thickness)");
  cmd->add_option("--deck-thickness", o->track.deck_thickness_m, "deck thickness in metres (default 1.4, 0.2..5)");
  cmd->add_flag("--open-tunnel", o->track.open_tunnel,
                "hard case: the tunnel is a thin shell in the open, with no floor at road level");
  cmd->add_flag("--bridge-over-water", o->track.bridge_over_water,
                "hard case: the road crosses a basin of blended water on a bridge");
  cmd->callback([o, &exit_code]() {
    exit_code = run_track(*o);
  });
});

}  // namespace
}  // namespace probekit::cli
