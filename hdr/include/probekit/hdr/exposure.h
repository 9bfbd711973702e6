// Pre-exposure: scaling scene colour before it is written to the HDR render target, so the
// stored values sit where the target's format is precise (Frostbite's and Unreal's
// "pre-exposure"; see docs/hdr.md for what it changes per format).
//
//   stored  = scene * pre_exposure,   pre_exposure = expected_exposure / previous_average
//
// where previous_average is the previous frame's (adapted) average scene luminance
// (hdr/luminance.h). The frame's average then lands near expected_exposure in the target whatever
// the scene's absolute brightness (a tunnel at 0.01 or a sunlit track at 5000 alike), instead
// of in a format's denormals or above its maximum. The tone mapper undoes it: it multiplies the
// decoded target by display_exposure / pre_exposure (display_exposure_for_target()).
//
// State and first frame. PreExposure keeps the previous frame's scene-referred average:
//   - the first frame (and the first after reset(), e.g. at a camera cut) has no history and
//     uses settings.first_frame_exposure (default 1: the scene is stored as it is);
//   - end_frame(measured) takes the average measured ON THE TARGET (pre-exposed values, as a
//     GPU reduction of the render target sees them) and divides by the exposure that frame
//     used to get the scene-referred average; or set_previous_average() takes a
//     scene-referred value directly (e.g. the eye adaptation's output);
//   - a measurement that is not finite or not positive (an all-black frame) keeps the old
//     state, so one bad frame cannot blow the exposure up;
//   - the exposure is clamped to [min_exposure, max_exposure].
// Nothing here allocates; safe on any values.
#pragma once

#include <span>

namespace probekit {

struct PreExposureSettings {
  // Where the frame's average luminance should land in the target. 1 suits the float formats
  // (R11G11B10F, RGBA16F); 7e3 (normal range [0.25, 31.875]), sRGB8, RGBM and PS3Luv want less:
  // HdrFormatInfo::preferred_average holds the value measured best for each (docs/hdr.md).
  float expected_exposure = 1.0f;
  float first_frame_exposure = 1.0f;
  float min_exposure = 0x1p-24f;
  float max_exposure = 0x1p24f;
};

// expected_exposure / previous_average, clamped; first_frame_exposure when previous_average is
// not finite or not positive.
float pre_exposure_for(float previous_average, const PreExposureSettings& settings = {});

class PreExposure {
 public:
  explicit PreExposure(const PreExposureSettings& settings = {}) : settings_(settings) {}

  // The multiplier for the frame being rendered now.
  float exposure() const { return exposure_; }
  bool has_history() const { return has_history_; }
  // The scene-referred average the current exposure was derived from (0 without history).
  float previous_average() const { return previous_average_; }

  // Ends the frame rendered with exposure(): measured_target_average is the average luminance
  // of the target as stored (pre-exposed). Sets the exposure for the next frame.
  void end_frame(float measured_target_average);
  // Alternative to end_frame: the previous frame's scene-referred average, given directly.
  void set_previous_average(float scene_average);
  // Forget the history (camera cut, level load): the next frame is a first frame.
  void reset();

  const PreExposureSettings& settings() const { return settings_; }

 private:
  PreExposureSettings settings_;
  float exposure_ = settings_.first_frame_exposure;
  float previous_average_ = 0.0f;
  bool has_history_ = false;
};

// out = scene * exposure, per value, with NaN replaced by 0 (a NaN would otherwise become black,
// white or NaN depending on the format: 7e3 turns it into 31.875). Infinities and negative
// values are passed on for the codec's clamp rules. scene.size() == out.size() (asserted); out
// may be the same buffer as scene.
void apply_pre_exposure(std::span<const float> scene, float exposure, std::span<float> out);

// The exposure the tone mapper applies to decoded target values so that the display sees
// scene * display_exposure: display_exposure / pre_exposure.
inline float display_exposure_for_target(float display_exposure, float pre_exposure) {
  return display_exposure / pre_exposure;
}

}  // namespace probekit
