// Order-3 (L2) spherical-harmonics coefficient types.
//
// Convention (docs/conventions.md): real orthonormal basis with the
// Condon-Shortley phase, 9 coefficients indexed i = l(l+1)+m, evaluated on glTF-frame directions
// (the basis z is the frame's z; +Y is not made the pole). This is the basis of DirectXMath
// SHMath and google/spherical-harmonics.
//
// Two RGB types with the same layout but different meaning, so a caller cannot mix them up:
//  - RadianceSh: the projection of incident radiance, c_i = integral L(w) Y_i(w) dw. This is what
//    probes store and files carry. Evaluating it in a direction gives radiance.
//  - IrradianceSh: radiance coefficients already multiplied by the cosine-lobe factors
//    A_l = pi, 2pi/3, pi/4. Evaluating it at a normal gives irradiance E(n) directly (one dot
//    product per channel, what a shader wants). Make one with convolve_cosine() (sh/eval.h).
#pragma once

#include <array>
#include <cstddef>

namespace probekit {

inline constexpr int kShCoeffCount = 9;

// One colour channel: 9 coefficients.
struct Sh9 {
  std::array<float, kShCoeffCount> c{};

  constexpr float operator[](int i) const { return c[static_cast<std::size_t>(i)]; }
  constexpr float& operator[](int i) { return c[static_cast<std::size_t>(i)]; }

  constexpr Sh9& operator+=(const Sh9& o) {
    for (int i = 0; i < kShCoeffCount; ++i) (*this)[i] += o[i];
    return *this;
  }
  constexpr Sh9& operator-=(const Sh9& o) {
    for (int i = 0; i < kShCoeffCount; ++i) (*this)[i] -= o[i];
    return *this;
  }
  constexpr Sh9& operator*=(float s) {
    for (auto& v : c) v *= s;
    return *this;
  }
  friend constexpr bool operator==(const Sh9&, const Sh9&) = default;
};

constexpr Sh9 operator+(Sh9 a, const Sh9& b) { return a += b; }
constexpr Sh9 operator-(Sh9 a, const Sh9& b) { return a -= b; }
constexpr Sh9 operator*(Sh9 a, float s) { return a *= s; }
constexpr Sh9 operator*(float s, Sh9 a) { return a *= s; }
constexpr float dot(const Sh9& a, const Sh9& b) {
  float sum = 0.0f;
  for (int i = 0; i < kShCoeffCount; ++i) sum += a[i] * b[i];
  return sum;
}
// a + (b - a) t
constexpr Sh9 lerp(const Sh9& a, const Sh9& b, float t) {
  Sh9 out;
  for (int i = 0; i < kShCoeffCount; ++i) out[i] = a[i] + (b[i] - a[i]) * t;
  return out;
}

enum class ShMeaning { radiance, irradiance };

// RGB L2 SH, channel-major: ch[0] = R, ch[1] = G, ch[2] = B, each 9 coefficients.
// Exactly 27 floats, 108 bytes: the reference probe size.
template <ShMeaning M>
struct ShRgb {
  std::array<Sh9, 3> ch{};

  constexpr Sh9& r() { return ch[0]; }
  constexpr Sh9& g() { return ch[1]; }
  constexpr Sh9& b() { return ch[2]; }
  constexpr const Sh9& r() const { return ch[0]; }
  constexpr const Sh9& g() const { return ch[1]; }
  constexpr const Sh9& b() const { return ch[2]; }

  // Coefficient i of channel c (0..2), for code that walks all 27 values.
  constexpr float at(int c, int i) const { return ch[static_cast<std::size_t>(c)][i]; }
  constexpr float& at(int c, int i) { return ch[static_cast<std::size_t>(c)][i]; }

  constexpr ShRgb& operator+=(const ShRgb& o) {
    for (std::size_t k = 0; k < 3; ++k) ch[k] += o.ch[k];
    return *this;
  }
  constexpr ShRgb& operator-=(const ShRgb& o) {
    for (std::size_t k = 0; k < 3; ++k) ch[k] -= o.ch[k];
    return *this;
  }
  constexpr ShRgb& operator*=(float s) {
    for (auto& c : ch) c *= s;
    return *this;
  }
  friend constexpr bool operator==(const ShRgb&, const ShRgb&) = default;
};

template <ShMeaning M>
constexpr ShRgb<M> operator+(ShRgb<M> a, const ShRgb<M>& b) {
  return a += b;
}
template <ShMeaning M>
constexpr ShRgb<M> operator-(ShRgb<M> a, const ShRgb<M>& b) {
  return a -= b;
}
template <ShMeaning M>
constexpr ShRgb<M> operator*(ShRgb<M> a, float s) {
  return a *= s;
}
template <ShMeaning M>
constexpr ShRgb<M> operator*(float s, ShRgb<M> a) {
  return a *= s;
}
template <ShMeaning M>
constexpr ShRgb<M> lerp(const ShRgb<M>& a, const ShRgb<M>& b, float t) {
  ShRgb<M> out;
  for (std::size_t k = 0; k < 3; ++k) out.ch[k] = lerp(a.ch[k], b.ch[k], t);
  return out;
}
// Per-channel dot products: (R.R', G.G', B.B').
template <ShMeaning M>
constexpr std::array<float, 3> dot(const ShRgb<M>& a, const ShRgb<M>& b) {
  return {dot(a.ch[0], b.ch[0]), dot(a.ch[1], b.ch[1]), dot(a.ch[2], b.ch[2])};
}

using RadianceSh = ShRgb<ShMeaning::radiance>;
using IrradianceSh = ShRgb<ShMeaning::irradiance>;

static_assert(sizeof(Sh9) == 36, "one channel of L2 SH is 9 floats");
static_assert(sizeof(RadianceSh) == 108, "an RGB L2 probe is exactly 108 bytes");
static_assert(sizeof(IrradianceSh) == 108, "an RGB L2 probe is exactly 108 bytes");

}  // namespace probekit
