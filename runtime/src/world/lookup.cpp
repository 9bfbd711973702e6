// The world lookup: trilinear probe interpolation with validity renormalisation, priority
// layering of overlapping volumes, overrides and environment-map blending (the rule is stated in
// world/lookup.h and argued in docs/probe-world.md).
#include "probekit/runtime/world/lookup.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <memory>
#include <numeric>
#include <type_traits>

#include "lookup_kernels.h"
#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/compiler.h"
#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/sh/storage.h"
#include "probekit/runtime/world/overrides.h"

#if defined(PROBEKIT_HAVE_SSE2)
#include <emmintrin.h>
#endif

namespace probekit {

// Per-volume data prepared for the lookup: the plain struct the kernels read
// (runtime/src/world/lookup_kernels.h).
struct WorldLookup::Prepared : detail::LookupVolume {};

namespace {

using Prepared = WorldLookup::Prepared;

// One volume's part in a layer: the 8 probes around the point and their trilinear weights
// (times validity: an invalid probe's weight is 0), and the factor k that turns them into the
// volume's contribution (k = w / V, so sum_c k corner[c] = w).
struct Hit {
  // No member initialisers: a lookup keeps a layer's worth of these on the stack and fills
  // only what it uses.
  alignas(16) float corner[8];   // corner c = (c & 1, c >> 1 & 1, c >> 2 & 1)
  const float* base;             // first float of the probe at the cell's low corner
  const std::uint32_t* offsets;  // the volume's 8 corner offsets from base, in floats
  float k;
  std::uint32_t volume;
  float fade;
  float validity;
  float weight;
};

// The 27 floats of a probe (RadianceSh is exactly 27 contiguous floats, sh/types.h).
inline const float* floats(const RadianceSh* sh) { return sh->ch[0].c.data(); }
inline float* floats(RadianceSh* sh) { return sh->ch[0].c.data(); }

// acc[i] += sum_c w[c] base[offsets[c] + i] (or = when init: acc is then not read), portable
// (SSE2 on x86-64, scalar elsewhere).
void accumulate_corners_portable(float* acc, const float* base, const std::uint32_t* offsets, const float* w,
                                 bool init) {
#if defined(PROBEKIT_HAVE_SSE2)
  __m128 a[6];
  for (int j = 0; j < 6; ++j) a[j] = init ? _mm_setzero_ps() : _mm_load_ps(acc + 4 * j);
  __m128 tail = init ? _mm_setzero_ps() : _mm_load_ps(acc + 24);
  for (int c = 0; c < 8; ++c) {
    const float* p = base + offsets[c];
    const __m128 wc = _mm_set1_ps(w[c]);
    for (int j = 0; j < 6; ++j) a[j] = _mm_add_ps(a[j], _mm_mul_ps(wc, _mm_loadu_ps(p + 4 * j)));
    // Floats 24..26: load 23..26 (inside the probe) and shift one lane down, zero on top.
    tail =
        _mm_add_ps(tail, _mm_mul_ps(wc, _mm_castsi128_ps(_mm_srli_si128(_mm_castps_si128(_mm_loadu_ps(p + 23)), 4))));
  }
  for (int j = 0; j < 6; ++j) _mm_store_ps(acc + 4 * j, a[j]);
  _mm_store_ps(acc + 24, tail);
#else
  if (init) std::fill(acc, acc + 32, 0.0f);
  for (int c = 0; c < 8; ++c) {
    for (int i = 0; i < 27; ++i) acc[i] += w[c] * base[offsets[c] + static_cast<std::uint32_t>(i)];
  }
#endif
}

using AccumulateKernel = void (*)(float*, const float*, const std::uint32_t*, const float*, bool);

// The kernel of a lookup built with (use_avx2) or without the AVX2 kernels (chosen when the
// lookup is built, from kernel_features(), so tests can build one of each in one process).
inline AccumulateKernel accumulate_kernel(bool use_avx2) {
#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
  if (use_avx2) return &detail::accumulate_corners_avx2;
#else
  (void)use_avx2;
#endif
  return &accumulate_corners_portable;
}

// acc += s * k * sum_c corner[c] * probe_c over all 27 coefficients (acc = ... when init).
inline void accumulate(float* acc, const Hit& h, float s, AccumulateKernel kernel, bool init) {
  alignas(16) float w[8];
  const float f = s * h.k;
#if defined(PROBEKIT_HAVE_SSE2)
  const __m128 fv = _mm_set1_ps(f);
  _mm_store_ps(w, _mm_mul_ps(_mm_load_ps(h.corner), fv));
  _mm_store_ps(w + 4, _mm_mul_ps(_mm_load_ps(h.corner + 4), fv));
#else
  for (int c = 0; c < 8; ++c) w[c] = h.corner[c] * f;
#endif
  kernel(acc, h.base, h.offsets, w, init);
}

// acc[i] += s * sh[i] for the 27 coefficients (acc: 32 floats, 16-byte aligned); with init,
// acc = s * sh (entries 27..31 zero) and acc is not read.
inline void add_scaled(float* acc, const RadianceSh& sh, float s, bool init = false) {
  if (init) {
    const float* q = floats(&sh);
    for (int i = 0; i < 27; ++i) acc[i] = s * q[i];
    for (int i = 27; i < 32; ++i) acc[i] = 0.0f;
    return;
  }
  const float* p = floats(&sh);
#if defined(PROBEKIT_HAVE_SSE2)
  const __m128 sv = _mm_set1_ps(s);
  for (int j = 0; j < 6; ++j)
    _mm_store_ps(acc + 4 * j, _mm_add_ps(_mm_load_ps(acc + 4 * j), _mm_mul_ps(sv, _mm_loadu_ps(p + 4 * j))));
  for (int i = 24; i < 27; ++i) acc[i] += s * p[i];
#else
  for (std::size_t i = 0; i < 27; ++i) acc[i] += s * p[i];
#endif
}

// The first 27 floats as a RadianceSh, built without first zeroing one (bit_cast, not a
// default-constructed RadianceSh that is then overwritten).
inline RadianceSh to_sh(const float* acc) {
  static_assert(sizeof(RadianceSh) == 27 * sizeof(float) && std::is_trivially_copyable_v<RadianceSh>,
                "RadianceSh is 27 contiguous floats");
  std::array<float, 27> a;
  std::memcpy(a.data(), acc, sizeof a);
  return std::bit_cast<RadianceSh>(a);
}

// Where p lies in a volume: unit coordinates u (lanes x, y, z) and the fade weight
// f = prod_a smoothstep((1 - |u_a|) h_a / fade_a), the same function as volume_fade_weight.
struct Located {
  alignas(16) float u[4];
  float fade;
};

// False when p is not strictly inside the box (also for NaN) or the fade is 0.
inline bool locate(const Prepared& v, const Vec3& p, Located& out) {
#if defined(PROBEKIT_HAVE_SSE2)
  const __m128 u = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_load_ps(v.col[0]), _mm_set1_ps(p.x)),
                                         _mm_mul_ps(_mm_load_ps(v.col[1]), _mm_set1_ps(p.y))),
                              _mm_add_ps(_mm_mul_ps(_mm_load_ps(v.col[2]), _mm_set1_ps(p.z)), _mm_load_ps(v.col[3])));
  const __m128 one = _mm_set1_ps(1.0f);
  const __m128 a = _mm_andnot_ps(_mm_set1_ps(-0.0f), u);
  if (_mm_movemask_ps(_mm_cmplt_ps(a, one)) != 0xf) return false;  // NaN compares false
  // smoothstep(t) = t^2 (3 - 2t), t clamped to [0, 1]; the pad lane gives 1.
  const __m128 t =
      _mm_min_ps(_mm_max_ps(_mm_mul_ps(_mm_sub_ps(one, a), _mm_load_ps(v.fade_scale)), _mm_setzero_ps()), one);
  const __m128 s = _mm_mul_ps(_mm_mul_ps(t, t), _mm_sub_ps(_mm_set1_ps(3.0f), _mm_add_ps(t, t)));
  const __m128 s2 = _mm_mul_ps(s, _mm_shuffle_ps(s, s, _MM_SHUFFLE(2, 3, 0, 1)));  // (s0 s1, s0 s1, s2 s3, s2 s3)
  const __m128 s4 = _mm_mul_ss(s2, _mm_movehl_ps(s2, s2));                         // s0 s1 s2 s3
  out.fade = _mm_cvtss_f32(s4);
  _mm_store_ps(out.u, u);
#else
  float ua[3];
  for (int a = 0; a < 3; ++a) ua[a] = v.col[0][a] * p.x + v.col[1][a] * p.y + v.col[2][a] * p.z + v.col[3][a];
  float fade = 1.0f;
  for (int a = 0; a < 3; ++a) {
    const float abs_u = std::fabs(ua[a]);
    if (!(abs_u < 1.0f)) return false;
    fade *= fade_curve((1.0f - abs_u) * v.fade_scale[a]);
    out.u[a] = ua[a];
  }
  out.fade = fade;
