// shaders/hdr_target.glsl against the runtime's codecs (hdr/formats.h), for every render-target
// encoding of render/hdr_target.h, on the GL formats that hold them:
// - RoundTripThroughEveryTargetMatchesTheCppCodec: an HDR gradient encoded in a fragment shader
//   into the format's target and read back raw; the stored bits against the C++ encoder's, and
//   the C++ decode of them against the input within the codec header's error bound;
// - GlslDecodeMatchesTheCppDecoder: C++-encoded words uploaded, decoded in GLSL, against the
//   C++ decoder;
// - BlendingIsCorrectOnlyWhereTheTableSaysSo / FilteringIsCorrectOnlyWhereTheTableSaysSo: a
//   half-transparent overlay blended over the gradient, and a 2x bilinear magnification, in each
//   format against the same operation on float values; the formats whose table entry says they
//   blend (filter) correctly must be close, the others must show the large error that makes
//   them unusable for it.
// Every test prints its measured figures (docs/rendering.md, "Render-target formats", quotes
// them with the GL_RENDERER they came from).
#include "hdr_target.h"  // shaders/: PK_TARGET_*

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include "blocks.h"  // shaders/: PK_UNIT_SOURCE
#include "gl/gl_test_util.h"
#include "probekit/hdr/7e3.h"
#include "probekit/hdr/formats.h"
#include "probekit/hdr/logluv.h"
#include "probekit/hdr/srgb.h"
#include "probekit/render/hdr_target.h"
#include "probekit/render/shader.h"
#include "probekit/render/targets.h"

namespace probekit::render {
namespace {

constexpr int kWidth = 64, kHeight = 8;  // the gradient: level along x, hue along y

// Fragment shaders. `format` selects the encoding (PK_TARGET_*); `encode_expr` lets a test use
// one of the per-format functions instead of the switch.
std::string encode_shader(const std::string& encode_expr) {
  return R"(#version 450 core
#include "blocks.h"
#include "hdr_target.glsl"
layout(binding = PK_UNIT_SOURCE) uniform sampler2D source;
layout(location = 0) uniform int format;
layout(location = 0) out vec4 out_color;
void main() {
  vec3 rgb = texelFetch(source, ivec2(gl_FragCoord.xy), 0).rgb;
  out_color = )" +
         encode_expr + R"(;
}
)";
}

// A flat colour with coverage: alpha in the colour output where the encoding leaves alpha free
// (blended with GL_SRC_ALPHA), and always in the second output (GL_SRC1_ALPHA) for encodings
// that store data in alpha.
const char* kOverlayShader = R"(#version 450 core
#include "hdr_target.glsl"
layout(location = 0) uniform int format;
layout(location = 1) uniform vec3 colour;
layout(location = 2) uniform float coverage;
layout(location = 3) uniform int alpha_is_data;
layout(location = 0, index = 0) out vec4 out_color;
layout(location = 0, index = 1) out vec4 out_coverage;
void main() {
  out_color = pk_encode_target(colour, format);
  if (alpha_is_data == 0) out_color.a = coverage;
  out_coverage = vec4(coverage);
}
)";

// Decodes a stored texture into a float target, one texel per pixel (scale 1) or magnified
// with the bound sampler's filter (scale 2: sampled at the output pixel's centre).
std::string decode_shader(const std::string& decode_expr) {
  return R"(#version 450 core
#include "blocks.h"
#include "hdr_target.glsl"
layout(binding = PK_UNIT_SOURCE) uniform sampler2D stored;
layout(location = 0) uniform int format;
layout(location = 1) uniform vec2 output_size;
layout(location = 0) out vec4 out_color;
void main() {
  vec4 s = texture(stored, gl_FragCoord.xy / output_size);
  out_color = vec4()" +
         decode_expr + R"(, 1.0);
}
)";
}

struct Programs {
  ShaderProgram encode, encode_srgb8_manual, overlay, decode, decode_srgb8_manual;
};

