// The exposure reduction: the log-average luminance of each view's rectangle of the HDR target,
// on the GPU (shaders/exposure.comp), for pre-exposure from the previous frame (hdr/exposure.h):
// the frame is rendered with each view's PreExposure::exposure(), this pass measures what was
// stored, and PreExposure::end_frame(measured) sets the next frame's exposure.
//
// results() reads the measurements back (16 bytes a view) after the frame; Frame::render has
// waited for the GPU by then, so the read costs no extra stall here. A real-time loop that does
// not wait would read a ring of these buffers a frame or two later.
#pragma once

#include <string>
#include <vector>

#include "probekit/hdr/formats.h"
#include "probekit/render/frame.h"
#include "probekit/render/shader.h"
#include "probekit/render/targets.h"

namespace probekit::render {

struct ExposurePassSettings {
  std::string source = "hdr";
  std::vector<Viewport> views;  // empty: the whole source
  float delta = 1e-4f;          // log_average's delta
  HdrFormat target = HdrFormat::rgba16f;  // the source's encoding, decoded before measuring
};

struct ViewLuminance {
  float log_average = 0.0f;  // 0 when no pixel is finite
  std::size_t finite_pixels = 0;
  std::size_t nonfinite_pixels = 0;
};

class ExposurePass final : public Pass {
 public:
  static Result<std::unique_ptr<ExposurePass>> create(const ExposurePassSettings& settings = {});
  std::string name() const override { return "exposure"; }
  Status run(TargetSet& targets) override;
  ExposurePassSettings& settings() { return settings_; }

  // The last run's measurements, one per view (waits for the GPU).
  std::vector<ViewLuminance> results() const;

 private:
  ExposurePass(ExposurePassSettings settings, ShaderProgram program);
  ExposurePassSettings settings_;
  ShaderProgram program_;
  GlObject results_;
  std::size_t measured_views_ = 0;
};

}  // namespace probekit::render