#endif
  return out.fade > 0.0f;
}

// Corner c's visibility of the point (world/visibility.h) scales its weight; the volume's weight w
// stays what validity gives it, and only the renormalisation (k) changes. A point that no
// corner sees (inside a wall) keeps the weights validity alone gives.
static_assert(detail::kVisibilityBandForKernels == kVisibilityBand, "the kernels' band is visibility.h's");

inline void hide_occluded_corners(const Prepared& v, std::size_t base, const float* frac, const float* u, bool avx2,
                                  Hit& h) {
  alignas(32) float dx[8], dy[8], dz[8], visible[8];
  alignas(32) std::uint32_t words[8];
  for (int c = 0; c < 8; ++c) {
    dx[c] = (frac[0] - static_cast<float>(c & 1)) * v.spacing[0] + u[0] * v.single_h[0];
    dy[c] = (frac[1] - static_cast<float>((c >> 1) & 1)) * v.spacing[1] + u[1] * v.single_h[1];
    dz[c] = (frac[2] - static_cast<float>((c >> 2) & 1)) * v.spacing[2] + u[2] * v.single_h[2];
    // The octant facing the cell; on an axis of one slice the point may lie on either side.
    int octant = 0;
    for (int a = 0; a < 3; ++a) {
      const bool positive = v.single_h[a] > 0.0f ? u[a] >= 0.0f : ((c >> a) & 1) == 0;
      octant |= positive ? 1 << a : 0;
    }
    const std::size_t probe = base + h.offsets[c] / 27u;
    std::memcpy(&words[c], v.visibility + (probe * kOctantsPerProbe + static_cast<std::size_t>(octant)) * 4, 4);
  }
#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
  if (avx2) {
    detail::corner_visibility_avx2(words, dx, dy, dz, v.cell_diagonal, visible);
  } else
#endif
  {
    (void)avx2;
    for (int c = 0; c < 8; ++c) visible[c] = occluder_visibility(words[c], {dx[c], dy[c], dz[c]}, v.cell_diagonal);
  }
  float hidden[8];
  float sum = 0.0f;
  for (int c = 0; c < 8; ++c) {
    hidden[c] = h.corner[c] * visible[c];
    sum += hidden[c];
  }
  if (!(sum > 0.0f)) return;
  std::memcpy(h.corner, hidden, sizeof(hidden));
  h.k = h.weight / sum;
}

// Fills the 8 probes, their trilinear weights, V, w and k for a located point.
inline void interpolate(const Prepared& v, const Located& loc, float inv_validity_fade, const std::uint8_t* cell_valid,
                        bool avx2, Hit& h) {
  std::uint32_t cell[3];
  alignas(16) float frac[4];
#if defined(PROBEKIT_HAVE_SSE2)
  const __m128 g =
      _mm_min_ps(_mm_max_ps(_mm_mul_ps(_mm_add_ps(_mm_load_ps(loc.u), _mm_set1_ps(1.0f)), _mm_load_ps(v.grid_scale)),
                            _mm_setzero_ps()),
                 _mm_load_ps(v.grid_top));
  // g >= 0, so truncation is floor; the last cell's first probe is n - 2.
  const __m128 i = _mm_min_ps(_mm_cvtepi32_ps(_mm_cvttps_epi32(g)), _mm_load_ps(v.max_cell));
  const __m128 f = _mm_sub_ps(g, i);
  _mm_store_ps(frac, f);
  const __m128i ii = _mm_cvttps_epi32(i);
  cell[0] = static_cast<std::uint32_t>(_mm_cvtsi128_si32(ii));
  cell[1] = static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_shuffle_epi32(ii, _MM_SHUFFLE(1, 1, 1, 1))));
  cell[2] = static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_shuffle_epi32(ii, _MM_SHUFFLE(2, 2, 2, 2))));
  // Weights: (1 - f, f) per axis, multiplied out to the 8 corners.
  const __m128 q = _mm_unpacklo_ps(_mm_sub_ps(_mm_set1_ps(1.0f), f), f);  // (1-fx, fx, 1-fy, fy)
  const __m128 r = _mm_unpackhi_ps(_mm_sub_ps(_mm_set1_ps(1.0f), f), f);  // (1-fz, fz, ., .)
  const __m128 wxy = _mm_mul_ps(_mm_movelh_ps(q, q), _mm_shuffle_ps(q, q, _MM_SHUFFLE(3, 3, 2, 2)));
  _mm_store_ps(h.corner, _mm_mul_ps(wxy, _mm_shuffle_ps(r, r, _MM_SHUFFLE(0, 0, 0, 0))));
  _mm_store_ps(h.corner + 4, _mm_mul_ps(wxy, _mm_shuffle_ps(r, r, _MM_SHUFFLE(1, 1, 1, 1))));
#else
  float* f = frac;
  for (int a = 0; a < 3; ++a) {
    const float g = std::min(std::max((loc.u[a] + 1.0f) * v.grid_scale[a], 0.0f), v.grid_top[a]);
    const float i = std::min(std::trunc(g), v.max_cell[a]);
    cell[a] = static_cast<std::uint32_t>(i);
    f[a] = g - i;
  }
  for (int c = 0; c < 8; ++c) {
    h.corner[c] = ((c & 1) ? f[0] : 1.0f - f[0]) * ((c & 2) ? f[1] : 1.0f - f[1]) * ((c & 4) ? f[2] : 1.0f - f[2]);
  }
#endif
  // Probe (i, j, k) is at i + n_x (j + n_y k); on an axis of density 1 the index and step are 0.
  const std::size_t base = cell[0] + std::size_t{cell[1]} * v.step[1] + std::size_t{cell[2]} * v.step[2];
  h.base = v.probes + base * 27;
  h.offsets = v.corner_offset;
  h.fade = loc.fade;
  // One byte tells which of the cell's 8 probes are valid; a cell with all 8 valid needs no
  // renormalisation (V = 1 exactly, not the rounded sum of the weights).
  const unsigned mask = v.all_valid ? 0xffu : cell_valid[v.cell_valid_offset + base];
  if (mask == 0xffu) {
    h.validity = 1.0f;
    h.weight = loc.fade;
    h.k = loc.fade;
  } else {
    float sum = 0.0f;
    for (int c = 0; c < 8; ++c) {
      h.corner[c] = (mask >> c) & 1u ? h.corner[c] : 0.0f;
      sum += h.corner[c];
    }
    h.validity = sum;
    if (!(sum > 0.0f)) {
      h.weight = 0.0f;
      h.k = 0.0f;
      return;
    }
    h.weight = loc.fade * std::min(1.0f, sum * inv_validity_fade);
    h.k = h.weight / sum;
  }
  if (v.has_visibility && v.cell_occluded[base] != 0) hide_occluded_corners(v, base, frac, loc.u, avx2, h);
}

// A small table of environment-map weights: at most kScratch distinct maps at one point.
struct EnvScratch {
  static constexpr std::size_t kScratch = 16;
  struct Entry {
    std::int32_t map;
    float weight;
  };
  Entry e[kScratch];  // the first n are in use (left uninitialised: only they are read)
  std::size_t n = 0;
  void add(std::int32_t map, float w) {
    if (!(w > 0.0f)) return;
    for (std::size_t k = 0; k < n; ++k) {
      if (e[k].map == map) {
        e[k].weight += w;
        return;
      }
    }
    if (n < kScratch) e[n++] = {map, w};  // beyond 16 maps at one point: dropped, renormalised below
  }
  EnvBlend finish() {
    // Heaviest first, ties by map index: a strict total order (maps are distinct), so any
    // correct sort gives this order. Insertion sort: n is 1 to 3 at almost every point, where
    // std::sort's set-up cost more than the sort (docs/benchmarks.md, "Probe world").
    for (std::size_t i = 1; i < n; ++i) {
      const Entry x = e[i];
      std::size_t j = i;
      for (; j > 0 && (e[j - 1].weight != x.weight ? e[j - 1].weight < x.weight : e[j - 1].map > x.map); --j)
        e[j] = e[j - 1];
      e[j] = x;
    }
    EnvBlend out;
    out.count = static_cast<std::uint32_t>(std::min<std::size_t>(n, kMaxEnvBlend));
    float sum = 0.0f;
    for (std::uint32_t k = 0; k < out.count; ++k) sum += e[k].weight;
    for (std::uint32_t k = 0; k < out.count; ++k) out.maps[k] = {e[k].map, e[k].weight / sum};
    return out;
  }
};

struct NoRecord {
  static constexpr bool kEnabled = false;
};