Programs& programs() {
  static Programs p = [] {
    Programs out;
    ShaderSources sources = ShaderSources::embedded();
    sources.add("t_encode.frag", encode_shader("pk_encode_target(rgb, format)"));
    sources.add("t_encode_srgb8.frag", encode_shader("pk_encode_srgb8(rgb)"));
    sources.add("t_overlay.frag", kOverlayShader);
    sources.add("t_decode.frag", decode_shader("pk_decode_target(s, format)"));
    sources.add("t_decode_srgb8.frag", decode_shader("pk_decode_srgb8(s)"));
    const auto build = [&](const char* frag) {
      const ShaderFile files[] = {{ShaderStage::vertex, "fullscreen.vert"}, {ShaderStage::fragment, frag}};
      Result<ShaderProgram> r = build_program(files, sources);
      EXPECT_TRUE(r.ok()) << frag << ": " << (r.ok() ? "" : r.error().to_string());
      return r.ok() ? std::move(*r) : ShaderProgram{};
    };
    out.encode = build("t_encode.frag");
    out.encode_srgb8_manual = build("t_encode_srgb8.frag");
    out.overlay = build("t_overlay.frag");
    out.decode = build("t_decode.frag");
    out.decode_srgb8_manual = build("t_decode_srgb8.frag");
    return out;
  }();
  return p;
}

// ---- Inputs.

// The brightest channel the gradient reaches in a format: 2^6, or the format's maximum.
float top_level(HdrFormat f) {
  const float max = hdr_format_info(f).max_value;
  return std::min(64.0f, f == HdrFormat::ps3luv ? 63.99f : max);
}

Vec3 hue_colour(float hue, float saturation) {
  Vec3 c;
  for (int i = 0; i < 3; ++i) {
    const float k = std::fmod(hue * 6.0f + 4.0f - 2.0f * static_cast<float>(i) + 6.0f, 6.0f);
    // HSV with value 1: channel i is 1 - s * clamp(min(k, 4 - k), 0, 1).
    c[i] = 1.0f - saturation * std::clamp(std::min(k, 4.0f - k), 0.0f, 1.0f);
  }
  return c;
}

// kWidth x kHeight pixels: the brightest channel from 2^-8 to top_level() along x (steps of
// 2^(1/4.5) at the top), hue along y and also shifted by 0.37 per column, so that neighbours
// differ in both level and hue (the filter and blend tests need edges); saturation 0.7.
std::vector<Vec3> gradient(HdrFormat f) {
  const float lo = -8.0f, hi = std::log2(top_level(f));
  std::vector<Vec3> px;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const float level = std::exp2(lo + (hi - lo) * static_cast<float>(x) / static_cast<float>(kWidth - 1));
      const float hue = std::fmod(static_cast<float>(y) / kHeight + 0.37f * static_cast<float>(x), 1.0f);
      px.push_back(hue_colour(hue, 0.7f) * level);
    }
  }
  return px;
}

// Inputs on a codec's decision boundaries, where a twin that computes in another order or rounds
// another way would pick another code: 7e3 ties (midway between two codes, which rounds to
// even); RGBM multiplier boundaries (the brightest channel exactly at, one float below and one
// above the top of multiplier m in the decoder's arithmetic, which decides between m and m + 1)
// with the other channels at code ties (n + 1/2 steps), squared for the gamma variant. The Luv
// formats' boundaries are logs and square roots of float sums, which inputs cannot hit exactly.
std::vector<Vec3> boundary_pixels(HdrFormat f) {
  std::vector<Vec3> px;
  if (f == HdrFormat::r10g10b10_7e3) {
    for (std::uint32_t c = 0; c < 1023; c += 4) {
      const float a = decode_7e3_channel(c), b = decode_7e3_channel(c + 1);
      px.push_back({(a + b) * 0.5f, a, b});
    }
  }
  if (f == HdrFormat::rgbm || f == HdrFormat::rgbm_gamma) {
    const float decode_scale = 6.0f / 65025.0f;
    for (int m = 1; m <= 255; m += 2) {
      const float mult = static_cast<float>(m) * decode_scale;
      const float top = 255.0f * mult;
      const float g = (static_cast<float>(m % 200) + 0.5f) * mult, b = 0.5f * mult;
      for (float v : {top, std::nextafter(top, 0.0f), std::nextafter(top, 100.0f)}) {
        if (f == HdrFormat::rgbm) {
          px.push_back({v, std::min(g, v), b});
        } else {
          px.push_back({v * v, std::min(g * g, v * v), b * b});
        }
      }
    }
  }
  return px;
}

