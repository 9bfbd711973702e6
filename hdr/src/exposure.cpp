// Pre-exposure state and application. Sources: Sébastien Lagarde and Charles de Rousiers,
// "Moving Frostbite to Physically Based Rendering" (SIGGRAPH 2014 course notes), section on
// pre-exposed lighting; Unreal Engine's pre-exposure.
#include "probekit/hdr/exposure.h"

#include <cmath>

#include "probekit/runtime/core/assert.h"

namespace probekit {

float pre_exposure_for(float previous_average, const PreExposureSettings& s) {
  if (!(std::isfinite(previous_average) && previous_average > 0.0f)) return s.first_frame_exposure;
  const float e = s.expected_exposure / previous_average;
  if (!(e >= s.min_exposure)) return s.min_exposure;  // also catches NaN
  return e < s.max_exposure ? e : s.max_exposure;
}

void PreExposure::end_frame(float measured_target_average) {
  set_previous_average(measured_target_average / exposure_);
}

void PreExposure::set_previous_average(float scene_average) {
  if (!(std::isfinite(scene_average) && scene_average > 0.0f)) return;  // keep the old state
  previous_average_ = scene_average;
  has_history_ = true;
  exposure_ = pre_exposure_for(scene_average, settings_);
}

void PreExposure::reset() {
  previous_average_ = 0.0f;
  has_history_ = false;
  exposure_ = settings_.first_frame_exposure;
}

void apply_pre_exposure(std::span<const float> scene, float exposure, std::span<float> out) {
  PROBEKIT_ASSERT(scene.size() == out.size(), "scene and out must have the same size");
  for (std::size_t i = 0; i < scene.size(); ++i) {
    const float v = scene[i] * exposure;
    out[i] = std::isnan(v) ? 0.0f : v;
  }
}

}  // namespace probekit