struct Recorder {
  static constexpr bool kEnabled = true;
  std::vector<VolumeContribution>* out = nullptr;
  std::size_t layer_begin = 0;
  void volume(const Hit& h) { out->push_back({h.volume, h.fade, h.validity, h.weight, 0.0f, 0.0f}); }
  void begin_layer() { layer_begin = out->size(); }
  void layer_light(float scale) {
    for (std::size_t k = layer_begin; k < out->size(); ++k) (*out)[k].effective = scale * (*out)[k].weight;
  }
  void layer_env(std::uint32_t volume, float share) {
    for (std::size_t k = layer_begin; k < out->size(); ++k)
      if ((*out)[k].volume == volume) (*out)[k].environment = share;
  }
};

}  // namespace

struct WorldLookupImpl {
  // The whole rule of world/lookup.h over a candidate list in lookup order.
  template <bool kEnv, class Rec>
  static void run(const WorldLookup& lk, std::span<const std::uint32_t> candidates, const Vec3& p, float* probes_acc,
                  float* override_acc, bool& any_override, EnvBlend* env, float& global_weight, Rec& rec) {
    float transmit = 1.0f;      // lighting weight not yet covered by the layers above
    bool acc_ready = false;     // probes_acc holds a sum (it starts undefined: no zeroing pass)
    float env_transmit = 1.0f;  // the same for the environment-map layering
    std::array<Hit, kMaxVolumesPerLayer> layer;
    std::size_t layer_size = 0;
    float layer_sum = 0.0f;
    std::array<std::uint32_t, kMaxVolumesPerLayer> env_volume;  // the first env_size are in use
    std::array<std::int32_t, kMaxVolumesPerLayer> env_map;
    std::array<float, kMaxVolumesPerLayer> env_fade;
    std::size_t env_size = 0;
    float env_sum = 0.0f;
    EnvScratch scratch;

    auto flush = [&]() {
      if (layer_sum > 0.0f) {
        // One volume alone (w <= 1): cover = w, and transmit * w / w is transmit, taken exactly.
        const float cover = std::min(1.0f, layer_sum);
        const float scale = layer_size == 1 ? transmit : transmit * cover / layer_sum;
        if constexpr (Rec::kEnabled) rec.layer_light(scale);
        if (scale > 0.0f) {
          const AccumulateKernel kernel = accumulate_kernel(lk.use_avx2_);
          for (std::size_t k = 0; k < layer_size; ++k) {
            accumulate(probes_acc, layer[k], scale, kernel, !acc_ready);
            acc_ready = true;
          }
        }
        transmit *= 1.0f - cover;
      }
      if constexpr (kEnv) {
        if (env_sum > 0.0f) {
          const float cover = std::min(1.0f, env_sum);
          const float scale = env_transmit * cover / env_sum;
          for (std::size_t k = 0; k < env_size; ++k) {
            scratch.add(env_map[k], scale * env_fade[k]);
            if constexpr (Rec::kEnabled) rec.layer_env(env_volume[k], scale * env_fade[k]);
          }
          env_transmit *= 1.0f - cover;
        }
      }
      layer_size = 0;
      layer_sum = 0.0f;
      env_size = 0;
      env_sum = 0.0f;
      if constexpr (Rec::kEnabled) rec.begin_layer();
    };

    std::int32_t layer_priority = 0;
    bool layer_open = false;
    const auto& prepared = lk.prepared_;
    for (const std::uint32_t vi : candidates) {
      const Prepared& v = prepared[vi];
      if (layer_open && v.priority != layer_priority) {
        flush();
        layer_open = false;
      }
      const bool need_light = Rec::kEnabled || transmit > 0.0f;
      const bool need_env = kEnv && env_transmit > 0.0f && v.environment_map != kNoEnvironmentMap;
      if (!need_light && !need_env && !v.has_overrides) {
        if (!lk.any_overrides_ && !(kEnv && env_transmit > 0.0f)) break;  // nothing below can matter
        continue;
      }
      Located loc{};
      if (!locate(v, p, loc)) continue;
      const float fade = loc.fade;
      if (!layer_open) {
        layer_open = true;
        layer_priority = v.priority;
      }
      if (v.has_overrides) {
        if (!any_override) {
          // Zeroed on first use: most lookups meet no override and skip this.
          std::fill(override_acc, override_acc + 27, 0.0f);
          any_override = true;
        }
        add_scaled(override_acc, lk.constant_overrides_[vi], fade);
        if (v.has_area_lights) add_scaled(override_acc, area_override_sh(*lk.overrides_[vi], p), fade);
      }
      if (need_env && env_size < kMaxVolumesPerLayer) {
        env_volume[env_size] = vi;
        env_map[env_size] = v.environment_map;
        env_fade[env_size] = fade;
        ++env_size;
        env_sum += fade;
      }
      if (need_light && layer_size < kMaxVolumesPerLayer) {
        Hit& h = layer[layer_size];
        interpolate(v, loc, lk.inv_validity_fade_, lk.cell_valid_.data(), lk.use_avx2_, h);
        h.volume = vi;
        if constexpr (Rec::kEnabled) rec.volume(h);
        if (h.weight > 0.0f) {
          layer_sum += h.weight;
          ++layer_size;
        }
      }
    }
    flush();
    global_weight = transmit;
    // Added also with weight 0 (x + 0 g = x, the probes being finite), so the fast passes add it
    // without a branch that depends on the fade and still give these bits.
    add_scaled(probes_acc, lk.global_probe_, transmit, !acc_ready);
    if constexpr (kEnv) {
      scratch.add(lk.global_environment_map_, env_transmit);
      *env = scratch.finish();
    }
  }

  // A point outside every volume: run() adds the global probe with transmit 1 into an empty
  // accumulator (1 * g, i.e. g), and the global map takes the whole environment weight.
  template <bool kEnv>
  static void global_only(const WorldLookup& lk, float* out, EnvBlend* env) {
    std::memcpy(out, floats(&lk.global_probe_), 27 * sizeof(float));
    if constexpr (kEnv) {
      *env = EnvBlend{};
      env->count = 1;
      env->maps[0] = {lk.global_environment_map_, 1.0f};
    }
  }

  // The common cases in few instructions, for worlds without overrides: p outside every volume
  // (the global probe), or p in exactly one volume that matters (in its fade region or not,
  // with or without invalid probes), i.e. no other volume of its priority contains p and either
  // it covers p fully (weight 1 and, for the environment, a map of its own) or no volume
  // beneath it contains p. The result is computed by exactly the operations run() does for
  // that case (a layer of one volume: scale = transmit = 1, then the global probe with weight
  // 1 - w), so both paths give the same bits; out gets the 27 floats directly (no accumulator
  // copy). False: use run().
  template <bool kEnv>
  static bool fast_path(const WorldLookup& lk, std::span<const std::uint32_t> candidates, const Vec3& p, float* out,
                        EnvBlend* env) {
    if (lk.any_overrides_) return false;
    const auto& prepared = lk.prepared_;

    const std::size_t n = candidates.size();
    std::size_t i = 0;
    Located loc;  // filled by locate() before use
    for (; i < n; ++i) {
      if (locate(prepared[candidates[i]], p, loc)) break;
    }
    if (i == n) {
      global_only<kEnv>(lk, out, env);
      return true;
    }
    const Prepared& v = prepared[candidates[i]];
    Hit h;
    interpolate(v, loc, lk.inv_validity_fade_, lk.cell_valid_.data(), lk.use_avx2_, h);
    if (!(h.weight > 0.0f)) return false;  // all 8 probes invalid: what lies beneath shows through
    const bool has_map = v.environment_map != kNoEnvironmentMap;
    const bool covers = h.weight == 1.0f && (!kEnv || has_map);
    for (std::size_t j = i + 1; j < n; ++j) {
      const Prepared& o = prepared[candidates[j]];
      // Lower priorities (the list is sorted) are hidden under a volume that covers fully.
      if (covers && o.priority != v.priority) break;
      Located other;
      if (locate(o, p, other)) return false;  // a layer of two, or something showing through: run()
    }
    // run()'s flush of a one-volume layer: scale = transmit = 1, transmit then 1 - min(1, w).
    const float global_scale = 1.0f - std::min(1.0f, h.weight);
    // (With the AVX2 kernels the top-layer pass takes every point this accepts before it is
    // asked, so this sum is in practice the portable one; the lookup's own kernel keeps the bits
    // right either way.)
    alignas(32) float acc[32];
    accumulate(acc, h, 1.0f, accumulate_kernel(lk.use_avx2_), true);
    add_scaled(acc, lk.global_probe_, global_scale);
    std::memcpy(out, acc, 27 * sizeof(float));
    if constexpr (kEnv) one_volume_env(lk, v.environment_map, loc.fade, env);
    return true;
  }

#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
  // run()'s environment layering for a top layer found by find_layer_avx2: the fades of its
  // mapped volumes, in lookup order, normalised where they sum past one, then the global map
  // with the rest.
  PROBEKIT_FORCEINLINE static void layer_env(const WorldLookup& lk, const detail::LayerHit& hit, EnvBlend* env) {
    if (hit.count == 1) {
      one_volume_env(lk, lk.prepared_[hit.volume[0]].environment_map, hit.fade[0], env);
      return;
    }
    float env_sum = 0.0f;
    for (std::uint32_t k = 0; k < hit.count; ++k) {
      if (lk.prepared_[hit.volume[k]].environment_map != kNoEnvironmentMap) env_sum += hit.fade[k];
    }
    EnvScratch scratch;
    float env_transmit = 1.0f;
    if (env_sum > 0.0f) {
      const float cover = std::min(1.0f, env_sum);
      const float scale = env_transmit * cover / env_sum;
      for (std::uint32_t k = 0; k < hit.count; ++k) {
        const std::int32_t map = lk.prepared_[hit.volume[k]].environment_map;
        if (map != kNoEnvironmentMap) scratch.add(map, scale * hit.fade[k]);
      }
      env_transmit *= 1.0f - cover;
    }
    scratch.add(lk.global_environment_map_, env_transmit);
    *env = scratch.finish();
  }
#endif

