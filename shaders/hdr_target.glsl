// GLSL twins of the runtime's 32-bit HDR pixel codecs (hdr/include/probekit/hdr/: rgbm.h,
// logluv.h, ps3luv.h, 7e3.h, srgb.h) for render targets: pk_encode_<format>(rgb) returns the
// normalized channel values a UNORM target stores, so that writing them to a GL_RGBA8 target
// (GL_RGB10_A2 for 7e3) stores the code the C++ encoder computes (the UNORM conversion rounds to
// nearest, as GL recommends and Direct3D requires, so code / 255 comes back as the code);
// pk_decode_<format>(stored) takes what sampling such a target returns.
//
// The encoders follow the C++ operation by operation, with `precise` so that the driver neither
// reorders nor fuses them into multiply-adds: the codes equal the C++ encoder's where the GPU's
// float arithmetic is IEEE (render/tests/gl/hdr_target_test.cpp measures it; docs/rendering.md,
// "Render-target formats", has the figures). The decoders take the stored values as continuous
// numbers (code / 255, not rounded back to integers), so that they also decode what blending and
// filtering produce; they agree with the C++ decoders to a few float ulps.
//
// R11G11B10F and RGBA16F are native GL formats: encode and decode are the identity. sRGB8 has
// two forms: pk_encode_srgb8 / pk_decode_srgb8 apply the transfer in the shader (for a plain
// RGBA8 target), while pk_encode_target(rgb, PK_TARGET_SRGB8) assumes an SRGB8_ALPHA8 target
// written with GL_FRAMEBUFFER_SRGB enabled and sampled with its sRGB decode, where the hardware
// applies the transfer (which is what lets it blend and filter) and the shader passes linear
// colour in [0, 1].
//
// Inputs are expected finite: GLSL does not promise IEEE NaN and infinity handling, so the C++
// clamp rules for NaN and Inf are followed only where the driver's comparisons do.
#include "hdr_target.h"

// ---- RGBM (hdr/rgbm.h): rgb * M * range, M in alpha; range 6.
const float PK_RGBM_RANGE = 6.0;
const float PK_RGBM_INV_MULT_STEP = 42.5;           // 255 / range
const float PK_RGBM_DECODE_SCALE = 9.22722029e-05;  // range / 65025, as the C++ float

float pk_clamp_in(float x, float hi) {
  float c = x > 0.0 ? x : 0.0;  // negatives and NaN -> 0
  return c < hi ? c : hi;
}

// The C++ encode() of rgbm.cpp on already clamped (and, for the gamma variant, square-rooted)
// channels; returns the codes (0..255) in rgb and the multiplier code in a.
vec4 pk_rgbm_codes(vec3 c) {
  precise float max_c = max(c.r, max(c.g, c.b));
  precise float scaled = max_c * PK_RGBM_INV_MULT_STEP;
  float m = clamp(ceil(scaled), 1.0, 255.0);
  // The smallest multiplier whose top code reaches max_c in the decoder's arithmetic.
  float lower = m - 1.0;
  precise float lower_top = 255.0 * (lower * PK_RGBM_DECODE_SCALE);
  if (lower >= 1.0 && lower_top >= max_c) m = lower;
  precise float mult = m * PK_RGBM_DECODE_SCALE;
  precise float previous_top = 255.0 * ((m - 1.0) * PK_RGBM_DECODE_SCALE);
  vec3 q;
  for (int i = 0; i < 3; ++i) {
    precise float quotient = c[i] / mult;
    float code = clamp(roundEven(quotient), 0.0, 255.0);
    // The largest channel must not decode below the previous multiplier's top (monotonic decode).
    precise float decoded = code * mult;
    if (c[i] == max_c && decoded < previous_top) code += 1.0;
    q[i] = code;
  }
  return vec4(q, m);
}

vec4 pk_encode_rgbm(vec3 rgb) {
  vec3 c = vec3(pk_clamp_in(rgb.r, PK_RGBM_RANGE), pk_clamp_in(rgb.g, PK_RGBM_RANGE), pk_clamp_in(rgb.b, PK_RGBM_RANGE));
  return pk_rgbm_codes(c) / 255.0;
}

