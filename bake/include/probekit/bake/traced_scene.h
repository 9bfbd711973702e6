// A scene ready for light transport: the Embree tracer, the light set (the scene's baked lights
// plus the sky's sun) and the path tracer over them, built the way bake() builds them, so that
// the tools that work after a bake (environment maps, verify, preview) see the light the bake saw.
//
// The PathTracer holds references to the Tracer, the LightSet and the Sky; a TracedScene owns all
// of them in one place that never moves (create() returns it on the heap). The Scene is not owned
// and must outlive the TracedScene unchanged. Immutable once built; safe from any thread.
#pragma once

#include <memory>

#include "probekit/bake/lights.h"
#include "probekit/bake/path_tracer.h"
#include "probekit/bake/sky.h"
#include "probekit/bake/tracer.h"
#include "probekit/runtime/core/error.h"
#include "probekit/scene/scene.h"

namespace probekit::bake {

class TracedScene {
 public:
  // Builds the tracer (Errors from Tracer::create: Embree failures, the memory limit) and the
  // lights. settings are the path tracer's (bounces, roulette, emitter sampling).
  static Result<std::unique_ptr<TracedScene>> create(const scene::Scene& scene, Sky sky, const PathSettings& settings,
                                                     const TracerOptions& options = {});

  TracedScene(const TracedScene&) = delete;
  TracedScene& operator=(const TracedScene&) = delete;

  const scene::Scene& scene() const { return tracer_->scene(); }
  const Tracer& tracer() const { return *tracer_; }
  const LightSet& lights() const { return *lights_; }
  const Sky& sky() const { return sky_; }
  const PathTracer& paths() const { return *paths_; }

 private:
  TracedScene() = default;
  std::unique_ptr<Tracer> tracer_;
  Sky sky_;
  std::unique_ptr<LightSet> lights_;
  std::unique_ptr<PathTracer> paths_;
};

}  // namespace probekit::bake