  // run()'s environment layering for two layers of one volume each, a (map_a, possibly none, at
  // fade fa) above b (map_b, fb), then the global map with the rest: a's map takes min(1, fa),
  // b's map what a leaves of min(1, fb), the global map the remainder.
  static void two_layer_env(const WorldLookup& lk, std::int32_t map_a, float fa, std::int32_t map_b, float fb,
                            EnvBlend* env) {
    EnvScratch scratch;
    float env_transmit = 1.0f;
    const auto layer = [&](std::int32_t map, float f) {
      const float cover = std::min(1.0f, f);
      const float scale = env_transmit * cover / f;
      scratch.add(map, scale * f);
      env_transmit *= 1.0f - cover;
    };
    if (map_a != kNoEnvironmentMap) layer(map_a, fa);
    if (env_transmit > 0.0f && map_b != kNoEnvironmentMap) layer(map_b, fb);
    scratch.add(lk.global_environment_map_, env_transmit);
    *env = scratch.finish();
  }

  // run()'s environment layering for one volume (map, possibly none) of fade f at the point,
  // then the global map with the rest.
  static void one_volume_env(const WorldLookup& lk, std::int32_t map, float f, EnvBlend* env) {
    const bool has_map = map != kNoEnvironmentMap;
    if (has_map && f == 1.0f) {
      *env = EnvBlend{};
      env->count = 1;
      env->maps[0] = {map, 1.0f};
      return;
    }
    EnvScratch scratch;
    float env_transmit = 1.0f;
    if (has_map) {
      const float cover = std::min(1.0f, f);
      const float scale = env_transmit * cover / f;
      scratch.add(map, scale * f);
      env_transmit *= 1.0f - cover;
    }
    scratch.add(lk.global_environment_map_, env_transmit);
    *env = scratch.finish();
  }

  // The final 27 coefficients (probes and overrides) into out[0..26] (any alignment).
  // Kept small and inlined into the entry points: the top-layer pass (runtime/src/world/lookup_kernels.h)
  // in one AVX2 call, then the portable fast path, then the general rule out of line (its stack
  // frame is large).
  template <bool kEnv>
  static void compute(const WorldLookup& lk, std::span<const std::uint32_t> candidates, const Vec3& p, float* out,
                      EnvBlend* env) {
#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
    if (lk.use_avx2_ && !lk.any_overrides_) {
      detail::LayerHit hit;
      if (detail::find_layer_avx2(lk.prepared_.data(), candidates.data(), candidates.size(), p.x, p.y, p.z, kEnv,
                                  lk.inv_validity_fade_, lk.cell_valid_.data(), floats(&lk.global_probe_), &hit)) {
        detail::finish_layer_avx2(hit, out);
        if constexpr (kEnv) layer_env(lk, hit, env);
        return;
      }
    }
#endif
    if (fast_path<kEnv>(lk, candidates, p, out, env)) return;
    general<kEnv>(lk, candidates, p, out, env);
  }

  // Many points. Points are taken in chunks of kChunk and, within a chunk, ordered by their
  // candidate lists, so that points of one index cell end up next to each other whatever order
  // the caller passes them in. A run of points whose list is one volume goes through
  // sample_one_volume_run_avx2 (decision and sums 8 lanes at a time, results written straight
  // to the caller's array); other runs go in groups of 8 through groups(). Each point's result
  // depends only on its own position, so the order changes no bits: the same bits as compute()
  // point by point. Allocates nothing; kChunk sets the stack it needs (world.h: what was
  // measured).
  static constexpr std::size_t kChunk = 128;
  static constexpr std::size_t kMaxChunk = 1024;  // with the caller's scratch
  static constexpr std::size_t kGroup = 8;

  // The shortest one-volume run for the run kernel: shorter runs wait with the other lists for
  // mixed groups (splitting those into small groups cost more than the kernel saved).
  static constexpr std::size_t kMinRun = 4;
  // The shortest run of a shared list of several volumes for shared_run (else groups()).
  static constexpr std::size_t kMinSharedRun = 8;

  template <bool kEnv>
  static void batch(const WorldLookup& lk, std::span<const Vec3> positions, RadianceSh* sh, EnvBlend* env,
                    std::span<std::byte> scratch) {
#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
    // (A world without volumes has an index of no cells, which the SIMD passes may not read.)
    if (lk.use_avx2_ && !lk.any_overrides_ && lk.index_.cell_count() > 0) {
      if (scratch.size() >= WorldLookup::kSampleBatchScratchBytes) {
        batch_avx2<kEnv>(lk, positions, sh, env, carve(scratch));
      } else {
        batch_avx2_on_stack<kEnv>(lk, positions, sh, env);
      }
      return;
    }
#endif
    const std::size_t n = positions.size();
    for (std::size_t k = 0; k < n; ++k) {
      compute<kEnv>(lk, lk.index_.candidates(positions[k]), positions[k], floats(&sh[k]), kEnv ? &env[k] : nullptr);
    }
  }

  // A chunk's candidate lists as the index computed them (index_lists_avx2): point i's list is
  // count[i] entries from begin[i]. 8 bytes a point instead of a 16-byte span, to keep the
  // batch's stack small.
  struct ChunkLists {
    const std::uint32_t* entries;
    const std::uint32_t* begin;
    const std::uint32_t* count;
    std::span<const std::uint32_t> operator[](std::size_t i) const { return {entries + begin[i], count[i]}; }
  };

  // Two candidate lists that the lookup treats alike: the same entries, or the same lone volume.
  static bool same_list(std::span<const std::uint32_t> a, std::span<const std::uint32_t> b) {
    return (a.data() == b.data() && a.size() == b.size()) || (a.size() == 1 && b.size() == 1 && a[0] == b[0]);
  }

#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
  // The arrays of one chunk of up to `capacity` points (a power of two, at most kMaxChunk).
  struct ChunkArrays {
    std::size_t capacity;
    std::uint16_t* sorted_order;  // capacity
    std::uint16_t* bucket_of;     // capacity
    std::uint32_t* bucket_start;  // capacity + 1
    std::uint32_t* list_begin;    // capacity
    std::uint32_t* list_count;    // capacity
    float* fade;                  // 2 (capacity + 7): two runs of fades (two_volume_run)
    std::uint8_t* status;         // capacity + 7
    std::uint8_t* slot;           // capacity + 7
    std::uint16_t* sorted;        // capacity
  };
  // Chunk arrays on the stack: kChunk points.
  struct StackChunk {
    std::uint16_t sorted_order[kChunk], bucket_of[kChunk], sorted[kChunk];
    std::uint32_t bucket_start[kChunk + 1], list_begin[kChunk], list_count[kChunk];
    float fade[2 * (kChunk + 7)];
    std::uint8_t status[kChunk + 7], slot[kChunk + 7];
    ChunkArrays arrays() {
      return {kChunk, sorted_order, bucket_of, bucket_start, list_begin, list_count, fade, status, slot, sorted};
    }
  };
  // `count` Ts from the front of [at, at + left), aligned; moves the front past them.
  template <class T>
  static T* take(void*& at, std::size_t& left, std::size_t count) {
    void* p = std::align(alignof(T), count * sizeof(T), at, left);
    PROBEKIT_ASSERT(p != nullptr, "kSampleBatchScratchBytes holds the chunk arrays");
    at = static_cast<std::byte*>(p) + count * sizeof(T);
    left -= count * sizeof(T);
    return static_cast<T*>(p);
  }
  // Chunk arrays carved from caller memory: kMaxChunk points in kSampleBatchScratchBytes.
  static ChunkArrays carve(std::span<std::byte> scratch) {
    void* at = scratch.data();
    std::size_t left = scratch.size();
    constexpr std::size_t n = kMaxChunk;
    ChunkArrays a{};
    a.capacity = n;
    a.sorted_order = take<std::uint16_t>(at, left, n);
    a.bucket_of = take<std::uint16_t>(at, left, n);
    a.bucket_start = take<std::uint32_t>(at, left, n + 1);
    a.list_begin = take<std::uint32_t>(at, left, n);
    a.list_count = take<std::uint32_t>(at, left, n);
    a.fade = take<float>(at, left, 2 * (n + 7));
    a.status = take<std::uint8_t>(at, left, n + 7);
    a.slot = take<std::uint8_t>(at, left, n + 7);
    a.sorted = take<std::uint16_t>(at, left, n);
    return a;
  }