vec4 pk_encode_rgbm_gamma(vec3 rgb) {
  const float hi = PK_RGBM_RANGE * PK_RGBM_RANGE;
  vec3 c = vec3(pk_clamp_in(rgb.r, hi), pk_clamp_in(rgb.g, hi), pk_clamp_in(rgb.b, hi));
  return pk_rgbm_codes(sqrt(c)) / 255.0;
}

// stored.rgb * 255 codes times the multiplier stored.a * 255 * range / 65025.
vec3 pk_decode_rgbm(vec4 stored) { return (stored.rgb * 255.0) * ((stored.a * 255.0) * PK_RGBM_DECODE_SCALE); }

vec3 pk_decode_rgbm_gamma(vec4 stored) {
  vec3 q = pk_decode_rgbm(stored);
  return q * q;
}

// ---- LogLuv and PS3Luv chroma (hdr/src/luv.h, logluv.cpp): CIE 1976 u'v' of linear Rec.709,
// quantised in a box anchored on the D65 white. The constants are the C++ LuvConstants, the
// float nearest to each double-precision value, written with 9 significant digits.
const vec3 PK_LUV_Y = vec3(0.212599993, 0.715200007, 0.0722000003);  // Y
const vec3 PK_LUV_U = vec3(1.64960003, 1.43040001, 0.722000003);     // 4X
const vec3 PK_LUV_V = vec3(1.91340005, 6.4368, 0.649800003);         // 9Y
const vec3 PK_LUV_D = vec3(3.65930009, 11.4432001, 4.11499977);      // X + 15Y + 3Z
const vec3 PK_LUV_R_FROM_XYZ = vec3(3.24062538, -1.53720796, -0.498628587);
const vec3 PK_LUV_G_FROM_XYZ = vec3(-0.968930721, 1.87575603, 0.0415175222);
const vec3 PK_LUV_B_FROM_XYZ = vec3(0.055710122, -0.204021052, 1.05699599);
const float PK_LUV_U0 = 0.120507173;
const float PK_LUV_V0 = 0.149989814;
const float PK_LUV_U_SCALE = 750.0;
const float PK_LUV_V_SCALE = 600.0;
const float PK_LUV_U_STEP = 0.00133333332;  // the float 1 / 750
const float PK_LUV_V_STEP = 0.00166666671;  // the float 1 / 600
const float PK_LUV_MAX_INPUT = 1180591620717411303424.0;  // 2^70
// The u and v codes of the D65 white, which black pixels store.
const vec2 PK_LUV_NEUTRAL_CHROMA = vec2(58.0, 191.0);

// (k[0] r + k[1] g) + k[2] b, in that order (luv.h's dot3).
float pk_luv_dot3(vec3 k, vec3 c) {
  precise float s = (k.x * c.r + k.y * c.g) + k.z * c.b;
  return s;
}

// Y, 4X, 9Y, X + 15Y + 3Z of the clamped colour.
vec4 pk_luv_sums(vec3 rgb) {
  vec3 c = vec3(pk_clamp_in(rgb.r, PK_LUV_MAX_INPUT), pk_clamp_in(rgb.g, PK_LUV_MAX_INPUT),
                pk_clamp_in(rgb.b, PK_LUV_MAX_INPUT));
  return vec4(pk_luv_dot3(PK_LUV_Y, c), pk_luv_dot3(PK_LUV_U, c), pk_luv_dot3(PK_LUV_V, c), pk_luv_dot3(PK_LUV_D, c));
}

// The u and v codes (0..255).
vec2 pk_luv_chroma_codes(vec4 s) {
  precise float u = s.y / s.w;
  precise float v = s.z / s.w;
  precise float uc = (u - PK_LUV_U0) * PK_LUV_U_SCALE;
  precise float vc = (v - PK_LUV_V0) * PK_LUV_V_SCALE;
  return clamp(roundEven(vec2(uc, vc)), 0.0, 255.0);
}