// The gradient plus rows of special values: black, the format's largest grey (decoded from the
// C++ encoding of its maximum, so it is representable), saturated colours, greys from 2^-12 to
// 2^-8 (denormal ranges), and the boundary pixels inside the format's range; padded with black
// to whole rows.
std::vector<Vec3> round_trip_pixels(HdrFormat f) {
  std::vector<Vec3> px = gradient(f);
  const float max = hdr_format_info(f).max_value;
  std::vector<std::uint32_t> w(words_per_pixel(f));
  std::vector<float> top(3);
  const float grey[3] = {max, max, max};
  hdr_encode(f, grey, w);
  hdr_decode(f, w, top);
  const float t = top_level(f);
  px.insert(px.end(), {{0.0f, 0.0f, 0.0f},
                       {top[0], top[1], top[2]},
                       {t, t * 0.05f, t * 0.02f},
                       {t * 0.03f, t, t * 0.1f},
                       {t * 0.05f, t * 0.08f, t},
                       {t, t, t * 0.01f}});
  for (int i = 0; i < 58; ++i) {
    const float g = std::exp2(-12.0f + 4.0f * static_cast<float>(i) / 57.0f);
    px.push_back({g, g * 0.9f, g * 0.8f});
  }
  for (const Vec3& b : boundary_pixels(f)) {
    if (std::max({b.x, b.y, b.z}) <= t) px.push_back(b);
  }
  while (px.size() % kWidth != 0) px.push_back({0.0f, 0.0f, 0.0f});
  return px;
}

std::vector<float> rgba_of(const std::vector<Vec3>& px) {
  std::vector<float> out;
  for (const Vec3& c : px) out.insert(out.end(), {c.x, c.y, c.z, 1.0f});
  return out;
}

std::vector<float> rgb_of(const std::vector<Vec3>& px) {
  std::vector<float> out;
  for (const Vec3& c : px) out.insert(out.end(), {c.x, c.y, c.z});
  return out;
}

std::vector<Vec3> decode_words(HdrFormat f, const std::vector<std::uint32_t>& words) {
  std::vector<float> rgb(words.size() / words_per_pixel(f) * 3);
  hdr_decode(f, words, rgb);
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < rgb.size(); i += 3) out.push_back({rgb[i], rgb[i + 1], rgb[i + 2]});
  return out;
}

std::vector<Vec3> rgb_pixels(const std::vector<float>& rgba) {
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < rgba.size(); i += 4) out.push_back({rgba[i], rgba[i + 1], rgba[i + 2]});
  return out;
}

// ---- GL helpers.

struct Fullscreen {
  GlObject vao = create_vertex_array();
};

void draw(const ShaderProgram& program, const GlObject& fbo, Extent size) {
  static Fullscreen fs;
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo.get());
  glViewport(0, 0, size.width, size.height);
  glUseProgram(program.id());
  glBindVertexArray(fs.vao.get());
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
}

GlObject framebuffer_of(const Target& t) {
  const Target* colours[] = {&t};
  Result<GlObject> fbo = make_framebuffer(colours, nullptr);
  EXPECT_TRUE(fbo.ok()) << t.name << ": " << (fbo.ok() ? "" : fbo.error().to_string());
  return fbo.ok() ? std::move(*fbo) : GlObject{};
}

// Draws `pixels` (kWidth columns) encoded by `program` into a fresh target of the encoding's
// storage. The sRGB target is written with GL_FRAMEBUFFER_SRGB, as the renderer writes it.
void encode_into(TargetSet& targets, const std::string& name, TargetFormat storage, int shader_id,
                 const std::vector<Vec3>& pixels, const ShaderProgram& program) {
  const Extent size{kWidth, static_cast<int>(pixels.size()) / kWidth};
  ASSERT_TRUE(targets.ensure(name + ".source", TargetFormat::rgba32f, size).ok());
  ASSERT_TRUE(targets.ensure(name, storage, size).ok());
  upload_rgba32f(*targets.find(name + ".source"), rgba_of(pixels));
  const GlObject fbo = framebuffer_of(*targets.find(name));
  glProgramUniform1i(program.id(), 0, shader_id);
  glBindTextureUnit(PK_UNIT_SOURCE, targets.find(name + ".source")->texture.get());
  if (storage == TargetFormat::srgb8_alpha8) glEnable(GL_FRAMEBUFFER_SRGB);
  draw(program, fbo, size);
  glDisable(GL_FRAMEBUFFER_SRGB);
}

