// GLSL twin of hdr/include/probekit/hdr/tonemap.h: the same operators, in the same order and
// with the same constants, so that the tone-mapping pass and `tonemap()` in C++ agree. The C++
// evaluates Hable's curve in double; here it is float (the GL test states the difference).
// Operator numbers are probekit::ToneOperator's values.
#define PK_TONE_CLAMP 0
#define PK_TONE_REINHARD 1
#define PK_TONE_REINHARD_WHITE 2
#define PK_TONE_HABLE 3
#define PK_TONE_ACES_NARKOWICZ 4
#define PK_TONE_ACES_HILL 5

float pk_sanitize(float x) { return x > 0.0 ? x : 0.0; }  // negatives and NaN -> 0
float pk_saturate(float x) {
  float c = x > 0.0 ? x : 0.0;
  return c < 1.0 ? c : 1.0;
}

float pk_reinhard(float x) {
  float c = pk_sanitize(x);
  return isinf(c) ? 1.0 : c / (1.0 + c);
}

float pk_reinhard_white(float x, float white) {
  float c = pk_sanitize(x);
  if (c >= white) return 1.0;
  return pk_saturate(c * (1.0 + c / (white * white)) / (1.0 + c));
}

float pk_hable_partial(float x, vec4 abcd, vec4 efw) {
  float a = abcd.x, b = abcd.y, c = abcd.z, d = abcd.w, e = efw.x, f = efw.y;
  return (x * (a * x + c * b) + d * e) / (x * (a * x + b) + d * f) - e / f;
}

float pk_hable(float x, vec4 abcd, vec4 efw) {
  float c = pk_sanitize(x);
  if (isinf(c)) return 1.0;
  return pk_saturate(pk_hable_partial(c, abcd, efw) / pk_hable_partial(efw.z, abcd, efw));
}

float pk_aces_narkowicz(float x) {
  float c = pk_sanitize(x);
  if (isinf(c)) return 1.0;
  return pk_saturate(c * (2.51 * c + 0.03) / (c * (2.43 * c + 0.59) + 0.14));
}

float pk_rrt_odt_fit(float v) {
  float a = v * (v + 0.0245786) - 0.000090537;
  float b = v * (0.983729 * v + 0.4329510) + 0.238081;
  return a / b;
}

// Stephen Hill's fit: input matrix, the RRT+ODT rational fit, output matrix (rows as in C++).
vec3 pk_aces_hill(vec3 rgb) {
  vec3 c = vec3(pk_sanitize(rgb.r), pk_sanitize(rgb.g), pk_sanitize(rgb.b));
  if (any(isinf(c))) return vec3(1.0);
  vec3 v = vec3(dot(vec3(0.59719, 0.35458, 0.04823), c), dot(vec3(0.07600, 0.90834, 0.01566), c),
                dot(vec3(0.02840, 0.13383, 0.83777), c));
  v = vec3(pk_rrt_odt_fit(v.x), pk_rrt_odt_fit(v.y), pk_rrt_odt_fit(v.z));
  return vec3(pk_saturate(dot(vec3(1.60475, -0.53108, -0.07367), v)),
              pk_saturate(dot(vec3(-0.10208, 1.10813, -0.00605), v)),
              pk_saturate(dot(vec3(-0.00327, -0.07276, 1.07602), v)));
}

// tonemap(rgb, settings) of tonemap.h on an already exposed colour.
vec3 pk_tonemap(vec3 rgb, int op, float white, vec4 abcd, vec4 efw) {
  switch (op) {
    case PK_TONE_CLAMP: return vec3(pk_saturate(rgb.r), pk_saturate(rgb.g), pk_saturate(rgb.b));
    case PK_TONE_REINHARD: return vec3(pk_reinhard(rgb.r), pk_reinhard(rgb.g), pk_reinhard(rgb.b));
    case PK_TONE_REINHARD_WHITE:
      return vec3(pk_reinhard_white(rgb.r, white), pk_reinhard_white(rgb.g, white), pk_reinhard_white(rgb.b, white));
    case PK_TONE_HABLE:
      return vec3(pk_hable(rgb.r, abcd, efw), pk_hable(rgb.g, abcd, efw), pk_hable(rgb.b, abcd, efw));
    case PK_TONE_ACES_NARKOWICZ:
      return vec3(pk_aces_narkowicz(rgb.r), pk_aces_narkowicz(rgb.g), pk_aces_narkowicz(rgb.b));
    case PK_TONE_ACES_HILL: return pk_aces_hill(rgb);
  }
  return vec3(0.0);
}
