// Time averaging of an object's lighting: each frame keeps a fraction of last frame's SH and
// takes the rest from this frame's lookup, so lighting changes glide instead of flicker when an
// object crosses probe cells at speed.
//
// Frame-rate independent: the fraction kept after dt seconds is 0.5^(dt / half_life), so two
// frames of dt/2 towards a fixed target give exactly what one frame of dt gives (up to float
// rounding), whatever the frame rate. half_life comes from WorldSettings::time_averaging_half_life;
// 0 disables averaging (the target is taken directly).
//
// Never fades in from black: the first update after construction or reset() takes the target
// as it is. Call reset() when an object teleports (respawn, camera cut, track reset).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "probekit/runtime/sh/types.h"

namespace probekit {

// The share of the previous value kept after dt seconds: 0.5^(dt / half_life), in [0, 1].
// dt <= 0 (or NaN) keeps everything (a paused frame changes nothing); half_life <= 0 keeps
// nothing; an infinite dt keeps nothing.
float history_fraction(float dt_seconds, float half_life_seconds);

// One object's averaged lighting. 112 bytes; keep one per object (or use the batch form below).
class TemporalSh {
 public:
  // Moves the value towards target: value = f * value + (1 - f) * target with
  // f = history_fraction(dt, half_life); the first call (or the first after reset) returns target.
  const RadianceSh& update(const RadianceSh& target, float dt_seconds, float half_life_seconds);
  // Forget the history: the next update takes its target directly.
  void reset() { has_history_ = false; }
  bool has_history() const { return has_history_; }
  const RadianceSh& value() const { return value_; }

 private:
  RadianceSh value_{};
  bool has_history_ = false;
};

// Many objects at once (structure of arrays, the form a game keeps per frame): for each k,
// history[k] = lerp(targets[k], history[k], f) where has_history[k] != 0, else targets[k]; then
// has_history[k] = 1. All three spans have the same length (asserted). One f for the frame.
void update_temporal_sh(std::span<RadianceSh> history, std::span<std::uint8_t> has_history,
                        std::span<const RadianceSh> targets, float dt_seconds, float half_life_seconds);

}  // namespace probekit
