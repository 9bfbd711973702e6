// Render targets: named textures a frame's passes draw into and read from, and framebuffers
// over them. Formats are the ones the frame uses so far: RGBA16F (the HDR colour target),
// RGBA32F (exact read-backs in tests), SRGB8_ALPHA8 (the display target: the hardware applies
// the sRGB transfer on write) and DEPTH32F (reverse-Z depth).
//
// Pixel order of the raw read-backs and uploads is GL's: row 0 is the bottom row.
// read_display_image() returns a picture, rows top to bottom, as io::write_png expects.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "probekit/io/png.h"
#include "probekit/render/gl_object.h"
#include "probekit/runtime/core/error.h"

namespace probekit::render {

enum class TargetFormat { rgba16f, rgba32f, srgb8_alpha8, depth32f };
std::string_view to_string(TargetFormat format);

struct Extent {
  int width = 0;
  int height = 0;
  friend constexpr bool operator==(const Extent&, const Extent&) = default;
};

// A rectangle of a target in pixels, GL's origin (x, y from the bottom-left corner).
struct Viewport {
  int x = 0, y = 0, width = 0, height = 0;
  float aspect() const { return static_cast<float>(width) / static_cast<float>(height); }
  friend constexpr bool operator==(const Viewport&, const Viewport&) = default;
};

struct Target {
  std::string name;
  TargetFormat format = TargetFormat::rgba16f;
  Extent size;
  GlObject texture;
};

// The frame's targets by name. Passes look their inputs and outputs up here, so a later pass
// (shadows, post-processing) adds its own targets without changing the others.
class TargetSet {
 public:
  // Creates (or recreates, when the format or size changed) the named target.
  Status ensure(const std::string& name, TargetFormat format, Extent size);
  const Target* find(const std::string& name) const;
  // The target, or an Error of kind invalid_argument naming it (a pass asked for a target no
  // earlier step created).
  Result<const Target*> get(const std::string& name) const;

 private:
  std::map<std::string, Target, std::less<>> targets_;
};

// A framebuffer over colour targets (attachments 0..n-1, in order) and an optional depth target.
// Fails (kind internal, with glCheckNamedFramebufferStatus's answer) when incomplete.
Result<GlObject> make_framebuffer(std::span<const Target* const> colors, const Target* depth);

// RGBA floats of a colour target, GL row order (row 0 at the bottom), 4 per pixel.
std::vector<float> read_rgba32f(const Target& target);
// Fills an RGBA32F or RGBA16F target with RGBA floats in GL row order (size asserted).
void upload_rgba32f(const Target& target, std::span<const float> rgba);
// The RGB bytes of an SRGB8_ALPHA8 target as a picture: rows top to bottom.
io::ImageRgb8 read_display_image(const Target& target);

}  // namespace probekit::render
