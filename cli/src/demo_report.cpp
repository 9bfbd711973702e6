// The demo's HTML and JSON report (demo_report.h).
#include "demo_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "probekit/io/svg_chart.h"

namespace probekit::cli {
namespace {

using Json = nlohmann::ordered_json;

// HTML text and attribute values escape like XML's.
std::string escape(const std::string& text) { return io::xml_escape(text); }

std::string fmt(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

std::string percent(double fraction) { return fmt("%.1f %%", 100.0 * fraction); }

std::string count(std::uint64_t n) {
  std::string digits = std::to_string(n), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += "&#8239;";  // narrow no-break space
    out += digits[i];
  }
  return out;
}

std::string bytes(std::uint64_t n) {
  if (n >= (std::uint64_t{1} << 20)) return fmt("%.2f MiB", static_cast<double>(n) / (1024.0 * 1024.0));
  return fmt("%.1f KiB", static_cast<double>(n) / 1024.0);
}

double phase_seconds(const DemoResult& r, const std::string& name) {
  for (const DemoPhase& p : r.phases) {
    if (p.name == name) return p.seconds;
  }
  return 0.0;
}

struct Html {
  std::ostringstream out;
  void row(std::initializer_list<std::string> cells, bool header = false) {
    out << "<tr>";
    for (const std::string& c : cells) out << (header ? "<th>" : "<td>") << c << (header ? "</th>" : "</td>");
    out << "</tr>\n";
  }
};

const char* kStyle =
    R"(body{font:15px/1.45 system-ui,sans-serif;margin:2em auto;max-width:1100px;color:#222;padding:0 1em}
h1{font-size:1.6em;margin-bottom:.2em}h2{margin-top:1.8em;border-bottom:1px solid #ddd;padding-bottom:.2em}
table{border-collapse:collapse;margin:.6em 0}td,th{padding:.25em .7em;border-bottom:1px solid #eee;text-align:right}
th{background:#f4f4f4}td:first-child,th:first-child{text-align:left}.muted{color:#666}
.cards{display:flex;flex-wrap:wrap;gap:.8em;margin:1em 0}.card{background:#f6f8fa;border-radius:6px;padding:.6em 1em;min-width:9em}
.card b{display:block;font-size:1.35em}.bar{background:#4a90d9;height:.8em;display:inline-block;vertical-align:middle}
img{max-width:100%;border:1px solid #ddd}figure{margin:1em 0}figcaption{color:#555;font-size:.92em}
.maps{display:flex;flex-wrap:wrap;gap:.6em}.maps figure{width:260px;margin:0})";

// The title, the run's line and the headline figures.
void html_head_and_cards(Html& h, const DemoResult& r) {
  auto& o = h.out;
  const DemoSettings& s = r.settings;
  const bake::BakeReport& b = r.bake;
  const double km = static_cast<double>(r.settings.length_m) / 1000.0;
  std::uint64_t found = 0, relocated = 0;
  for (const DemoValidity& v : r.validity) {
    found += v.invalid_found;
    relocated += v.relocated;
  }
  o << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>probekit demo: " << fmt("%.1f", km)
    << " km track</title>\n<style>" << kStyle << "</style></head><body>\n";
  o << "<h1>probekit demo: a " << fmt("%.1f", km) << " km race track, baked and verified</h1>\n";
  o << "<p class=\"muted\">" << escape(r.date) << " &middot; " << escape(r.machine) << " &middot; seed " << s.seed
    << " &middot; " << b.threads << " bake threads</p>\n";

  o << "<div class=\"cards\">";
  auto card = [&](const std::string& value, const std::string& what) {
    o << "<div class=\"card\"><b>" << value << "</b>" << what << "</div>";
  };
  card(fmt("%.1f s", phase_seconds(r, "total")), "demo, all phases");
  card(fmt("%.1f s", phase_seconds(r, "bake")), "bake");
  card(count(b.probes), "probes");
  card(fmt("%.0f", b.probes_per_second()), "probes per second");
  card(fmt("%.2f M", b.rays_per_second() * 1e-6), "rays per second");
  card(count(found) + " / " + count(relocated), "invalid probes found / relocated");
  card(percent(r.verify.world.median), "median irradiance error");
  card(percent(r.verify.world.p95), "95th percentile error");
  o << "</div>\n";
}

void html_phases(Html& h, const DemoResult& r) {
  auto& o = h.out;
  o << "<h2>Where the time went</h2>\n<table>\n";
  h.row({"phase", "seconds", "core-seconds", ""}, true);
  const double total = std::max(phase_seconds(r, "total"), 1e-9);
  for (const DemoPhase& p : r.phases) {
    const double w = p.name == "total" ? 0.0 : 300.0 * p.seconds / total;
    h.row({p.name, fmt("%.2f", p.seconds), fmt("%.1f", p.cpu_seconds),
           "<span class=\"bar\" style=\"width:" + fmt("%.0f", w) + "px\"></span>"});
  }
  o << "</table>\n<p class=\"muted\">Core-seconds: the CPU time of all threads, which does not depend on what else the "
       "machine was doing; wall-clock seconds do.</p>\n";
}

void html_track(Html& h, const DemoResult& r) {
  auto& o = h.out;
  const DemoSettings& s = r.settings;
  o << "<h2>The track</h2>\n<p>A closed circuit of " << fmt("%.0f", s.length_m) << " m in plan ("
    << fmt("%.0f", r.track_length_3d) << " m along its grades), " << count(r.triangles)
    << " triangles: road, barriers, "
    << "terrain, " << r.track.trees << " trees with alpha-tested foliage, " << r.track.buildings
    << " buildings, a grandstand, "
    << "a start/finish gantry with " << r.track.gantry_lights << " emissive lights, a tunnel with "
    << r.track.tunnel_lamps
    << " lamps, an overpass, a paddock with a garage. Written as <a href=\"track.glb\">track.glb</a> with the probe "
    << "volumes in node extras (open it in Blender, move a box, bake again).</p>\n<table>\n";
  h.row({"volumes", "count"}, true);
  for (const auto& [kind, n] : r.volumes_by_kind) h.row({escape(kind), std::to_string(n)});
  h.row({"<b>all</b>", "<b>" + std::to_string(r.volume_count) + "</b>"});
  o << "</table>\n";
}

void html_bake(Html& h, const DemoResult& r) {
  auto& o = h.out;
  const DemoSettings& s = r.settings;
  const bake::BakeReport& b = r.bake;
  const double km = static_cast<double>(r.settings.length_m) / 1000.0;
  o << "<h2>Bake</h2>\n<p>Each probe: a " << s.face_size << "&times;" << s.face_size << " cubemap per face, "
    << s.samples_per_texel << " paths a texel, up to " << s.bounces
    << " bounces with next-event estimation, stored as 16F and projected to L2 SH (world file: "
       "float32).</p>\n<table>\n";
  h.row({"", "value"}, true);
  h.row({"probes", count(b.probes)});
  h.row({"captures (first ones, recaptures)", count(b.captures)});
  h.row({"rays traced (closest hit + shadow)", count(b.rays.intersect) + " + " + count(b.rays.occlusion)});
  h.row({"rays per second", fmt("%.2f M", b.rays_per_second() * 1e-6)});
  h.row({"probes per second (first captures)", fmt("%.1f", b.probes_per_second())});
  h.row({"setup / capture / repair", fmt("%.2f s", b.setup_seconds) + " / " + fmt("%.2f s", b.capture_seconds) + " / " +
                                         fmt("%.2f s", b.repair_seconds)});
  double bake_cpu = 0.0;
  for (const DemoPhase& p : r.phases) bake_cpu += p.name == "bake" ? p.cpu_seconds : 0.0;
  h.row({"core-seconds per km (CPU time of the bake)", fmt("%.1f", bake_cpu / std::max(km, 1e-9))});
  h.row({"memory estimate / Embree measured", bytes(b.memory.total()) + " / " + bytes(b.embree_bytes)});
  o << "</table>\n";
}

void html_invalid_probes(Html& h, const DemoResult& r) {
  auto& o = h.out;
  o << "<h3>Invalid probes</h3>\n<p>A probe is invalid when more than a quarter of its capture rays hit back faces "
       "(inside geometry) or it sees no front face within reach. The baker moves it up to 45 % of a cell to a valid "
       "spot "
       "and recaptures; failing that, it is filled from its valid neighbours and keeps its invalid flag, so the lookup "
       "gives it no weight.</p>\n<table>\n";
  h.row({"volumes", "probes", "invalid found", "relocated", "filled", "invalid in world"}, true);
  for (const DemoValidity& v : r.validity) {
    h.row({escape(v.kind) + " (" + std::to_string(v.volumes) + ")", count(v.probes), count(v.invalid_found),
           count(v.relocated), count(v.filled), count(v.invalid_in_world)});
  }
  o << "</table>\n";
  for (const DemoValidity& v : r.validity) {
    if (v.invalid_by_layer.empty()) continue;
    o << "<p>" << escape(v.kind) << " volumes by probe layer (0 = the layer under the road surface): ";
    for (std::size_t j = 0; j < v.invalid_by_layer.size(); ++j) {
      o << (j ? ", " : "") << "layer " << j << ": " << count(v.invalid_by_layer[j]) << " of "
        << count(v.probes_by_layer[j]) << " invalid";
    }
    o << ".</p>\n";
  }
}

void html_encodings(Html& h, const DemoResult& r) {
  auto& o = h.out;
  const double km = static_cast<double>(r.settings.length_m) / 1000.0;
  o << "<h3>Bytes per encoding</h3>\n<table>\n";
  h.row({"encoding", "bytes a probe", "world file", "per km"}, true);
  for (const DemoEncodingSize& e : r.encodings) {
    h.row({escape(e.encoding), std::to_string(e.bytes_per_probe), bytes(e.file_bytes),
           bytes(static_cast<std::uint64_t>(static_cast<double>(e.file_bytes) / std::max(km, 1e-9)))});
  }
  o << "</table>\n";
}

void html_environment_maps(Html& h, const DemoResult& r) {
  auto& o = h.out;
  o << "<h3>Environment maps</h3>\n<table>\n";
  h.row({"file", "for", "captured at", "seconds"}, true);
  for (const bake::EnvMapRecord& m : r.envmaps.maps) {
    const std::string owner = m.volume < 0 ? std::string("global (the sky)") : "volume " + std::to_string(m.volume);
    const Vec3& p = m.capture_position;
    h.row({"<a href=\"" + escape(m.reference) + "\">" + escape(m.reference) + "</a>", owner,
           fmt("%.1f", p.x) + ", " + fmt("%.1f", p.y) + ", " + fmt("%.1f", p.z), fmt("%.2f", m.seconds)});
  }
  o << "</table>\n";
}

void html_verification(Html& h, const DemoResult& r) {
  auto& o = h.out;
  const bake::VerifyReport& v = r.verify;
  o << "<h2>Verification</h2>\n<p>" << v.points_used << " random points in the volumes where a player can be ("
    << count(v.candidates_rejected) << " candidates inside geometry or outside the world rejected), "
    << v.settings.normals << " normals each; reference irradiance path traced with " << v.settings.reference_samples
    << " paths per normal. <b>World</b>: what a dynamic object at the point receives from the world lookup. "
       "<b>L2 floor</b>: the exact L2 projection at the point, what no probe world can beat. <b>Interpolation</b>: "
       "world against floor, what the probe spacing, fading and invalid probes add.</p>\n<table>\n";
  h.row({"relative error", "median", "95th percentile", "max", "mean"}, true);
  auto stats_row = [&](const char* name, const bake::ErrorStats& e) {
    h.row({name, percent(e.median), percent(e.p95), percent(e.max), percent(e.mean)});
  };
  stats_row("world vs reference", v.world);
  stats_row("L2 floor vs reference", v.floor);
  stats_row("interpolation (world vs floor)", v.interpolation);
  o << "</table>\n<p class=\"muted\">Mean signed world error " << fmt("%+.1f %%", 100.0 * v.world_bias)
    << "; the reference's own noise (median standard error) " << percent(v.median_reference_noise) << ".</p>\n";
  o << "<p>Leaks: " << percent(v.leak_share) << " of the samples have a world error above "
    << fmt("%g", static_cast<double>(v.settings.leak_ratio))
    << "x their floor error (interpolation, fading or light through walls, not L2, made the error).</p>\n<table>\n";
  h.row({"volume kind", "volumes", "points", "world median", "world p95", "floor median", "floor p95", "leaks"}, true);
  for (const bake::VerifyGroup& g : v.kinds) {
    h.row({escape(g.kind), std::to_string(g.volumes.size()), std::to_string(g.points), percent(g.world.median),
           percent(g.world.p95), percent(g.floor.median), percent(g.floor.p95), percent(g.leak_share)});
  }
  o << "</table>\n";
  o << "<figure><img src=\"verify.png\" alt=\"error distribution\"><figcaption>Share of samples whose error is at most "
       "x: the world, the L2 floor and the interpolation error.</figcaption></figure>\n";
}

void html_previews(Html& h, const DemoResult& r) {
  auto& o = h.out;
  o << "<h2>Probe-lit cars beside the truth</h2>\n<p>Car-sized spheres (radius 0.9 m) on the road, lit the way a game "
       "lights a dynamic object: one world lookup at the centre. Under the view each sphere three times: "
       "<b>probes</b> (as in the view), <b>exact L2</b> (the light at the centre, projected), <b>path traced</b> (the "
       "truth). The scene itself is shaded with the probe lookup too, which shows leaks on every surface.</p>\n";
  for (const DemoPlace& p : r.places) {
    o << "<figure><img src=\"" << escape(p.picture) << "\" alt=\"" << escape(p.title) << "\"><figcaption><b>"
      << escape(p.title) << "</b> (arc length " << fmt("%.0f", p.s) << " m). Mean luminance error of each car against "
      << "path tracing: ";
    for (std::size_t i = 0; i < p.spheres.size(); ++i) {
      o << (i ? "; " : "") << "car " << (i + 1) << ": probes " << percent(p.spheres[i].probe_error) << ", exact L2 "
        << percent(p.spheres[i].exact_l2_error);
    }
    o << ".</figcaption></figure>\n";
  }
}

std::string ms(double value) { return value < 0.0 ? "-" : fmt("%.1f", value); }

void html_race(Html& h, const DemoResult& r) {
  auto& o = h.out;
  const DemoRender& race = r.race;
  o << "<h2>The race on the real-time renderer</h2>\n";
  if (!race.done) {
    if (!race.skipped_because.empty()) {
      o << "<p>Not rendered: " << escape(race.skipped_because) << "</p>\n";
    } else {
      o << "<p>Not rendered (--race-frames 0).</p>\n";
    }
    return;
  }
  o << "<p>Four players in split screen, " << race.width << "x" << race.height << " in all, " << race.frames
    << " frames at 30 fps, drawn headless by the OpenGL 4.5 renderer on <b>" << escape(race.renderer)
    << "</b>. The track is lit per pixel from the probe atlas, the cars by one CPU lookup at their centre smoothed "
       "over time; each player has its own exposure from its previous frame's average (docs/rendering.md).</p>\n";
  if (!race.video.empty()) {
    o << "<figure><video src=\"" << escape(race.video) << "\" poster=\"" << escape(race.first_frame)
      << "\" controls autoplay loop muted playsinline width=\"1040\"></video><figcaption>" << escape(race.video)
      << "</figcaption></figure>\n";
  } else {
    o << "<figure><img src=\"" << escape(race.first_frame) << "\" alt=\"the first frame\"><figcaption>The first "
      << "frame; no video: " << escape(race.no_video_because) << " (the frames are in race/).</figcaption></figure>\n";
  }
  o << "<h3>Frame time per pass</h3>\n<table>\n";
  h.row({"pass", "CPU mean ms", "CPU p95 ms", "GPU mean ms", "GPU p95 ms"}, true);
  for (const DemoPassTime& p : race.passes) {
    h.row({escape(p.name), ms(p.cpu_mean_ms), ms(p.cpu_p95_ms), ms(p.gpu_mean_ms), ms(p.gpu_p95_ms)});
  }
  o << "</table>\n<p class=\"muted\">CPU: the time each pass took on the calling thread (on llvmpipe that includes "
       "vertex processing and, in the pass after the scene, waiting for the rasteriser); GPU: between timestamps. "
       "The talk's budget is 33 ms a frame.</p>\n<table>\n";
  h.row({"view", "after culling (last frame)"}, true);
  for (std::size_t v = 0; v < race.views.size(); ++v) h.row({"player " + std::to_string(v + 1), race.views[v]});
  o << "</table>\n<h3>The cars' lighting modes on the same frame</h3>\n<div class=\"maps\">";
  for (const DemoModeCost& m : race.modes) {
    o << "<figure><img src=\"" << escape(m.still) << "\" alt=\"" << escape(m.mode) << "\"><figcaption><b>"
      << escape(m.mode) << "</b>: " << ms(m.frame_ms) << " ms a frame (GPU " << ms(m.gpu_ms)
      << " ms)</figcaption></figure>";
  }
  o << "</div>\n<p class=\"muted\">object: the CPU lookup at each car's centre; vertex: at every car vertex; pixel: "
       "the probe atlas per pixel on the GPU; vertex (track too): the track also lit per vertex, looked up once at "
       "load instead of per pixel.</p>\n";
}

void html_maps(Html& h, const DemoResult& r) {
  auto& o = h.out;
  o << "<h2>Volumes and probe validity from above</h2>\n<p>Each volume in its own colour, full in its inner box and "
       "fading to its outer box; outlines of both; the road edges in grey (orange in tunnels, the overpass road in "
       "white). Where probes are far enough apart to draw: green valid, red where a column holds an invalid probe "
       "(mostly the layer under the asphalt).</p>\n";
  for (const DemoMap& m : r.maps) {
    if (m.name == "overview") {
      o << "<figure><img src=\"" << escape(m.picture) << "\" alt=\"overview map\"><figcaption>The whole track, "
        << fmt("%.2f", m.metres_per_pixel) << " m a pixel.</figcaption></figure>\n";
    }
  }
  o << "<div class=\"maps\">";
  for (const DemoMap& m : r.maps) {
    if (m.name == "overview") continue;
    o << "<figure><img src=\"" << escape(m.picture) << "\" alt=\"" << escape(m.name) << "\"><figcaption>"
      << escape(m.name) << ", 80 m across</figcaption></figure>";
  }
  o << "</div>\n";
}

void html_files(Html& h, const DemoResult& /*r*/) {
  auto& o = h.out;
  o << "<h2>Files</h2>\n<p><a href=\"world.probes\">world.probes</a> (docs/probes-file-format.md), "
       "<a href=\"world.bake.json\">world.bake.json</a> (bake log), <a href=\"verify.json\">verify.json</a>, "
       "<a href=\"demo.json\">demo.json</a> (these figures), <a href=\"track.glb\">track.glb</a>. "
       "Inspect the world with <code>probekit inspect world.probes</code>, sample it with <code>probekit sample "
       "world.probes X Y Z</code>.</p>\n</body></html>\n";
}

}  // namespace

std::string demo_report_html(const DemoResult& r) {
  Html h;
  for (const auto section :
       {html_head_and_cards, html_phases, html_track, html_bake, html_invalid_probes, html_encodings,
        html_environment_maps, html_verification, html_previews, html_race, html_maps, html_files}) {
    section(h, r);
  }
  return h.out.str();
}

namespace {

Json settings_json(const DemoSettings& s) {
  return {{"length_m", s.length_m},
          {"seed", s.seed},
          {"threads", s.threads},
          {"face_size", s.face_size},
          {"samples_per_texel", s.samples_per_texel},
          {"bounces", s.bounces},
          {"envmap_size", s.envmap_size},
          {"envmap_samples", s.envmap_samples},
          {"verify_points", s.verify_points},
          {"verify_normals", s.verify_normals},
          {"verify_samples", s.verify_samples},
          {"preview_width", s.preview_width},
          {"preview_places", s.preview_places}};
}

// "phases" (wall-clock seconds) and "cpu_seconds", by phase name.
void add_phases(Json& j, const DemoResult& r) {
  Json phases = Json::object(), cpu = Json::object();
  for (const DemoPhase& p : r.phases) {
    phases[p.name] = p.seconds;
    cpu[p.name] = p.cpu_seconds;
  }
  j["phases"] = phases;
  j["cpu_seconds"] = cpu;
}

Json track_json(const DemoResult& r) {
  Json kinds = Json::object();
  for (const auto& [kind, n] : r.volumes_by_kind) kinds[kind] = n;
  return {{"length_3d_m", r.track_length_3d}, {"triangles", r.triangles}, {"volumes", r.volume_count},
          {"volumes_by_kind", kinds},         {"trees", r.track.trees},   {"buildings", r.track.buildings}};
}

Json bake_json(const bake::BakeReport& b) {
  return {{"probes", b.probes},
          {"captures", b.captures},
          {"rays", b.rays.total()},
          {"rays_per_second", b.rays_per_second()},
          {"probes_per_second", b.probes_per_second()},
          {"threads", b.threads},
          {"setup_seconds", b.setup_seconds},
          {"capture_seconds", b.capture_seconds},
          {"repair_seconds", b.repair_seconds},
          {"total_seconds", b.total_seconds},
          {"memory_estimate_bytes", b.memory.total()},
          {"embree_bytes", b.embree_bytes}};
}

Json validity_json(const DemoResult& r) {
  Json validity = Json::array();
  for (const DemoValidity& v : r.validity) {
    validity.push_back({{"kind", v.kind},
                        {"volumes", v.volumes},
                        {"probes", v.probes},
                        {"invalid_found", v.invalid_found},
                        {"relocated", v.relocated},
                        {"filled", v.filled},
                        {"invalid_in_world", v.invalid_in_world},
                        {"invalid_by_layer", v.invalid_by_layer},
                        {"probes_by_layer", v.probes_by_layer}});
  }
  return validity;
}

Json encodings_json(const DemoResult& r) {
  Json encodings = Json::array();
  for (const DemoEncodingSize& e : r.encodings) {
    encodings.push_back(
        {{"encoding", e.encoding}, {"bytes_per_probe", e.bytes_per_probe}, {"file_bytes", e.file_bytes}});
  }
  return encodings;
}

Json envmaps_json(const DemoResult& r) {
  Json maps = Json::array();
  for (const bake::EnvMapRecord& m : r.envmaps.maps) {
    maps.push_back({{"file", m.reference}, {"volume", m.volume}, {"bytes", m.write.bytes}, {"seconds", m.seconds}});
  }
  return maps;
}

Json stats_json(const bake::ErrorStats& e) {
  return Json{{"median", e.median}, {"p95", e.p95}, {"max", e.max}, {"mean", e.mean}};
}

Json kinds_json(const bake::VerifyReport& v) {
  Json kinds = Json::array();
  for (const bake::VerifyGroup& g : v.kinds) {
    kinds.push_back({{"kind", g.kind},
                     {"points", g.points},
                     {"world", stats_json(g.world)},
                     {"floor", stats_json(g.floor)},
                     {"leak_share", g.leak_share}});
  }
  return kinds;
}

Json verify_json(const bake::VerifyReport& v) {
  return {{"points", v.points_used},
          {"normals", v.settings.normals},
          {"world", stats_json(v.world)},
          {"floor", stats_json(v.floor)},
          {"interpolation", stats_json(v.interpolation)},
          {"world_bias", v.world_bias},
          {"leak_share", v.leak_share},
          {"kinds", kinds_json(v)},
          {"seconds", v.seconds}};
}

Json previews_json(const DemoResult& r) {
  Json previews = Json::array();
  for (const DemoPlace& p : r.places) {
    Json cars = Json::array();
    for (const bake::PreviewSphere& sp : p.spheres) {
      cars.push_back(
          {{"probe_error", sp.probe_error}, {"exact_l2_error", sp.exact_l2_error}, {"on_screen", sp.on_screen}});
    }
    previews.push_back({{"place", p.name}, {"s", p.s}, {"picture", p.picture}, {"cars", cars}});
  }
  return previews;
}

Json maps_json(const DemoResult& r) {
  Json pics = Json::array();
  for (const DemoMap& m : r.maps)
    pics.push_back({{"name", m.name}, {"picture", m.picture}, {"probes_drawn", m.probes_drawn}});
  return pics;
}

Json race_json(const DemoRender& race) {
  if (!race.done) return {{"rendered", false}, {"skipped_because", race.skipped_because}};
  Json passes = Json::array(), modes = Json::array();
  for (const DemoPassTime& p : race.passes) {
    passes.push_back({{"name", p.name},
                      {"cpu_mean_ms", p.cpu_mean_ms},
                      {"cpu_p95_ms", p.cpu_p95_ms},
                      {"gpu_mean_ms", p.gpu_mean_ms},
                      {"gpu_p95_ms", p.gpu_p95_ms}});
  }
  for (const DemoModeCost& m : race.modes) {
    modes.push_back({{"mode", m.mode}, {"still", m.still}, {"frame_ms", m.frame_ms}, {"gpu_ms", m.gpu_ms}});
  }
  return {{"rendered", true},      {"renderer", race.renderer}, {"size", {race.width, race.height}},
          {"frames", race.frames}, {"video", race.video},       {"no_video_because", race.no_video_because},
          {"passes", passes},      {"views", race.views},       {"lighting_modes", modes}};
}

}  // namespace

std::string demo_report_json(const DemoResult& r) {
  Json j;
  j["format"] = "probekit.demo";
  j["version"] = 1;
  j["date"] = r.date;
  j["machine"] = r.machine;
  j["settings"] = settings_json(r.settings);
  add_phases(j, r);
  j["track"] = track_json(r);
  j["bake"] = bake_json(r.bake);
  j["validity"] = validity_json(r);
  j["encodings"] = encodings_json(r);
  j["envmaps"] = envmaps_json(r);
  j["verify"] = verify_json(r.verify);
  j["previews"] = previews_json(r);
  j["maps"] = maps_json(r);
  j["race"] = race_json(r.race);
  return j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace probekit::cli
