// Average scene luminance for auto-exposure, and eye adaptation.
//
// Luminance is Y = 0.2126 R + 0.7152 G + 0.0722 B of linear Rec.709 colour (docs/conventions.md).
// Pixels whose luminance is not finite (a NaN or Inf channel) are skipped and counted, so one
// bad pixel cannot blind the exposure; negative luminance counts as 0.
//
// Two averages, both in the log domain like the eye (and every engine's auto-exposure):
//  - log_average_luminance: the geometric mean exp(mean(ln(delta + Y))) of Reinhard et al.
//    2002 ("Photographic tone reproduction"), delta keeping black pixels from sending it to 0.
//  - histogram_average_luminance: a histogram of log2 Y, then the mean log2 Y of the pixels
//    between two percentiles (Unreal's "low / high percent", Bevy's auto-exposure filter), so
//    the darkest and brightest parts (sky, sun, shadowed ground) do not drive the exposure.
// Eye adaptation moves the adapted luminance towards the measured one exponentially in time,
// in log2 space (stops), with separate speeds for brightening and darkening; it is frame-rate
// independent: n frames of dt give exactly the result of one frame of n * dt (up to rounding).
//
// All functions take interleaved RGB (3 floats per pixel) and are safe on any values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "probekit/runtime/core/math.h"

namespace probekit {

inline float luminance(const Vec3& rgb) { return 0.2126f * rgb.x + 0.7152f * rgb.y + 0.0722f * rgb.z; }

struct LogAverage {
  float luminance = 0.0f;  // exp(mean(ln(delta + Y))); 0 when no pixel is finite
  std::size_t finite_pixels = 0;
  std::size_t nonfinite_pixels = 0;  // pixels with a NaN or Inf channel (skipped)
};

// Geometric mean with a small delta (Reinhard's definition; delta is not subtracted again, so
// an all-black image gives delta). Sums in double; log2 is a polynomial accurate to ~1e-7.
LogAverage log_average(std::span<const float> rgb, float delta = 1e-4f);
inline float log_average_luminance(std::span<const float> rgb, float delta = 1e-4f) {
  return log_average(rgb, delta).luminance;
}

struct LuminanceHistogramSettings {
  float min_log2 = -12.0f;  // the first bin starts here (darker pixels, black included, go to bin 0)
  float max_log2 = 12.0f;   // the last bin ends here (brighter pixels go to the last bin)
  int bins = 128;           // >= 1 (asserted)
};

struct LuminanceHistogram {
  LuminanceHistogramSettings settings;
  std::vector<std::uint64_t> counts;  // settings.bins entries
  std::uint64_t total = 0;            // pixels counted (finite ones)
  std::uint64_t nonfinite = 0;        // pixels skipped

  float bin_width() const { return (settings.max_log2 - settings.min_log2) / static_cast<float>(settings.bins); }
  float bin_centre_log2(int bin) const { return settings.min_log2 + (static_cast<float>(bin) + 0.5f) * bin_width(); }
};

LuminanceHistogram build_luminance_histogram(std::span<const float> rgb,
                                             const LuminanceHistogramSettings& settings = {});

// Mean log2 luminance of the pixels ranked between low_percent and high_percent (0 <= low <
// high <= 100, asserted), each bin contributing its centre weighted by the part of its count
// inside the window; returns 2^mean. An empty histogram gives 0.
float histogram_average_luminance(const LuminanceHistogram& histogram, float low_percent = 10.0f,
                                  float high_percent = 90.0f);

struct EyeAdaptationSettings {
  float speed_brighten = 3.0f;  // 1/s: rate when the scene got brighter than the adapted state
  float speed_darken = 1.0f;    // 1/s: rate when it got darker (eyes adapt to dark slower)
};

// One step: with ev = log2(luminance), ev' = ev_target + (ev - ev_target) * exp(-speed * dt),
// speed chosen by the direction. dt <= 0 returns adapted unchanged; a non-finite or
// non-positive target or adapted value is treated as "no information": the other is returned
// (adapted if the target is bad, the target if adapted is bad).
float adapt_luminance(float adapted, float target, float dt, const EyeAdaptationSettings& settings = {});

// The adapted luminance as state. The first update (and the first after reset(), e.g. at a
// camera cut) snaps to the measured value: there is nothing to adapt from.
class EyeAdaptation {
 public:
  explicit EyeAdaptation(const EyeAdaptationSettings& settings = {}) : settings_(settings) {}

  // Feeds this frame's measured average (scene-referred) and the frame time; returns the new
  // adapted luminance. A non-finite or non-positive measurement leaves the state unchanged.
  float update(float measured_luminance, float dt);
  float adapted() const { return adapted_; }
  bool has_history() const { return valid_; }
  void reset() {
    valid_ = false;
    adapted_ = 0.0f;
  }

 private:
  EyeAdaptationSettings settings_;
  float adapted_ = 0.0f;
  bool valid_ = false;
};

}  // namespace probekit
