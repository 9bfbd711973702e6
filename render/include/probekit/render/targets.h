// Render targets: named textures a frame's passes draw into and read from, and framebuffers
// over them. Formats: RGBA16F (the HDR colour target), RGBA32F (exact read-backs in tests),
// SRGB8_ALPHA8 (the display target: the hardware applies the sRGB transfer on write), DEPTH32F
// (reverse-Z depth), and the storage of the 32-bit HDR encodings (render/hdr_target.h): RGBA8
// (UNORM: RGBM, LogLuv, PS3Luv), RGB10_A2 (UNORM: 7e3 codes) and R11F_G11F_B10F.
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

enum class TargetFormat { rgba16f, rgba32f, srgb8_alpha8, depth32f, rgba8, rgb10_a2, r11g11b10f };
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
// The stored bits of a target, GL row order, words_per_pixel(format) little-endian uint32 words per
// pixel: rgba8 and srgb8_alpha8 hold R in bits 0-7 up to A in 24-31 (the bytes R, G, B, A);
// rgb10_a2 R in 0-9, G 10-19, B 20-29, A 30-31; r11g11b10f R in 0-10, G 11-21, B 22-31 (the
// layout of hdr/r11g11b10f.h); rgba16f two words of binary16, R | G << 16 then B | A << 16 (the
// words of hdr/formats.h's RGBA16F); rgba32f and depth32f the float bits. So the words of a
// target that holds an HDR encoding go to hdr_decode() as they are.
std::size_t words_per_pixel(TargetFormat format);
std::vector<std::uint32_t> read_words(const Target& target);
// Fills a colour target with words in that layout, GL row order (size asserted).
void upload_words(const Target& target, std::span<const std::uint32_t> words);
// The RGB bytes of an SRGB8_ALPHA8 target as a picture: rows top to bottom.
io::ImageRgb8 read_display_image(const Target& target);

}  // namespace probekit::render
