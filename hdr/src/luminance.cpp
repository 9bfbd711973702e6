// Log-average and histogram-percentile average luminance, and exponential eye adaptation.
// Sources: Reinhard, Stark, Shirley, Ferwerda, "Photographic Tone Reproduction for Digital
// Images" (SIGGRAPH 2002) for the log average; Unreal Engine's and Bevy's histogram
// auto-exposure for the percentile window.
#include "probekit/hdr/luminance.h"

#include <cmath>

#include "luv.h"
#include "probekit/runtime/core/assert.h"

namespace probekit {
namespace {

float log2_positive(float y) {
  int e = 0;
  const float f = detail::log2_split(y, e);
  return static_cast<float>(e) + f;
}

bool finite_pixel(const float* p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

}  // namespace

LogAverage log_average(std::span<const float> rgb, float delta) {
  PROBEKIT_ASSERT(rgb.size() % 3 == 0 && delta > 0.0f, "rgb must hold whole pixels and delta must be positive");
  LogAverage out;
  double sum = 0.0;
  for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
    if (!finite_pixel(&rgb[i])) {
      ++out.nonfinite_pixels;
      continue;
    }
    const float y = luminance(Vec3{rgb[i], rgb[i + 1], rgb[i + 2]});
    const float v = (y > 0.0f ? y : 0.0f) + delta;
    if (!std::isfinite(v)) {  // finite channels can still sum past FLT_MAX
      ++out.nonfinite_pixels;
      continue;
    }
    sum += static_cast<double>(log2_positive(v));
    ++out.finite_pixels;
  }
  if (out.finite_pixels > 0)
    out.luminance = static_cast<float>(std::exp2(sum / static_cast<double>(out.finite_pixels)));
  return out;
}

LuminanceHistogram build_luminance_histogram(std::span<const float> rgb, const LuminanceHistogramSettings& settings) {
  PROBEKIT_ASSERT(rgb.size() % 3 == 0 && settings.bins >= 1 && settings.max_log2 > settings.min_log2,
                  "rgb must hold whole pixels and the histogram settings must be valid");
  LuminanceHistogram h;
  h.settings = settings;
  h.counts.assign(static_cast<std::size_t>(settings.bins), 0);
  const float scale = static_cast<float>(settings.bins) / (settings.max_log2 - settings.min_log2);
  const float lowest = std::exp2(settings.min_log2);  // at or below: bin 0
  for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
    const float y = luminance(Vec3{rgb[i], rgb[i + 1], rgb[i + 2]});
    if (!finite_pixel(&rgb[i]) || !std::isfinite(y)) {
      ++h.nonfinite;
      continue;
    }
    int bin = 0;
    if (y > lowest) {
      const float b = (log2_positive(y) - settings.min_log2) * scale;
      bin = b < static_cast<float>(settings.bins) ? static_cast<int>(b) : settings.bins - 1;
    }
    ++h.counts[static_cast<std::size_t>(bin)];
    ++h.total;
  }
  return h;
}

float histogram_average_luminance(const LuminanceHistogram& h, float low_percent, float high_percent) {
  PROBEKIT_ASSERT(low_percent >= 0.0f && low_percent < high_percent && high_percent <= 100.0f,
                  "percentiles must satisfy 0 <= low < high <= 100");
  if (h.total == 0) return 0.0f;
  // The window in pixel ranks: [lo, hi). Each bin covers ranks [start, start + count).
  const double total = static_cast<double>(h.total);
  const double lo = total * static_cast<double>(low_percent) / 100.0;
  const double hi = total * static_cast<double>(high_percent) / 100.0;
  double start = 0.0, weight = 0.0, sum = 0.0;
  for (int b = 0; b < h.settings.bins; ++b) {
    const double count = static_cast<double>(h.counts[static_cast<std::size_t>(b)]);
    const double inside = std::fmax(0.0, std::fmin(start + count, hi) - std::fmax(start, lo));
    sum += inside * static_cast<double>(h.bin_centre_log2(b));
    weight += inside;
    start += count;
  }
  return weight > 0.0 ? static_cast<float>(std::exp2(sum / weight)) : 0.0f;
}

float adapt_luminance(float adapted, float target, float dt, const EyeAdaptationSettings& settings) {
  const bool adapted_ok = std::isfinite(adapted) && adapted > 0.0f;
  const bool target_ok = std::isfinite(target) && target > 0.0f;
  if (!target_ok) return adapted;
  if (!adapted_ok) return target;
  if (!(dt > 0.0f)) return adapted;
  const double ev = std::log2(static_cast<double>(adapted));
  const double ev_target = std::log2(static_cast<double>(target));
  const double speed = static_cast<double>(target > adapted ? settings.speed_brighten : settings.speed_darken);
  const double ev_new = ev_target + (ev - ev_target) * std::exp(-speed * static_cast<double>(dt));
  return static_cast<float>(std::exp2(ev_new));
}

float EyeAdaptation::update(float measured, float dt) {
  if (!(std::isfinite(measured) && measured > 0.0f)) return adapted_;
  adapted_ = valid_ ? adapt_luminance(adapted_, measured, dt, settings_) : measured;
  valid_ = true;
  return adapted_;
}

}  // namespace probekit