  // The caller's order within a chunk: 0, 1, 2, ... (read-only data, not stack).
  static constexpr std::array<std::uint16_t, kMaxChunk> kIdentity = [] {
    std::array<std::uint16_t, kMaxChunk> a{};
    for (std::size_t k = 0; k < a.size(); ++k) a[k] = static_cast<std::uint16_t>(k);
    return a;
  }();

  // The chunked batch, on the stack's chunk arrays (out of line: they are most of sample_batch's
  // stack, which the point-by-point path need not pay for) or the caller's.
  template <bool kEnv>
  PROBEKIT_NOINLINE static void batch_avx2_on_stack(const WorldLookup& lk, std::span<const Vec3> positions,
                                                    RadianceSh* sh, EnvBlend* env) {
    StackChunk chunk;
    batch_avx2<kEnv>(lk, positions, sh, env, chunk.arrays());
  }

  template <bool kEnv>
  static void batch_avx2(const WorldLookup& lk, std::span<const Vec3> positions, RadianceSh* sh, EnvBlend* env,
                         const ChunkArrays& a) {
    const std::size_t n = positions.size();
    static_assert(sizeof(Vec3) == 3 * sizeof(float), "Vec3 is 3 contiguous floats");
    for (std::size_t chunk = 0; chunk < n; chunk += a.capacity) {
      const std::size_t cn = std::min(a.capacity, n - chunk);
      const VolumeIndex& index = lk.index_;
      detail::index_lists_avx2(&positions[chunk].x, cn, &index.origin_.x, index.inv_cell_size_, index.extent_f_.data(),
                               static_cast<std::uint32_t>(index.cells_[0]), static_cast<std::uint32_t>(index.cells_[1]),
                               index.cell_lists_.data(), a.list_begin, a.list_count);
      const ChunkLists chunk_cand{index.entries_.data(), a.list_begin, a.list_count};
      // No sort where every point of the chunk has the same list, or the same lone volume.
      bool one_list = true;
      for (std::size_t i = 1; i < cn && one_list; ++i) one_list = same_list(chunk_cand[i], chunk_cand[0]);
      const std::uint16_t* order = one_list ? kIdentity.data() : sort_by_list(chunk_cand, cn, a);
      chunk_runs<kEnv>(lk, positions.data() + chunk, chunk_cand, order, cn, one_list, sh + chunk,
                       kEnv ? env + chunk : nullptr, a);
    }
  }

  // A counting sort of a chunk's points on a hash of their list's address (collisions only split
  // runs: slower, never wrong). As many buckets as points (a power of two, at least 8), so a
  // short batch (as light_vertices passes) does not pay for clearing a thousand.
  static const std::uint16_t* sort_by_list(const ChunkLists& chunk_cand, std::size_t cn, const ChunkArrays& a) {
    const std::size_t buckets = std::clamp<std::size_t>(std::bit_ceil(cn), 8, a.capacity);
    std::fill(a.bucket_start, a.bucket_start + buckets + 1, 0u);
    for (std::size_t i = 0; i < cn; ++i) {
      // The list's first entry index (4-byte entries), modulo the bucket count.
      const auto b =
          static_cast<std::uint16_t>((reinterpret_cast<std::uintptr_t>(chunk_cand[i].data()) >> 2) & (buckets - 1));
      a.bucket_of[i] = b;
      ++a.bucket_start[b + 1];
    }
    for (std::size_t b = 0; b < buckets; ++b) a.bucket_start[b + 1] += a.bucket_start[b];
    for (std::size_t i = 0; i < cn; ++i)
      a.sorted_order[a.bucket_start[a.bucket_of[i]]++] = static_cast<std::uint16_t>(i);
    return a.sorted_order;
  }

