// The tone-mapping pass: reads a colour target, multiplies by the exposure, applies one of the
// operators of hdr/tonemap.h (the same names and constants, through their GLSL twin
// shaders/tonemap.glsl) and writes the display-referred result to another target: an
// SRGB8_ALPHA8 target gets the sRGB transfer from the hardware (8-bit sRGB, what a PNG holds);
// a float target keeps the values (the GL tests compare them with tonemap()).
#pragma once

#include <string>
#include <vector>

#include "probekit/hdr/formats.h"
#include "probekit/hdr/tonemap.h"
#include "probekit/render/frame.h"
#include "probekit/render/shader.h"
#include "probekit/render/targets.h"

namespace probekit::render {

struct TonemapPassSettings {
  std::string source = "hdr";      // a colour target of the frame
  HdrFormat source_encoding = HdrFormat::rgba16f;  // decoded before tone mapping (hdr_target.h)
  std::string output = "display";  // created by the pass, the source's size
  TargetFormat output_format = TargetFormat::srgb8_alpha8;
  float exposure = 1.0f;
  TonemapSettings tonemap;
  // Split screen: each viewport tone mapped with its own exposure (the display exposure divided
  // by the view's pre-exposure, hdr/exposure.h). Empty: the whole target with `exposure`.
  struct View {
    Viewport viewport;
    float exposure = 1.0f;
  };
  std::vector<View> views;
};

class TonemapPass final : public Pass {
 public:
  static Result<std::unique_ptr<TonemapPass>> create(const TonemapPassSettings& settings);
  std::string name() const override { return "tonemap"; }
  Status run(TargetSet& targets) override;
  TonemapPassSettings& settings() { return settings_; }

 private:
  TonemapPass(TonemapPassSettings settings, ShaderProgram program);
  TonemapPassSettings settings_;
  ShaderProgram program_;
  GlObject vao_;
  GlObject constants_;
  std::size_t constants_stride_ = 0;
  GlObject framebuffer_;
  std::uint32_t framebuffer_texture_ = 0;  // the output texture framebuffer_ was made for
};

}  // namespace probekit::render
