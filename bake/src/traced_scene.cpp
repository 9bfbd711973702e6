// The tracer, lights and path tracer of a scene, owned together (traced_scene.h).
#include "probekit/bake/traced_scene.h"

#include <vector>

namespace probekit::bake {

Result<std::unique_ptr<TracedScene>> TracedScene::create(const scene::Scene& scene, Sky sky,
                                                         const PathSettings& settings, const TracerOptions& options) {
  auto tracer = Tracer::create(scene, options);
  if (!tracer.ok()) return tracer.error();
  std::unique_ptr<TracedScene> out(new TracedScene());
  out->tracer_ = std::move(tracer.value());
  out->sky_ = std::move(sky);
  // As bake() does: the analytic sky's sun is one more punctual light.
  std::vector<PunctualLight> extra;
  if (const auto sun = out->sky_.sun()) extra.push_back(*sun);
  out->lights_ = std::make_unique<LightSet>(*out->tracer_, extra);
  out->paths_ = std::make_unique<PathTracer>(*out->tracer_, *out->lights_, out->sky_, settings);
  return out;
}

}  // namespace probekit::bake
