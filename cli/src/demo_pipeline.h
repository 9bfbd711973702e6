// probekit demo: the project's main job in one call. Generates the procedural race track with
// its probe volumes, bakes it, captures its environment maps, verifies the baked world against
// path-traced references, renders previews of probe-lit car-sized proxies at several places
// along the track beside their path-traced truth, and writes everything (world, maps, pictures,
// an HTML report) into one folder.
//
// The phases and their outputs (all under DemoSettings::out_dir, each file written to a
// temporary name and renamed):
//   generate  track.glb (the track with its volumes as node extras: open it in Blender or any
//             glTF viewer, adjust the boxes, `probekit bake track.glb` again)
//   bake      world.probes (float32), world.bake.json (the bake log)
//   envmaps   world.env<k>.exr (the tunnels' reflection maps and the sky's, GGX mip chains)
//   verify    verify.png (error distribution), verify.json (every sample)
//   previews  preview-<place>.png (one per place)
//   render    race/: the four-player race drawn by the real-time renderer (demo_render.h)
//   report    map.png and map-<place>.png (top-down: volumes and probe validity),
//             index.html (the report), demo.json (the figures, for scripts and benchmarks)
//
// Cost: linear in the track length (probes) at fixed quality. docs/benchmarks.md ("Demo") has
// the measured times; the defaults are chosen to finish a 3 km track within 3 minutes on a
// 2-core machine.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "probekit/bake/bake.h"
#include "probekit/bake/env_map.h"
#include "probekit/bake/preview.h"
#include "probekit/bake/verify.h"
#include "demo_render.h"
#include "probekit/scene/track.h"
#include "probekit/scene/volume_placement.h"

namespace probekit::cli {

struct DemoSettings {
  std::filesystem::path out_dir = "demo";
  float length_m = 3000.0f;  // track length (scene::kMinTrackLength..kMaxTrackLength)
  std::uint64_t seed = 1;    // the track's and the bake's
  unsigned threads = 0;      // 0: all cores
  // Bake quality (bake.h; the baker's defaults unless changed).
  int face_size = bake::CaptureSettings{}.face_size;
  int samples_per_texel = bake::CaptureSettings{}.samples_per_texel;
  std::uint32_t bounces = bake::PathSettings{}.max_bounces;
  // Environment maps: face size of level 0 (a power of two) and paths per texel.
  int envmap_size = 64;
  int envmap_samples = 16;
  // Verification: random points in the volumes, normals per point, reference paths per normal.
  int verify_points = 48;
  int verify_normals = 6;
  int verify_samples = 1024;
  // Previews: picture width (16:9 main view), places along the track (1..4).
  int preview_width = 640;
  int preview_places = 4;
  int map_size = 1400;  // the overview map's longer side, pixels
  // The race on the real-time renderer (demo_render.h); render_frames 0 skips it.
  DemoRenderSettings render;
  bool render_race = true;
};

// Throws UsageError (command_registry.h) naming the setting when one is out of range.
void validate_demo_settings(const DemoSettings& settings);

struct DemoPhase {
  std::string name;
  double seconds = 0.0;      // wall clock
  double cpu_seconds = 0.0;  // user + system time of the process (core-seconds: load-independent)
};

// A place along the track where a preview was rendered.
struct DemoPlace {
  std::string name;     // "start-finish", "tunnel", "overpass", "open-road"
  std::string title;    // for people
  float s = 0.0f;       // the camera's arc length
  std::string picture;  // file name in out_dir
  std::vector<bake::PreviewSphere> spheres;
  float exposure = 1.0f;
};

// Probe validity of one kind of volume (road, tunnel, ...), with the road chain's invalid
// probes also counted by layer (j = 0 is the layer under the road surface).
struct DemoValidity {
  std::string kind;
  std::uint64_t volumes = 0;
  std::uint64_t probes = 0;
  std::uint64_t invalid_found = 0;
  std::uint64_t relocated = 0;
  std::uint64_t filled = 0;
  std::uint64_t invalid_in_world = 0;           // still flagged invalid in the world (filled ones)
  std::vector<std::uint64_t> invalid_by_layer;  // road and tunnel chains only
  std::vector<std::uint64_t> probes_by_layer;
};

struct DemoEncodingSize {
  std::string encoding;
  std::uint64_t file_bytes = 0;
  std::uint32_t bytes_per_probe = 0;
};

struct DemoMap {
  std::string name;     // "overview", or the place it zooms on
  std::string picture;  // file name in out_dir
  bool probes_drawn = false;
  float metres_per_pixel = 0.0f;
};

struct DemoResult {
  DemoSettings settings;
  scene::TrackStats track;
  float track_length_3d = 0.0f;
  std::size_t triangles = 0;
  std::size_t volume_count = 0;
  std::vector<std::pair<std::string, std::size_t>> volumes_by_kind;
  bake::BakeReport bake;
  bake::EnvMapBakeReport envmaps;
  bake::VerifyReport verify;
  std::vector<DemoPlace> places;
  std::vector<DemoValidity> validity;
  std::vector<DemoEncodingSize> encodings;
  std::vector<DemoMap> maps;
  DemoRender race;
  std::vector<DemoPhase> phases;  // in order; "total" last
  std::string machine;            // CPU model and core count
  std::string date;               // UTC, ISO 8601
};

// Runs every phase. progress receives one line per phase as it starts and ends (for stderr).
// Throws ToolError on failures (a file that cannot be written, a failed bake) and UsageError on
// bad settings; files written before a failure stay complete.
DemoResult run_demo(const DemoSettings& settings, const std::function<void(const std::string&)>& progress);

}  // namespace probekit::cli
