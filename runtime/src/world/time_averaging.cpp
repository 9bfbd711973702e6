// Exponential time averaging of SH lighting with a half-life (frame-rate independent).
#include "probekit/runtime/world/time_averaging.h"

#include <cmath>

#include "probekit/runtime/core/assert.h"

namespace probekit {

float history_fraction(float dt_seconds, float half_life_seconds) {
  if (!(dt_seconds > 0.0f)) return 1.0f;
  if (!(half_life_seconds > 0.0f)) return 0.0f;
  // exp2 of a negative number: in (0, 1]; underflows cleanly to 0 for long frames.
  return std::exp2(-dt_seconds / half_life_seconds);
}

namespace {

// a = f a + (1 - f) b, written as b + f (a - b) so f = 0 gives b exactly and f = 1 gives a.
void blend_into(RadianceSh& a, const RadianceSh& b, float f) {
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) a.at(c, i) = b.at(c, i) + f * (a.at(c, i) - b.at(c, i));
  }
}

}  // namespace

const RadianceSh& TemporalSh::update(const RadianceSh& target, float dt_seconds, float half_life_seconds) {
  if (!has_history_) {
    value_ = target;
    has_history_ = true;
    return value_;
  }
  blend_into(value_, target, history_fraction(dt_seconds, half_life_seconds));
  return value_;
}

void update_temporal_sh(std::span<RadianceSh> history, std::span<std::uint8_t> has_history,
                        std::span<const RadianceSh> targets, float dt_seconds, float half_life_seconds) {
  PROBEKIT_ASSERT(history.size() == targets.size() && has_history.size() == targets.size(),
                  "history and has_history need one entry per target");
  const float f = history_fraction(dt_seconds, half_life_seconds);
  for (std::size_t k = 0; k < targets.size(); ++k) {
    if (has_history[k] != 0) {
      blend_into(history[k], targets[k], f);
    } else {
      history[k] = targets[k];
      has_history[k] = 1;
    }
  }
}

}  // namespace probekit
