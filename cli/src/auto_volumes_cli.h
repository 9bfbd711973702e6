// Automatic volume placement as the CLI runs it (probekit/scene/auto_volumes.h): shared by
// `probekit volumes auto` and `probekit bake --volumes auto`.
#pragma once

#include <string>
#include <vector>

#include "probekit/scene/auto_volumes.h"

namespace probekit::cli {

// Places the volumes, printing the summary (volumes by kind, probes, bytes, coverage) to
// standard output. A placement error is a ToolError naming the scene; invalid settings a
// UsageError.
scene::AutoVolumePlacement run_auto_placement(const scene::Scene& scene, const scene::AutoVolumeSettings& settings);

}  // namespace probekit::cli