// Y and (u', v') -> linear RGB, negatives clamped to 0 (luv.h's rgb_from_y_uv).
vec3 pk_luv_rgb_from_y_uv(float y, float u, float v) {
  float a = y / (4.0 * v);
  vec3 xyz = vec3((9.0 * u) * a, y, ((12.0 - 3.0 * u) - 20.0 * v) * a);
  vec3 rgb = vec3(pk_luv_dot3(PK_LUV_R_FROM_XYZ, xyz), pk_luv_dot3(PK_LUV_G_FROM_XYZ, xyz),
                  pk_luv_dot3(PK_LUV_B_FROM_XYZ, xyz));
  return max(rgb, vec3(0.0));
}

// Stored u, v channels (code / 255) -> (u', v').
vec2 pk_luv_decode_chroma(vec2 stored) {
  return vec2((stored.x * 255.0) * PK_LUV_U_STEP + PK_LUV_U0, (stored.y * 255.0) * PK_LUV_V_STEP + PK_LUV_V0);
}

// The 16-bit luminance code as the two byte codes, high (stored in b) then low (in a).
vec2 pk_luv_luminance_bytes(float l) {
  float high = floor(l / 256.0);
  return vec2(high, l - 256.0 * high);
}

// ---- LogLuv (hdr/logluv.h): L = round(512 (log2 Y + 64)), high byte in b, low byte in a.
// log2 as the C++ computes it (luv.h's log2_split): exponent from the bits, then an odd series
// in t = (m - 1) / (m + 1) on [sqrt(1/2), sqrt(2)), not the driver's log2.
float pk_logluv_code(float y) {
  uint bits = floatBitsToUint(y);
  int e = int(bits >> 23) - 127;
  precise float m = uintBitsToFloat((bits & 0x7fffffu) | 0x3f800000u);
  if (m > 1.41421354) {
    m = m * 0.5;
    e += 1;
  }
  precise float t = (m - 1.0) / (m + 1.0);
  precise float t2 = t * t;
  precise float p =
      t * (2.88539004 + t2 * (0.961796701 + t2 * (0.577078044 + t2 * (0.412198573 + t2 * 0.3205989))));
  precise float p512 = p * 512.0;
  int l = (e + 64) * 512 + int(roundEven(p512));
  return float(clamp(l, 0, 65535));
}

vec4 pk_encode_logluv(vec3 rgb) {
  vec4 s = pk_luv_sums(rgb);
  float l = pk_logluv_code(s.x);
  vec2 chroma = l == 0.0 ? PK_LUV_NEUTRAL_CHROMA : pk_luv_chroma_codes(s);
  return vec4(chroma, pk_luv_luminance_bytes(l)) / 255.0;
}

vec3 pk_decode_logluv(vec4 stored) {
  float l = dot(stored.ba, vec2(65280.0, 255.0));
  if (l < 0.5) return vec3(0.0);  // L = 0 is black
  vec2 uv = pk_luv_decode_chroma(stored.rg);
  return pk_luv_rgb_from_y_uv(exp2(l / 512.0 - 64.0), uv.x, uv.y);
}

// ---- PS3Luv (hdr/ps3luv.h): L = round(8192 sqrt(Y)), the same layout and chroma as LogLuv.
vec4 pk_encode_ps3luv(vec3 rgb) {
  vec4 s = pk_luv_sums(rgb);
  float root = min(sqrt(s.x), 8.0);
  precise float scaled = root * 8192.0;
  float l = clamp(roundEven(scaled), 0.0, 65535.0);
  vec2 chroma = l == 0.0 ? PK_LUV_NEUTRAL_CHROMA : pk_luv_chroma_codes(s);
  return vec4(chroma, pk_luv_luminance_bytes(l)) / 255.0;
}

vec3 pk_decode_ps3luv(vec4 stored) {
  float l = dot(stored.ba, vec2(65280.0, 255.0));
  if (l < 0.5) return vec3(0.0);
  float root = l * (1.0 / 8192.0);
  vec2 uv = pk_luv_decode_chroma(stored.rg);
  return pk_luv_rgb_from_y_uv(root * root, uv.x, uv.y);
}

