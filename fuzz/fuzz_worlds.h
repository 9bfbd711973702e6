// Small probe worlds for the seeds and fixed inputs of the fuzz targets, as world JSON text.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

#include "probekit/io/world_json.h"
#include "probekit/runtime/world/probe_world.h"

namespace probekit::fuzz {

// `volumes` boxes in a row, each 2 x 1 x 1 probes; the second has overrides and validity flags.
inline std::string small_world_json(int volumes) {
  const std::string probe = "[[1,0.5,0.25],[0,0,0],[0.125,0,0],[0,0,0],[0,0,0],[0,0,0],[0,0,-0.5],[0,0,0],[0,0,0]]";
  std::string text = R"({"format":"probekit.world","version":1,)"
                     R"("settings":{"time_averaging_half_life":0.1,"validity_fade":0.1,"global_environment_map":-1},)"
                     R"("global_probe":)" +
                     probe + R"(,"environment_maps":[],"volumes":[)";
  for (int v = 0; v < volumes; ++v) {
    if (v > 0) text += ",";
    text += R"({"name":"v)" + std::to_string(v) + R"(","centre":[)" + std::to_string(4 * v) +
            R"(,0,0],"half_extents":[1,1,1],"density":[2,1,1],"fade_distance":[0.5,0.5,0.5],"priority":)" +
            std::to_string(v) + R"(,"probes":[)" + probe + "," + probe + "]";
    if (v == 1) {
      text += R"(,"validity":[1,0],"overrides":{"ambient":[{"radiance":[0.1,0.2,0.3]}],)"
              R"("spheres":[{"centre":[4,0,0],"radius":0.25,"radiance":[5,5,5]}]})";
    }
    text += "}";
  }
  return text + "]}";
}

// The world of small_world_json (the text is the library's own; failing to read it is a bug).
inline ProbeWorld small_world(int volumes) {
  auto world = io::parse_world_json(small_world_json(volumes), "small_world");
  if (!world.ok()) {
    std::fprintf(stderr, "small_world: %s\n", world.error().to_string().c_str());
    std::abort();
  }
  return *std::move(world);
}

}  // namespace probekit::fuzz
