// The HDR render-target encodings the renderer can write, and what each needs from GL: the
// storage format of the target, the number that selects the encoding in shaders/hdr_target.glsl
// (pk_encode_target / pk_decode_target), and whether the hardware's alpha blending and bilinear
// filtering of the stored values give the blend and filter of the colours.
//
// Names are the runtime's (to_string(HdrFormat), hdr/formats.h): "rgba16f", "r11g11b10f", "7e3",
// "rgbm", "rgbm-gamma", "logluv", "ps3luv", "srgb8". The words a target of each holds
// (read_words in render/targets.h) are the words of that HdrFormat, so hdr_decode() decodes them.
//
// - rgba16f, r11g11b10f: native float formats; the shader writes colour, the hardware converts.
// - 7e3: the Xbox 360's R10G10B10_7E3_A2 has no GL format, so the codes go into an RGB10_A2
//   UNORM target. The Xbox blended and filtered the decoded values; GL blends and filters the
//   codes, which are linear only within an exponent (an octave), so neither is correct here
//   (docs/rendering.md, "Render-target formats", has the measured errors).
// - rgbm, rgbm-gamma, logluv, ps3luv: RGBA8 UNORM written by the shader; the channels are not
//   linear in colour (a shared multiplier, a log or square root of luminance split over two
//   bytes, a projective chroma), so neither blending nor filtering is correct.
// - srgb8: an SRGB8_ALPHA8 target written with GL_FRAMEBUFFER_SRGB enabled: the hardware applies
//   the transfer on write, blends in linear and decodes before filtering. No HDR: [0, 1] only.
// Not render targets here: ward-logluv (an integer R32UI target; LogLuv does the same job in
// RGBA8), rgb9e5 (not colour-renderable in GL), rgbe (RGBM does the same job with a cheaper decode).
#pragma once

#include <array>
#include <span>
#include <string_view>

#include "probekit/hdr/formats.h"
#include "probekit/render/shader.h"
#include "probekit/render/targets.h"
#include "probekit/runtime/core/error.h"
#include "probekit/runtime/core/math.h"

namespace probekit::render {

struct HdrTarget {
  HdrFormat format;       // the runtime codec whose words the target holds
  std::string_view name;  // to_string(format)
  TargetFormat storage;   // what TargetSet::ensure creates for it
  int shader_id;          // pk_encode_target's format argument: PK_TARGET_* (shaders/hdr_target.h),
                          // equal to static_cast<int>(format)
  bool blends;            // GL_SRC_ALPHA / GL_ONE_MINUS_SRC_ALPHA blending of the stored values
                          // decodes to the blend of the colours (up to the format's precision)
  bool filters;           // GL_LINEAR sampling of the stored values, then decoding, is the filter of
                          // the colours (likewise)
  bool alpha_is_data;     // the encoding uses the alpha channel, so a blend must take its alpha
                          // from elsewhere (dual-source GL_SRC1_ALPHA); blending is still wrong
};

// Every supported encoding, in the order of the "Render-target formats" table of
// docs/rendering.md: rgba16f, r11g11b10f, 7e3, rgbm, rgbm-gamma, logluv, ps3luv, srgb8.
std::span<const HdrTarget> hdr_targets();
// The entry for a format, or nullptr for one that is not a render target here.
const HdrTarget* find_hdr_target(HdrFormat format);
// For a `--target <name>` option: the entry of that name (case-sensitive), or an Error of kind
// invalid_argument whose message quotes the name and lists the valid ones.
Result<HdrTarget> parse_hdr_target(std::string_view name);

// The embedded shader sources with target_options.glsl set to `target`'s encoding, for the
// programs that write or read a target of it (the scene, exposure and tone-mapping passes).
ShaderSources shader_sources_for_target(const HdrTarget& target);

// What glClearNamedFramebufferfv must be given so that a target of this encoding holds `rgb`:
// the encoded channels as normalised values (RGBA8, RGB10_A2), or the colour itself (float
// formats; sRGB, which the hardware encodes). Encoded with the runtime's codec.
std::array<float, 4> target_clear_value(const HdrTarget& target, const Vec3& rgb);

}  // namespace probekit::render