  // Runs of one list in a chunk's order: a one-volume run of kMinRun points or more through the
  // run kernel, a run of a list of 2 to kMaxRunList volumes and kMinSharedRun points or more
  // through shared_run, another run of kGroup or more in its own groups (so they share the
  // list); everything else is gathered into groups of mixed lists.
  template <bool kEnv>
  static void chunk_runs(const WorldLookup& lk, const Vec3* cpos, const ChunkLists& chunk_cand,
                         const std::uint16_t* order, std::size_t cn, bool one_list, RadianceSh* csh, EnvBlend* cenv,
                         const ChunkArrays& a) {
    float* fade_b = a.fade + a.capacity + 7;
    std::size_t pending = 0;  // order[pending, r) waits for groups()
    for (std::size_t r = 0; r < cn;) {
      const std::span<const std::uint32_t> list = chunk_cand[order[r]];
      std::size_t e = one_list ? cn : r + 1;  // (a chunk of one list is one run)
      while (e < cn && same_list(chunk_cand[order[e]], list)) ++e;
      if (list.size() == 1 && e - r >= kMinRun) {
        groups<kEnv>(lk, cpos, chunk_cand, order, pending, r, csh, cenv);
        one_volume_run<kEnv>(lk, list[0], cpos, chunk_cand, order + r, e - r, csh, cenv, a.fade, a.status);
        pending = e;
      } else if (list.size() >= 2 && list.size() <= detail::kMaxRunList && e - r >= kMinSharedRun) {
        groups<kEnv>(lk, cpos, chunk_cand, order, pending, r, csh, cenv);
        shared_run<kEnv>(lk, list, cpos, chunk_cand, order + r, e - r, csh, cenv, a.fade, fade_b, a.status, a.slot,
                         a.sorted);
        pending = e;
      } else if (e - r >= kGroup) {
        groups<kEnv>(lk, cpos, chunk_cand, order, pending, r, csh, cenv);
        groups<kEnv>(lk, cpos, chunk_cand, order, r, e, csh, cenv);
        pending = e;
      }
      r = e;
    }
    groups<kEnv>(lk, cpos, chunk_cand, order, pending, cn, csh, cenv);
  }
#endif

#if defined(PROBEKIT_HAVE_AVX2_KERNELS)
  // The points order[0, count) of a chunk (positions pos, results sh and env), whose only
  // candidate is volume v: the run kernel, then the environment blend of the points it wrote,
  // the global probe for those outside v and the general rule for those it declined.
  template <bool kEnv>
  static void one_volume_run(const WorldLookup& lk, std::uint32_t v, const Vec3* pos, const ChunkLists& chunk_cand,
                             const std::uint16_t* order, std::size_t count, RadianceSh* sh, EnvBlend* env, float* fade,
                             std::uint8_t* status) {
    const Prepared& volume = lk.prepared_[v];
    const std::size_t rest =
        detail::sample_one_volume_run_avx2(volume, &pos[0].x, order, count, lk.inv_validity_fade_,
                                           lk.cell_valid_.data(), floats(&lk.global_probe_), floats(sh), fade, status);
    if (!kEnv && rest == 0) return;  // every point written, and no environment to blend
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t k = order[i];
      EnvBlend* e = kEnv ? &env[k] : nullptr;
      if (status[i] == detail::kRunInside) {
        if constexpr (kEnv) one_volume_env(lk, volume.environment_map, fade[i], e);
      } else if (status[i] == detail::kRunOutside) {
        global_only<kEnv>(lk, floats(&sh[k]), e);
      } else if (!fast_path<kEnv>(lk, chunk_cand[k], pos[k], floats(&sh[k]), e)) {
        general<kEnv>(lk, chunk_cand[k], pos[k], floats(&sh[k]), e);
      }
    }
  }

  // The points order[0, count) of a chunk, whose candidate list is `list` (2 to kMaxRunList
  // volumes): each is classified by the candidates that contain it (classify_run_avx2), the
  // points one volume owns go as one run per volume through one_volume_run (dense 8-lane
  // groups, wherever they lie in the caller's order), those outside every candidate get the
  // global probe, and those inside two or more go through groups().
  template <bool kEnv>
  static void shared_run(const WorldLookup& lk, std::span<const std::uint32_t> list, const Vec3* pos,
                         const ChunkLists& chunk_cand, const std::uint16_t* order, std::size_t count, RadianceSh* sh,
                         EnvBlend* env, float* fade, float* fade_b, std::uint8_t* status, std::uint8_t* slot,
                         std::uint16_t* sorted) {
    const std::size_t volumes = list.size();
    detail::classify_run_avx2(lk.prepared_.data(), list.data(), volumes, &pos[0].x, order, count, slot);
    // A counting sort by slot (a table: the slots come in no predictable order). Buckets: one
    // per volume for the points it owns, one per pair, then the points in three or more, then
    // those outside all.
    constexpr std::size_t kMaxBuckets = detail::kMaxRunList * (detail::kMaxRunList + 1) / 2 + 2;
    std::uint8_t bucket[256];
    std::uint8_t bucket_slot[kMaxBuckets];
    std::size_t buckets = 0;
    for (std::size_t q = 0; q < volumes; ++q) {
      bucket_slot[buckets] = static_cast<std::uint8_t>(q);
      bucket[q] = static_cast<std::uint8_t>(buckets++);
    }
    for (std::size_t q = 0; q < volumes; ++q) {
      for (std::size_t r = q + 1; r < volumes; ++r) {
        const auto pair = static_cast<std::uint8_t>(detail::kSlotPair | q << 3 | r);
        bucket_slot[buckets] = pair;
        bucket[pair] = static_cast<std::uint8_t>(buckets++);
      }
    }
    const std::size_t multi = buckets;
    bucket[detail::kSlotMulti] = static_cast<std::uint8_t>(buckets++);
    bucket[detail::kSlotOutside] = static_cast<std::uint8_t>(buckets++);
    std::uint16_t start[kMaxBuckets + 1] = {};
    for (std::size_t i = 0; i < count; ++i) ++start[bucket[slot[i]] + 1];
    for (std::size_t k = 0; k < buckets; ++k) start[k + 1] = static_cast<std::uint16_t>(start[k + 1] + start[k]);
    std::uint16_t next[kMaxBuckets];
    std::copy(start, start + buckets, next);
    for (std::size_t i = 0; i < count; ++i) sorted[next[bucket[slot[i]]]++] = order[i];
    for (std::size_t k = 0; k < multi; ++k) {
      const std::size_t n = start[k + 1] - start[k];
      if (n == 0) continue;
      const std::uint8_t s = bucket_slot[k];
      if (s < detail::kSlotPair) {
        one_volume_run<kEnv>(lk, list[s], pos, chunk_cand, sorted + start[k], n, sh, env, fade, status);
      } else {
        two_volume_run<kEnv>(lk, list[(s >> 3) & 7u], list[s & 7u], pos, chunk_cand, sorted + start[k], n, sh, env,
                             fade, fade_b, status);
      }
    }
    groups<kEnv>(lk, pos, chunk_cand, sorted, start[multi], start[multi + 1], sh, env);
    for (std::size_t i = start[multi + 1]; i < start[multi + 2]; ++i) {
      const std::size_t k = sorted[i];
      global_only<kEnv>(lk, floats(&sh[k]), kEnv ? &env[k] : nullptr);
    }
  }

  // The points order[0, count) of a chunk that exactly the volumes a and b (a first in lookup
  // order) of their candidate list contain: sample_two_volumes_run_avx2, then the environment
  // blend of the points it wrote (layer_env's, from their fades) and the general rule for those
  // it declined. fade_a, fade_b: count + 7 floats each.
  template <bool kEnv>
  static void two_volume_run(const WorldLookup& lk, std::uint32_t a, std::uint32_t b, const Vec3* pos,
                             const ChunkLists& chunk_cand, const std::uint16_t* order, std::size_t count,
                             RadianceSh* sh, EnvBlend* env, float* fade_a, float* fade_b, std::uint8_t* status) {
    const Prepared& va = lk.prepared_[a];
    const Prepared& vb = lk.prepared_[b];
    const bool same_priority = va.priority == vb.priority;
    detail::sample_two_volumes_run_avx2(va, vb, same_priority, kEnv, &pos[0].x, order, count, lk.inv_validity_fade_,
                                        lk.cell_valid_.data(), floats(&lk.global_probe_), floats(sh), fade_a, fade_b,
                                        status);
    detail::LayerHit hit;  // only the fields layer_env reads
    hit.count = 2;
    hit.volume[0] = a;
    hit.volume[1] = b;
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t k = order[i];
      EnvBlend* e = kEnv ? &env[k] : nullptr;
      if (status[i] == detail::kRunInside) {
        if constexpr (kEnv) {
          if (same_priority) {
            hit.fade[0] = fade_a[i];
            hit.fade[1] = fade_b[i];
            layer_env(lk, hit, e);
          } else {
            two_layer_env(lk, va.environment_map, fade_a[i], vb.environment_map, fade_b[i], e);
          }
        }
      } else if (!fast_path<kEnv>(lk, chunk_cand[k], pos[k], floats(&sh[k]), e)) {
        general<kEnv>(lk, chunk_cand[k], pos[k], floats(&sh[k]), e);
      }
    }
  }

  // The points order[from, to) of a chunk in groups of 8: first every point's top-layer decision
  // and weights, then every point's sums, so the probe reads of a group are independent of the
  // decisions still in flight and overlap. (Software prefetches of the probes were measured and
  // cost more than they saved: docs/benchmarks.md, "Probe world".) The lanes of a group whose
  // only candidate is one volume are decided together by find_one_volume8_avx2; the rest, and
  // the points it declines, take the point-by-point passes. (Runs of a shared list go through
  // shared_run; an 8-lane box test of every candidate here, for groups that happen to share a
  // list, was measured to gain nothing once the runs existed.)
  template <bool kEnv>
  static void groups(const WorldLookup& lk, const Vec3* pos, const ChunkLists& chunk_cand, const std::uint16_t* order,
                     std::size_t from, std::size_t to, RadianceSh* sh, EnvBlend* env) {
    for (std::size_t start = from; start < to; start += kGroup) {
      const std::size_t m = std::min(kGroup, to - start);
      // The lanes group() leaves take the point-by-point passes here, after its frame is gone:
      // the general rule's frame and the group's are never on the stack together.
      const unsigned rest = group<kEnv>(lk, pos, chunk_cand, order + start, m, sh, env);
      for (std::size_t j = 0; j < m; ++j) {
        if (((rest >> j) & 1u) == 0) continue;
        const std::size_t k = order[start + j];
        float* out = floats(&sh[k]);
        EnvBlend* e = kEnv ? &env[k] : nullptr;
        if (!fast_path<kEnv>(lk, chunk_cand[k], pos[k], out, e)) general<kEnv>(lk, chunk_cand[k], pos[k], out, e);
      }
    }
  }

  // One group of m <= 8 points (order[0, m)): the lanes the layer passes decide are written; the
  // others are returned as a mask.
  template <bool kEnv>
  PROBEKIT_NOINLINE static unsigned group(const WorldLookup& lk, const Vec3* pos, const ChunkLists& chunk_cand,
                                          const std::uint16_t* order, std::size_t m, RadianceSh* sh, EnvBlend* env) {
    detail::LayerHit hits[kGroup];
    std::span<const std::uint32_t> cand[kGroup];
    std::size_t at[kGroup];
    alignas(32) float xs[kGroup], ys[kGroup], zs[kGroup];
    const float* global = floats(&lk.global_probe_);
    // Unused lanes of a tail group repeat its last point and are ignored.
    std::uint32_t shared = 0;
    unsigned soa = 0;
    for (std::size_t j = 0; j < kGroup; ++j) {
      const std::size_t i = order[std::min(j, m - 1)];
      const Vec3& p = pos[i];
      xs[j] = p.x;
      ys[j] = p.y;
      zs[j] = p.z;
      if (j >= m) continue;
      at[j] = i;
      cand[j] = chunk_cand[i];
      if (cand[j].size() != 1) continue;
      if (soa == 0) shared = cand[j][0];
      if (cand[j][0] == shared) soa |= 1u << j;
    }
    unsigned found = 0;
    unsigned outside = 0;
    // (One lane alone is cheaper through the point-by-point pass.)
    if (std::popcount(soa) >= 2) {
      found = detail::find_one_volume8_avx2(lk.prepared_[shared], shared, xs, ys, zs, lk.inv_validity_fade_,
                                            lk.cell_valid_.data(), global, hits, &outside) &
              soa;
      outside &= soa;
    } else {
      soa = 0;
    }
    for (std::size_t j = 0; j < m; ++j) {
      if ((soa >> j) & 1u) continue;
      const std::span<const std::uint32_t> c = cand[j];
      if (detail::find_layer_avx2(lk.prepared_.data(), c.data(), c.size(), xs[j], ys[j], zs[j], kEnv,
                                  lk.inv_validity_fade_, lk.cell_valid_.data(), global, &hits[j])) {
        found |= 1u << j;
      }
    }
    unsigned rest = 0;
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t k = at[j];
      float* out = floats(&sh[k]);
      EnvBlend* e = kEnv ? &env[k] : nullptr;
      if ((found >> j) & 1u) {
        detail::finish_layer_avx2(hits[j], out);
        if constexpr (kEnv) layer_env(lk, hits[j], e);
      } else if ((outside >> j) & 1u) {
        global_only<kEnv>(lk, out, e);
      } else {
        rest |= 1u << j;
      }
    }
    return rest;
  }
