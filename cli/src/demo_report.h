// The demo's report (demo_pipeline.h): a self-contained HTML page (inline CSS, pictures linked
// from the same folder) that a person opens after `probekit demo`, and the same figures as JSON
// for scripts, tests and docs/benchmarks.md.
#pragma once

#include <string>

#include "demo_pipeline.h"

namespace probekit::cli {

// index.html: what was built and how long each phase took, bake rates, invalid probes found
// and repaired (by volume kind, and by layer for the road chain), verification errors, bytes per
// encoding, environment maps, previews with per-car errors, and the maps.
std::string demo_report_html(const DemoResult& result);

// demo.json: {"format": "probekit.demo", "version": 1, "settings", "machine", "date", "phases" (wall
// seconds), "cpu_seconds" (core-seconds),
// "track", "bake", "validity", "encodings", "envmaps", "verify", "previews", "maps"}.
std::string demo_report_json(const DemoResult& result);

}  // namespace probekit::cli