// The stored texture decoded by the GLSL decoder into a float target, `scale` times larger with
// GL_LINEAR sampling when scale is 2, texel for texel (GL_NEAREST) when 1.
std::vector<Vec3> decode_on_gpu(const Target& stored, int shader_id, int scale,
                                const ShaderProgram& p = programs().decode) {
  TargetSet out;
  const Extent size{stored.size.width * scale, stored.size.height * scale};
  EXPECT_TRUE(out.ensure("decoded", TargetFormat::rgba32f, size).ok());
  const GlObject fbo = framebuffer_of(*out.find("decoded"));
  GlObject sampler = create_sampler();
  const GLint filter = scale == 1 ? GL_NEAREST : GL_LINEAR;
  glSamplerParameteri(sampler.get(), GL_TEXTURE_MIN_FILTER, filter);
  glSamplerParameteri(sampler.get(), GL_TEXTURE_MAG_FILTER, filter);
  glSamplerParameteri(sampler.get(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glSamplerParameteri(sampler.get(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glProgramUniform1i(p.id(), 0, shader_id);
  glProgramUniform2f(p.id(), 1, static_cast<float>(size.width), static_cast<float>(size.height));
  glBindTextureUnit(PK_UNIT_SOURCE, stored.texture.get());
  glBindSampler(PK_UNIT_SOURCE, sampler.get());
  draw(p, fbo, size);
  glBindSampler(PK_UNIT_SOURCE, 0);
  return rgb_pixels(read_rgba32f(*out.find("decoded")));
}

// ---- The stored codes, field by field, to measure the GPU against the C++ encoder in LSBs.
std::vector<int> fields(HdrFormat f, const std::uint32_t* w) {
  const auto bits = [&](int shift, int count) { return static_cast<int>((w[0] >> shift) & ((1u << count) - 1u)); };
  switch (f) {
    case HdrFormat::logluv:
    case HdrFormat::ps3luv: return {bits(0, 8), bits(8, 8), bits(16, 8) * 256 + bits(24, 8)};  // u, v, L
    case HdrFormat::r10g10b10_7e3: return {bits(0, 10), bits(10, 10), bits(20, 10), bits(30, 2)};
    case HdrFormat::r11g11b10f: return {bits(0, 11), bits(11, 11), bits(22, 10)};
    case HdrFormat::rgba16f:
      return {static_cast<int>(w[0] & 0xffffu), static_cast<int>(w[0] >> 16), static_cast<int>(w[1] & 0xffffu),
              static_cast<int>(w[1] >> 16)};
    default: return {bits(0, 8), bits(8, 8), bits(16, 8), bits(24, 8)};
  }
}

struct BitsComparison {
  int max_lsb = 0;
  int pixels_differing = 0;
  int fields_below = 0, fields_above = 0;  // GPU code below / above the C++ code
};

BitsComparison compare_bits(HdrFormat f, const std::vector<std::uint32_t>& gpu, const std::vector<std::uint32_t>& cpp,
                            const std::vector<Vec3>& input) {
  BitsComparison out;
  const std::size_t wpp = words_per_pixel(f);
  for (std::size_t p = 0; p < gpu.size() / wpp; ++p) {
    const std::vector<int> a = fields(f, &gpu[p * wpp]), b = fields(f, &cpp[p * wpp]);
    int worst = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      worst = std::max(worst, std::abs(a[i] - b[i]));
      out.fields_below += a[i] < b[i] ? 1 : 0;
      out.fields_above += a[i] > b[i] ? 1 : 0;
    }
    if (worst > 0) {
      ++out.pixels_differing;
      if (out.pixels_differing <= 2) {
        std::string g, c;
        for (std::size_t i = 0; i < wpp; ++i) {
          char buf[2][12];
          std::snprintf(buf[0], sizeof(buf[0]), " %08x", gpu[p * wpp + i]);
          std::snprintf(buf[1], sizeof(buf[1]), " %08x", cpp[p * wpp + i]);
          g += buf[0];
          c += buf[1];
        }
        std::printf("  %s pixel %zu (%.9g, %.9g, %.9g): GPU%s, C++%s\n", std::string(to_string(f)).c_str(), p,
                    static_cast<double>(input[p].x), static_cast<double>(input[p].y), static_cast<double>(input[p].z),
                    g.c_str(), c.c_str());
      }
    }
    out.max_lsb = std::max(out.max_lsb, worst);
  }
  return out;
}

// ---- Error of a decoded pixel against its input, as a fraction of the codec header's bound
// (1 = at the bound). `word` is the stored word (RGBM's bound depends on its multiplier).
double bound_ratio(HdrFormat f, const Vec3& in, const Vec3& out, std::uint32_t word) {
  double worst = 0.0;
  const auto upd = [&](double err, double bound) { worst = std::max(worst, err / bound); };
  switch (f) {
    case HdrFormat::rgba16f:
    case HdrFormat::r11g11b10f:
    case HdrFormat::r10g10b10_7e3:
      for (int c = 0; c < 3; ++c) {
        const double x = in[c], err = std::fabs(out[c] - x);
        if (f == HdrFormat::rgba16f) upd(err, x >= 0x1p-14 ? 0x1p-11 * x : 0x1p-25);
        if (f == HdrFormat::r11g11b10f) {
          const double rel = c == 2 ? 0x1p-6 : 0x1p-7, abs = c == 2 ? 0x1p-20 : 0x1p-21;
          upd(err, x >= 0x1p-14 ? rel * x : abs);
        }
        if (f == HdrFormat::r10g10b10_7e3) upd(err, x >= 0.25 ? x / 256.0 : 0x1p-10);
      }
      break;
    case HdrFormat::rgbm:
    case HdrFormat::rgbm_gamma: {
      // Step s = M * range / 65025: every channel within s / 2, the largest within s (on the
      // square roots for the gamma variant: |x' - x| <= e (2 sqrt(x) + e)).
      const double s = static_cast<double>(word >> 24) * 6.0 / 65025.0;
      const float largest = std::max({in.x, in.y, in.z});
      for (int c = 0; c < 3; ++c) {
        const double e = in[c] == largest ? s : s / 2;
        // Float slack: the C++ compares and rounds in float, so a value at a boundary may sit
        // a few ulps beyond the exact bound.
        const double slack = 2e-6 * in[c] + 1e-9;
        if (f == HdrFormat::rgbm) {
          upd(std::fabs(out[c] - in[c]), e + slack);
        } else {
          upd(std::fabs(out[c] - in[c]), e * (2.0 * std::sqrt(static_cast<double>(in[c])) + e) + slack);
        }
      }
      break;
    }
    case HdrFormat::logluv:
    case HdrFormat::ps3luv: {
      const auto y_of = [](const Vec3& c) {
        return 0.2126 * static_cast<double>(c.x) + 0.7152 * static_cast<double>(c.y) +
               0.0722 * static_cast<double>(c.z);
      };
      const double y = y_of(in), y_out = y_of(out);
      if (y == 0.0) {
        upd(y_out, 1e-30);
        break;
      }
      // Float slack: the C++ sums and divides in float (a few ulps).
      if (f == HdrFormat::logluv) {
        upd(std::fabs(y_out - y), (std::exp2(1.0 / 1024.0) - 1.0 + 1e-6) * y);
      } else {
        upd(std::fabs(y_out - y), 0x1p-14 * (2.0 * std::sqrt(y) + 0x1p-14) + 1e-6 * y);
      }
      float u = 0, v = 0, u_out = 0, v_out = 0;
      rgb_to_uv(in, u, v);
      rgb_to_uv(out, u_out, v_out);
      upd(std::fabs(u_out - u), 1.0 / 1500.0 + 1e-6);
      upd(std::fabs(v_out - v), 1.0 / 1200.0 + 1e-6);
      break;
    }
    case HdrFormat::srgb8:
      for (int c = 0; c < 3; ++c) {
        const float x = std::clamp(in[c], 0.0f, 1.0f);
        upd(std::fabs(linear_to_srgb(out[c]) - linear_to_srgb(x)), 0.5 / 255.0 + 1e-6);
      }
      break;
    default: ADD_FAILURE() << "no bound for " << to_string(f);
  }
  return worst;
}

struct Encoding {
  std::string label;
  HdrFormat format;
  TargetFormat storage;
  int shader_id;
  const ShaderProgram* encoder;
  const ShaderProgram* decoder;
  int max_lsb;              // the largest GPU - C++ difference of a stored field the test allows
  double decode_tolerance;  // GLSL decode vs C++ decode, of the pixel's largest channel
};

// The GLSL decoders compute the C++ formulas in another order (code / 255 * 255, then the
// products), so they agree to a few float ulps.
constexpr double kDecodeTolerance = 2e-6;

// Every render target, and sRGB8 a second time with the transfer in the shader (RGBA8). The LSB
// allowances: the shader's encoders are exact twins of the C++ (their float operations are IEEE
// and the UNORM write turns code / 255 back into the code); the hardware's own conversions may
// round differently: llvmpipe's float -> half and float -> R11G11B10F conversions round toward
// zero where the C++ rounds to nearest even, and its sRGB encoding is an approximation.
std::vector<Encoding> encodings() {
  std::vector<Encoding> out;
  for (const HdrTarget& t : hdr_targets()) {
    out.push_back({std::string(t.name), t.format, t.storage, t.shader_id, &programs().encode, &programs().decode, 0,
                   kDecodeTolerance});
  }
  for (Encoding& e : out) {
    const bool hardware =
        e.format == HdrFormat::srgb8 || e.format == HdrFormat::rgba16f || e.format == HdrFormat::r11g11b10f;
    if (hardware) e.max_lsb = 1;
    // LogLuv's decode calls the driver's exp2 (the C++ uses a table of exact powers); the sRGB
    // target is decoded by the sampler, which llvmpipe does approximately (2.5% high at code 1).
    if (e.format == HdrFormat::logluv) e.decode_tolerance = 1e-5;
    if (e.format == HdrFormat::srgb8) e.decode_tolerance = 3e-2;
  }
  out.push_back({"srgb8 (pk_encode_srgb8, rgba8)", HdrFormat::srgb8, TargetFormat::rgba8, 0,
                 &programs().encode_srgb8_manual, &programs().decode_srgb8_manual, 1, kDecodeTolerance});
  return out;
}

// read_words lays each storage out as targets.h documents: pure red (and alpha 1) uploaded as
// floats lands in the documented bits, and words uploaded read back unchanged.
TEST(HdrTarget, RawWordsHaveTheDocumentedLayout) {
  PROBEKIT_REQUIRE_GL();
  struct Case {
    TargetFormat format;
    std::vector<std::uint32_t> red;
  };
  const Case cases[] = {
      {TargetFormat::rgba8, {0xff0000ffu}},
      {TargetFormat::srgb8_alpha8, {0xff0000ffu}},
      {TargetFormat::rgb10_a2, {0xc00003ffu}},
      {TargetFormat::r11g11b10f, {15u << 6}},               // R exponent 15 (bias 15), mantissa 0
      {TargetFormat::rgba16f, {0x00003c00u, 0x3c000000u}},  // R | G << 16, B | A << 16
  };
  for (const Case& c : cases) {
    TargetSet targets;
    ASSERT_TRUE(targets.ensure("t", c.format, {2, 1}).ok());
    const Target& t = *targets.find("t");
    const float red[] = {1.0f, 0.0f, 0.0f, 1.0f, 1.0f, 0.0f, 0.0f, 1.0f};
    glTextureSubImage2D(t.texture.get(), 0, 0, 0, 2, 1, GL_RGBA, GL_FLOAT, red);
    std::vector<std::uint32_t> want = c.red;
    want.insert(want.end(), c.red.begin(), c.red.end());
    EXPECT_EQ(read_words(t), want) << to_string(c.format);
    std::vector<std::uint32_t> words(2 * words_per_pixel(c.format));
    for (std::size_t i = 0; i < words.size(); ++i) words[i] = 0x3a1b5c27u * static_cast<std::uint32_t>(i + 1);
    if (c.format == TargetFormat::rgba16f) {
      for (std::uint32_t& w : words) w &= 0x3bff3bffu;  // finite halves below 1
    }
    if (c.format == TargetFormat::r11g11b10f) {
      for (std::uint32_t& w : words) w &= 0x77bbfdffu;  // exponents below 31: finite
    }
    upload_words(t, words);
    EXPECT_EQ(read_words(t), words) << to_string(c.format);
  }
}

TEST(HdrTarget, RoundTripThroughEveryTargetMatchesTheCppCodec) {
  PROBEKIT_REQUIRE_GL();
  std::printf("%s\n", testing::shared_context()->info().summary().c_str());
  std::printf("%-32s %8s %10s %14s %14s\n", "encoding", "max LSB", "pixels", "below/above", "error/bound");
  for (const Encoding& e : encodings()) {
    const std::vector<Vec3> input = round_trip_pixels(e.format);
    TargetSet targets;
    encode_into(targets, "stored", e.storage, e.shader_id, input, *e.encoder);
    const std::vector<std::uint32_t> gpu = read_words(*targets.find("stored"));
    std::vector<std::uint32_t> cpp(input.size() * words_per_pixel(e.format));
    hdr_encode(e.format, rgb_of(input), cpp);
    ASSERT_EQ(gpu.size(), cpp.size()) << e.label;
    const BitsComparison bits = compare_bits(e.format, gpu, cpp, input);
    EXPECT_LE(bits.max_lsb, e.max_lsb) << e.label;

    const std::vector<Vec3> decoded = decode_words(e.format, gpu);
    double worst = 0.0;
    for (std::size_t p = 0; p < input.size(); ++p) {
      const double r = bound_ratio(e.format, input[p], decoded[p], gpu[p * words_per_pixel(e.format)]);
      // A code one LSB away from the C++ encoder's may lie up to one more step from the input.
      EXPECT_LE(r, bits.max_lsb == 0 ? 1.0 : 3.0)
          << e.label << " pixel " << p << " (" << input[p].x << ", " << input[p].y << ", " << input[p].z << ") -> ("
          << decoded[p].x << ", " << decoded[p].y << ", " << decoded[p].z << ")";
      worst = std::max(worst, r);
    }
    std::printf("%-32s %8d %6d/%zu %8d/%-5d %14.3f\n", e.label.c_str(), bits.max_lsb, bits.pixels_differing,
                input.size(), bits.fields_below, bits.fields_above, worst);
  }
}

TEST(HdrTarget, GlslDecodeMatchesTheCppDecoder) {
  PROBEKIT_REQUIRE_GL();
  for (const Encoding& e : encodings()) {
    const std::vector<Vec3> input = round_trip_pixels(e.format);
    std::vector<std::uint32_t> cpp(input.size() * words_per_pixel(e.format));
    hdr_encode(e.format, rgb_of(input), cpp);
    TargetSet targets;
    ASSERT_TRUE(targets.ensure("stored", e.storage, {kWidth, static_cast<int>(input.size()) / kWidth}).ok());
    upload_words(*targets.find("stored"), cpp);
    const std::vector<Vec3> gpu = decode_on_gpu(*targets.find("stored"), e.shader_id, 1, *e.decoder);
    const std::vector<Vec3> want = decode_words(e.format, cpp);
    double worst = 0.0;
    int failures = 0;
    for (std::size_t p = 0; p < input.size(); ++p) {
      const double scale = std::max({want[p].x, want[p].y, want[p].z, 1e-30f});
      for (int c = 0; c < 3; ++c) {
        const double err = std::fabs(gpu[p][c] - want[p][c]) / scale;
        worst = std::max(worst, err);
        if (err > e.decode_tolerance && ++failures <= 3) {
          ADD_FAILURE() << e.label << " pixel " << p << " channel " << c << ": " << gpu[p][c] << " vs " << want[p][c];
        }
      }
    }
    EXPECT_EQ(failures, 0) << e.label;
    std::printf("%-32s GLSL decode vs C++: max %.3g of the largest channel\n", e.label.c_str(), worst);
  }
}

// Per pixel, |got - want| over the larger of the reference's largest channel and 2^-8 (the
// gradient's darkest level), and the mean and max of that over the image.
struct ImageError {
  double max = 0.0, mean = 0.0;
};
ImageError image_error(const std::vector<Vec3>& got, const std::vector<Vec3>& want) {
  ImageError e;
  for (std::size_t p = 0; p < want.size(); ++p) {
    const double scale = std::max({want[p].x, want[p].y, want[p].z, 0x1p-8f});
    double err = 0.0;
    for (int c = 0; c < 3; ++c) err = std::max(err, std::fabs(static_cast<double>(got[p][c] - want[p][c])) / scale);
    e.max = std::max(e.max, err);
    e.mean += err / static_cast<double>(want.size());
  }
  return e;
}

// Tolerances for the formats that blend and filter correctly: the format's own quantisation at
// the gradient's levels, stored once for the gradient and again for the blend's result, as a
// whole step because llvmpipe's float conversions round toward zero: RGBA16F 2^-10 per store;
// R11G11B10F blue's 5-bit mantissa, 2^-5 = 3.1%; sRGB8 half a code at 2^-8 (4.4% of the value
// there) plus llvmpipe's approximate sRGB decode (2.5% high at the darkest codes).
double correct_tolerance(HdrFormat f) {
  switch (f) {
    case HdrFormat::rgba16f: return 3e-3;
    case HdrFormat::r11g11b10f: return 5e-2;
    default: return 8e-2;
  }
}
// What "does not blend (filter)" means in numbers: somewhere on the image the error is a
// visible fraction of the colour, many times any format's quantisation.
constexpr double kWrongAtLeast = 0.1;

Vec3 overlay_colour(HdrFormat f) { return Vec3{3.0f, 1.2f, 0.4f} * std::min(1.0f, top_level(f) / 3.0f); }

// The gradient, then the overlay at coverage 0.5 with the over operator, into `storage`.
std::vector<Vec3> blend_in(const Encoding& e, bool alpha_is_data) {
  TargetSet targets;
  const std::vector<Vec3> input = gradient(e.format);
  encode_into(targets, "stored", e.storage, e.shader_id, input, *e.encoder);
  const GlObject fbo = framebuffer_of(*targets.find("stored"));
  const ShaderProgram& p = programs().overlay;
  const Vec3 c = overlay_colour(e.format);
  glProgramUniform1i(p.id(), 0, e.shader_id);
  glProgramUniform3f(p.id(), 1, c.x, c.y, c.z);
  glProgramUniform1f(p.id(), 2, 0.5f);
  glProgramUniform1i(p.id(), 3, alpha_is_data ? 1 : 0);
  glEnable(GL_BLEND);
  if (alpha_is_data) {
    glBlendFunc(GL_SRC1_ALPHA, GL_ONE_MINUS_SRC1_ALPHA);
  } else {
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  }
  if (e.storage == TargetFormat::srgb8_alpha8) glEnable(GL_FRAMEBUFFER_SRGB);
  draw(p, fbo, {kWidth, kHeight});
  glDisable(GL_FRAMEBUFFER_SRGB);
  glDisable(GL_BLEND);
  return decode_words(e.format, read_words(*targets.find("stored")));
}

TEST(HdrTarget, BlendingIsCorrectOnlyWhereTheTableSaysSo) {
  PROBEKIT_REQUIRE_GL();
  for (const HdrTarget& t : hdr_targets()) {
    const Encoding e{std::string(t.name), t.format,           t.storage, t.shader_id,
                     &programs().encode,  &programs().decode, 0,         0};
    const std::vector<Vec3> got = blend_in(e, t.alpha_is_data);
    // The same draws into a float target, with the values the format was given.
    TargetSet targets;
    encode_into(targets, "float", TargetFormat::rgba32f, PK_TARGET_RGBA16F, gradient(t.format), programs().encode);
    const GlObject fbo = framebuffer_of(*targets.find("float"));
    const ShaderProgram& p = programs().overlay;
    const Vec3 c = overlay_colour(t.format);
    glProgramUniform1i(p.id(), 0, PK_TARGET_RGBA16F);
    glProgramUniform3f(p.id(), 1, c.x, c.y, c.z);
    glProgramUniform1f(p.id(), 2, 0.5f);
    glProgramUniform1i(p.id(), 3, 0);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    draw(p, fbo, {kWidth, kHeight});
    glDisable(GL_BLEND);
    const std::vector<Vec3> want = rgb_pixels(read_rgba32f(*targets.find("float")));
    const ImageError err = image_error(got, want);
    std::printf("%-12s blend error vs float: max %.4f mean %.4f (table: %s)\n", std::string(t.name).c_str(), err.max,
                err.mean, t.blends ? "blends" : "does not blend");
    if (t.blends) {
      EXPECT_LE(err.max, correct_tolerance(t.format)) << t.name;
    } else {
      EXPECT_GE(err.max, kWrongAtLeast) << t.name;
    }
  }
}

TEST(HdrTarget, FilteringIsCorrectOnlyWhereTheTableSaysSo) {
  PROBEKIT_REQUIRE_GL();
  for (const HdrTarget& t : hdr_targets()) {
    TargetSet targets;
    const std::vector<Vec3> input = gradient(t.format);
    encode_into(targets, "stored", t.storage, t.shader_id, input, programs().encode);
    ASSERT_TRUE(targets.ensure("float", TargetFormat::rgba32f, {kWidth, kHeight}).ok());
    upload_rgba32f(*targets.find("float"), rgba_of(input));
    const std::vector<Vec3> got = decode_on_gpu(*targets.find("stored"), t.shader_id, 2);
    const std::vector<Vec3> want = decode_on_gpu(*targets.find("float"), PK_TARGET_RGBA16F, 2);
    const ImageError err = image_error(got, want);
    std::printf("%-12s 2x bilinear error vs float: max %.4f mean %.4f (table: %s)\n", std::string(t.name).c_str(),
                err.max, err.mean, t.filters ? "filters" : "does not filter");
    if (t.filters) {
      EXPECT_LE(err.max, correct_tolerance(t.format)) << t.name;
    } else {
      EXPECT_GE(err.max, kWrongAtLeast) << t.name;
    }
  }
}

}  // namespace
}  // namespace probekit::render