#endif

  // The general rule is kept out of line so the entry points' frames stay small.
  template <bool kEnv>
  PROBEKIT_NOINLINE static void general(const WorldLookup& lk, std::span<const std::uint32_t> candidates, const Vec3& p,
                                        float* out, EnvBlend* env) {
    alignas(32) float probes[32];
    float overrides[27];  // zeroed by run() when an override is met
    bool any_override = false;
    float global_weight = 0.0f;
    NoRecord rec;
    run<kEnv>(lk, candidates, p, probes, overrides, any_override, env, global_weight, rec);
    if (any_override) {
      for (std::size_t k = 0; k < 27; ++k) probes[k] += overrides[k];
    }
    std::memcpy(out, probes, 27 * sizeof(float));
  }
};

namespace {

std::pmr::memory_resource* or_default(std::pmr::memory_resource* m) {
  return m != nullptr ? m : std::pmr::get_default_resource();
}

// The box transform, fade scale, grid and corner offsets of one volume.
void prepare_geometry(const VolumeView& vol, Prepared& pr) {
  // u = diag(1/h) R^T (p - c): row a of the matrix is column a of R over h_a.
  const Mat3 r = to_mat3(normalize(vol.box.rotation));
  const Vec3 c = vol.box.centre;
  for (int a = 0; a < 3; ++a) {
    const auto au = static_cast<std::size_t>(a);
    const Vec3 axis = r.column(a) * (1.0f / vol.box.half_extents[a]);
    pr.col[0][au] = axis.x;
    pr.col[1][au] = axis.y;
    pr.col[2][au] = axis.z;
    pr.col[3][au] = -dot(axis, c);
    pr.fade_scale[au] = vol.box.half_extents[a] / vol.fade_distance[a];
    const std::uint32_t dim = vol.density[a];
    pr.grid_scale[au] = 0.5f * static_cast<float>(dim - 1);
    pr.grid_top[au] = static_cast<float>(dim - 1);
    pr.max_cell[au] = static_cast<float>(dim >= 2 ? dim - 2 : 0);
  }
  for (int row = 0; row < 4; ++row) pr.col[row][3] = 0.0f;
  pr.fade_scale[3] = 1.0f;  // the pad lane: |u| = 0 gives smoothstep(1) = 1
  pr.grid_scale[3] = pr.grid_top[3] = pr.max_cell[3] = 0.0f;
  pr.step[0] = vol.density.x >= 2 ? 1u : 0u;
  pr.step[1] = vol.density.y >= 2 ? vol.density.x : 0u;
  pr.step[2] = vol.density.z >= 2 ? vol.density.x * vol.density.y : 0u;
  for (std::uint32_t corner = 0; corner < 8; ++corner) {
    pr.corner_offset[corner] =
        27u * ((corner & 1u) * pr.step[0] + ((corner >> 1) & 1u) * pr.step[1] + ((corner >> 2) & 1u) * pr.step[2]);
  }
  pr.priority = vol.priority;
  pr.environment_map = vol.environment_map;
  pr.has_visibility = vol.visibility != nullptr;
  pr.visibility = vol.visibility;
  pr.cell_diagonal = cell_diagonal(vol.box, vol.density);
  for (int a = 0; a < 4; ++a) {
    const auto au = static_cast<std::size_t>(a);
    const bool axis = a < 3;
    const bool single = axis && vol.density[a] == 1;
    pr.spacing[au] = axis && !single ? 2.0f * vol.box.half_extents[a] / static_cast<float>(vol.density[a] - 1) : 0.0f;
    pr.single_h[au] = single ? vol.box.half_extents[a] : 0.0f;
  }
}

bool all_valid(const VolumeView& vol) {
  for (std::size_t p = 0; p < vol.probe_count(); ++p) {
    if (!vol.is_valid(p)) return false;
  }
  return true;
}

// Cell masks for every probe index of a volume with invalid probes (only cell-first probes are
// read; corners past the end, which no cell has, count as invalid).
void append_cell_masks(const VolumeView& vol, const Prepared& pr, std::pmr::vector<std::uint8_t>& out) {
  const std::size_t count = vol.probe_count();
  for (std::size_t b = 0; b < count; ++b) {
    std::uint8_t mask = 0;
    for (std::uint32_t corner = 0; corner < 8; ++corner) {
      const std::size_t at = b + pr.corner_offset[corner] / 27u;
      if (at < count && vol.is_valid(at)) mask = static_cast<std::uint8_t>(mask | (1u << corner));
    }
    out.push_back(mask);
  }
}

// One flag per probe index of a volume with visibility: 1 when some corner of the cell whose
// first probe it is has an occluder plane facing into the cell (only those cells need the
// per-corner test; corners past the end, which no cell has, count as clear).
void append_occluded_cells(const VolumeView& vol, const Prepared& pr, std::pmr::vector<std::uint8_t>& out) {
  const std::size_t count = vol.probe_count();
  // On an axis of one slice either octant along it may be read.
  const bool single = vol.density.x == 1 || vol.density.y == 1 || vol.density.z == 1;
  for (std::size_t b = 0; b < count; ++b) {
    std::uint8_t occluded = 0;
    for (std::uint32_t corner = 0; corner < 8; ++corner) {
      const std::size_t at = b + pr.corner_offset[corner] / 27u;
      if (at >= count) continue;
      for (int o = 0; o < kOctantsPerProbe; ++o) {
        if ((single || o == static_cast<int>(7 - corner)) && vol.occluder_word(at, o) != kClearOctant) occluded = 1;
      }
    }
    out.push_back(occluded);
  }
}

// Float32 probes the kernels can read where they lie: 27 floats each, aligned for float loads,
// in the host's byte order.
bool readable_in_place(const VolumeView& vol) {
  return vol.encoding == ShEncoding::float32 && std::endian::native == std::endian::little &&
         reinterpret_cast<std::uintptr_t>(vol.probes) % alignof(float) == 0;
}

// The view of a ProbeWorld, once the world's own checks (its vectors' lengths, which a view
// cannot see) have passed.
ProbeWorldView checked_view(const ProbeWorld& world, std::pmr::memory_resource* scratch) {
  PROBEKIT_ASSERT(validate_world(world).ok(), "the world must pass validate_world");
  return ProbeWorldView(world, scratch);
}

}  // namespace

WorldLookup::WorldLookup(const ProbeWorld& world, const VolumeIndexSettings& index_settings, KernelChoice kernels,
                         const BuildMemory& memory)
    : WorldLookup(checked_view(world, memory.scratch).view(), index_settings, kernels, memory) {}