// ---- 7e3 (hdr/7e3.h) in an RGB10_A2 target: each 10-bit UNORM channel holds a 7e3 code
// (exponent in bits 7-9, bias 3; mantissa in bits 0-6), alpha 2 bits (written as 3, opaque).
float pk_encode_7e3_channel(float x) {
  uint bits = floatBitsToUint(x);
  if ((bits & 0x80000000u) != 0u) return 0.0;  // negatives, -0, -Inf, -NaN
  if (!(x <= 31.875)) return 1023.0;           // above the range, +Inf, +NaN (as the C++)
  // Below 0.25 the step is 2^-9 (x * 512 is exact); above, drop 16 of float's mantissa bits
  // rounding to even, with the exponent rebased from 127 to 3.
  if (x < 0.25) return roundEven(x * 512.0);
  uint rounded = bits + 0x7fffu + ((bits >> 16) & 1u);
  return float((rounded - (124u << 23)) >> 16);
}

vec4 pk_encode_7e3(vec3 rgb) {
  vec3 codes = vec3(pk_encode_7e3_channel(rgb.r), pk_encode_7e3_channel(rgb.g), pk_encode_7e3_channel(rgb.b));
  return vec4(codes / 1023.0, 1.0);
}

// A code c (continuous: a filtered or blended value lands between codes) -> value, linear
// within each exponent, which is what the 7e3 code is.
float pk_decode_7e3_code(float c) {
  float e = floor(c / 128.0);
  float f = c - 128.0 * e;
  return e < 1.0 ? c * (1.0 / 512.0) : (1.0 + f / 128.0) * exp2(e - 3.0);
}

vec3 pk_decode_7e3(vec4 stored) {
  vec3 c = stored.rgb * 1023.0;
  return vec3(pk_decode_7e3_code(c.r), pk_decode_7e3_code(c.g), pk_decode_7e3_code(c.b));
}

// ---- sRGB8 (hdr/srgb.h) with the transfer in the shader, for a UNORM RGBA8 target.
float pk_linear_to_srgb(float x) {
  float c = clamp(x > 0.0 ? x : 0.0, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}
float pk_srgb_to_linear(float v) { return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4); }

vec4 pk_encode_srgb8(vec3 rgb) {
  return vec4(pk_linear_to_srgb(rgb.r), pk_linear_to_srgb(rgb.g), pk_linear_to_srgb(rgb.b), 1.0);
}
vec3 pk_decode_srgb8(vec4 stored) {
  return vec3(pk_srgb_to_linear(stored.r), pk_srgb_to_linear(stored.g), pk_srgb_to_linear(stored.b));
}

// ---- One entry point keyed by the target's encoding (PK_TARGET_*, hdr_target.h; the C++ side
// is probekit::render::HdrTarget::shader_id). An unknown number passes colour through.
vec4 pk_encode_target(vec3 rgb, int format) {
  switch (format) {
    case PK_TARGET_SRGB8: return vec4(clamp(rgb, 0.0, 1.0), 1.0);  // sRGB target: the hardware encodes
    case PK_TARGET_RGBM: return pk_encode_rgbm(rgb);
    case PK_TARGET_RGBM_GAMMA: return pk_encode_rgbm_gamma(rgb);
    case PK_TARGET_LOGLUV: return pk_encode_logluv(rgb);
    case PK_TARGET_PS3LUV: return pk_encode_ps3luv(rgb);
    case PK_TARGET_7E3: return pk_encode_7e3(rgb);
    default: return vec4(rgb, 1.0);  // R11G11B10F, RGBA16F: the hardware converts
  }
}

vec3 pk_decode_target(vec4 stored, int format) {
  switch (format) {
    case PK_TARGET_RGBM: return pk_decode_rgbm(stored);
    case PK_TARGET_RGBM_GAMMA: return pk_decode_rgbm_gamma(stored);
    case PK_TARGET_LOGLUV: return pk_decode_logluv(stored);
    case PK_TARGET_PS3LUV: return pk_decode_ps3luv(stored);
    case PK_TARGET_7E3: return pk_decode_7e3(stored);
    default: return stored.rgb;  // sRGB (decoded by the sampler), R11G11B10F, RGBA16F
  }
}