WorldLookup::WorldLookup(const WorldView& world, const VolumeIndexSettings& index_settings, KernelChoice kernels,
                         const BuildMemory& memory)
    : index_(or_default(memory.storage)),
      prepared_(or_default(memory.storage)),
      constant_overrides_(or_default(memory.storage)),
      overrides_(or_default(memory.storage)),
      all_in_order_(or_default(memory.storage)),
      cell_valid_(or_default(memory.storage)),
      cell_occluded_(or_default(memory.storage)),
      decoded_(or_default(memory.storage)),
      decoded_at_(or_default(memory.storage)) {
  PROBEKIT_ASSERT(validate_world(world).ok(), "the world must pass validate_world");
  std::pmr::memory_resource* scratch = or_default(memory.scratch);
  const std::size_t n = world.volumes.size();
  std::pmr::vector<OrientedBox> boxes(n, scratch);
  std::pmr::vector<std::int32_t> priorities(n, scratch);
  prepared_.resize(n);
  constant_overrides_.resize(n);
  overrides_.resize(n);
  decoded_at_.assign(n, kInPlace);
  std::size_t decoded_count = 0, masked_count = 0, visible_count = 0;
  for (const VolumeView& vol : world.volumes) {
    if (!readable_in_place(vol)) decoded_count += vol.probe_count();
    if (!all_valid(vol)) masked_count += vol.probe_count();
    if (vol.visibility != nullptr) visible_count += vol.probe_count();
  }
  decoded_.resize(decoded_count);
  cell_valid_.reserve(masked_count);
  cell_occluded_.reserve(visible_count);
  std::size_t decoded_next = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const VolumeView& vol = world.volumes[k];
    boxes[k] = vol.box;
    priorities[k] = vol.priority;
    Prepared& pr = prepared_[k];
    prepare_geometry(vol, pr);
    if (readable_in_place(vol)) {
      pr.probes = reinterpret_cast<const float*>(vol.probes);
    } else {
      decode_sh_array(vol.encoding, {vol.probes, vol.probe_bytes()},
                      std::span(decoded_).subspan(decoded_next, vol.probe_count()));
      decoded_at_[k] = decoded_next;
      decoded_next += vol.probe_count();
    }
    pr.cell_valid_offset = static_cast<std::uint32_t>(cell_valid_.size());
    pr.all_valid = all_valid(vol);
    if (!pr.all_valid) append_cell_masks(vol, pr, cell_valid_);
    pr.cell_occluded_offset = static_cast<std::uint32_t>(cell_occluded_.size());
    if (pr.has_visibility) append_occluded_cells(vol, pr, cell_occluded_);
    pr.has_overrides = vol.overrides != nullptr && !vol.overrides->empty();
    pr.has_area_lights = pr.has_overrides && vol.overrides->has_area_lights();
    overrides_[k] = pr.has_overrides ? vol.overrides : nullptr;
    constant_overrides_[k] = pr.has_overrides ? constant_override_sh(*vol.overrides) : RadianceSh{};
    any_overrides_ = any_overrides_ || pr.has_overrides;
  }
  point_into_own_arrays();
  index_ = VolumeIndex::build(boxes, priorities, index_settings, memory);
  all_in_order_.resize(n);
  std::iota(all_in_order_.begin(), all_in_order_.end(), 0u);
  // Lookup order: priority descending, then index ascending (a total order: std::sort, which
  // unlike std::stable_sort takes no temporary buffer from the global heap).
  std::sort(all_in_order_.begin(), all_in_order_.end(), [&](std::uint32_t a, std::uint32_t b) {
    return priorities[a] != priorities[b] ? priorities[a] > priorities[b] : a < b;
  });
  global_probe_ = world.global_probe;
  global_environment_map_ = world.settings.global_environment_map;
  inv_validity_fade_ = 1.0f / world.settings.validity_fade;
  use_avx2_ = kernel_features(kernels).avx2;
}

// The kernels read probes through Prepared::probes and occlusion flags through
// Prepared::cell_occluded; for decoded volumes and for the flags those point into this lookup's
// own arrays, so they are set again wherever the arrays may have moved (copies, assignment).
void WorldLookup::point_into_own_arrays() {
  for (std::size_t k = 0; k < prepared_.size(); ++k) {
    if (decoded_at_[k] != kInPlace) prepared_[k].probes = floats(decoded_.data() + decoded_at_[k]);
    prepared_[k].cell_occluded =
        prepared_[k].has_visibility ? cell_occluded_.data() + prepared_[k].cell_occluded_offset : nullptr;
  }
}

WorldLookup::~WorldLookup() = default;

WorldLookup::WorldLookup(const WorldLookup& o)
    : index_(o.index_),
      prepared_(o.prepared_, o.prepared_.get_allocator()),
      constant_overrides_(o.constant_overrides_, o.constant_overrides_.get_allocator()),
      overrides_(o.overrides_, o.overrides_.get_allocator()),
      all_in_order_(o.all_in_order_, o.all_in_order_.get_allocator()),
      cell_valid_(o.cell_valid_, o.cell_valid_.get_allocator()),
      cell_occluded_(o.cell_occluded_, o.cell_occluded_.get_allocator()),
      decoded_(o.decoded_, o.decoded_.get_allocator()),
      decoded_at_(o.decoded_at_, o.decoded_at_.get_allocator()),
      global_probe_(o.global_probe_),
      global_environment_map_(o.global_environment_map_),
      inv_validity_fade_(o.inv_validity_fade_),
      any_overrides_(o.any_overrides_),
      use_avx2_(o.use_avx2_) {
  point_into_own_arrays();
}

WorldLookup& WorldLookup::operator=(const WorldLookup& o) {
  if (this != &o) *this = WorldLookup(o);
  return *this;
}

// A move keeps the arrays (same resource), so the decoded probes stay where they were.
WorldLookup::WorldLookup(WorldLookup&&) noexcept = default;

// Between lookups on different resources the arrays are copied element by element.
WorldLookup& WorldLookup::operator=(WorldLookup&& o) {
  index_ = std::move(o.index_);
  prepared_ = std::move(o.prepared_);
  constant_overrides_ = std::move(o.constant_overrides_);
  overrides_ = std::move(o.overrides_);
  all_in_order_ = std::move(o.all_in_order_);
  cell_valid_ = std::move(o.cell_valid_);
  cell_occluded_ = std::move(o.cell_occluded_);
  decoded_ = std::move(o.decoded_);
  decoded_at_ = std::move(o.decoded_at_);
  global_probe_ = o.global_probe_;
  global_environment_map_ = o.global_environment_map_;
  inv_validity_fade_ = o.inv_validity_fade_;
  any_overrides_ = o.any_overrides_;
  use_avx2_ = o.use_avx2_;
  point_into_own_arrays();
  return *this;
}

std::size_t WorldLookup::memory_bytes() const {
  return index_.memory_bytes() + prepared_.capacity() * sizeof(Prepared) +
         constant_overrides_.capacity() * sizeof(RadianceSh) + overrides_.capacity() * sizeof(void*) +
         all_in_order_.capacity() * sizeof(std::uint32_t) + cell_valid_.capacity() + cell_occluded_.capacity() +
         decoded_.capacity() * sizeof(RadianceSh) + decoded_at_.capacity() * sizeof(std::size_t);
}

LightingSample WorldLookup::sample(const Vec3& p) const {
  LightingSample s;
  WorldLookupImpl::compute<true>(*this, index_.candidates(p), p, floats(&s.sh), &s.environment);
  return s;
}

RadianceSh WorldLookup::sample_sh(const Vec3& p) const {
  // Into raw floats, then one copy: a RadianceSh local would first be zeroed (its members have
  // initialisers), which GCC does with a slow `rep stos`.
  std::array<float, 27> raw;
  WorldLookupImpl::compute<false>(*this, index_.candidates(p), p, raw.data(), nullptr);
  return std::bit_cast<RadianceSh>(raw);
}

void WorldLookup::sample_to(const Vec3& p, RadianceSh& sh, EnvBlend& environment) const {
  WorldLookupImpl::compute<true>(*this, index_.candidates(p), p, floats(&sh), &environment);
}

void WorldLookup::sample_sh_to(const Vec3& p, RadianceSh& sh) const {
  WorldLookupImpl::compute<false>(*this, index_.candidates(p), p, floats(&sh), nullptr);
}

void WorldLookup::sample_batch(std::span<const Vec3> positions, std::span<RadianceSh> sh_out,
                               std::span<EnvBlend> env_out) const {
  sample_batch(positions, sh_out, env_out, {});
}

void WorldLookup::sample_batch(std::span<const Vec3> positions, std::span<RadianceSh> sh_out,
                               std::span<EnvBlend> env_out, std::span<std::byte> scratch) const {
  PROBEKIT_ASSERT(sh_out.size() == positions.size(), "sh_out needs one entry per position");
  PROBEKIT_ASSERT(env_out.empty() || env_out.size() == positions.size(),
                  "env_out must be empty or have one entry per position");
  if (env_out.empty()) {
    WorldLookupImpl::batch<false>(*this, positions, sh_out.data(), nullptr, scratch);
  } else {
    WorldLookupImpl::batch<true>(*this, positions, sh_out.data(), env_out.data(), scratch);
  }
}

LightingSample WorldLookup::sample_without_index(const Vec3& p) const {
  LightingSample s;
  WorldLookupImpl::compute<true>(*this, all_in_order_, p, floats(&s.sh), &s.environment);
  return s;
}

SampleBreakdown WorldLookup::explain(const Vec3& p) const {
  SampleBreakdown out;
  Recorder rec;
  rec.out = &out.volumes;
  alignas(32) float probes[32] = {};
  float overrides[27] = {};  // also zeroed by run() when it meets an override
  bool any_override = false;
  WorldLookupImpl::run<true>(*this, index_.candidates(p), p, probes, overrides, any_override, &out.sample.environment,
                             out.global_weight, rec);
  out.probes_sh = to_sh(probes);
  out.overrides_sh = to_sh(overrides);
  for (std::size_t k = 0; k < 27; ++k) probes[k] += overrides[k];
  out.sample.sh = to_sh(probes);
  return out;
}

}  // namespace probekit
