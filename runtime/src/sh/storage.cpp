// Probe storage encodings (float32, half, compact32); layouts are documented in sh/storage.h.
#include "probekit/runtime/sh/storage.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "probekit/runtime/core/assert.h"
#include "probekit/runtime/core/half.h"

namespace probekit {
namespace {

constexpr float kHalfMax = 65504.0f;
// The largest |c_lm / c_00| a non-negative radiance field can have per band (sh/storage.h).
constexpr float kCompactRange1 = 1.7320508075688772f;  // sqrt(3)
constexpr float kCompactRange2 = 2.2360679774997896f;  // sqrt(5)
// Below this |c0| (the smallest positive half) a channel is treated as black.
constexpr float kCompactMinC0 = 5.9604644775390625e-8f;  // 2^-24

void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xffu);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
std::uint16_t get_u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<std::uint8_t>((v >> (8 * k)) & 0xffu);
}
std::uint32_t get_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

// Half with saturation and NaN -> 0, so a stored probe is always finite.
std::uint16_t to_half_saturated(float v) {
  if (std::isnan(v)) return 0;
  return float_to_half(std::clamp(v, -kHalfMax, kHalfMax));
}

float band_range_max(int band) { return band == 1 ? kCompactRange1 : kCompactRange2; }

void encode_float32(const RadianceSh& sh, std::uint8_t* out) {
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) {
      put_u32(out + 4 * (9 * c + i), std::bit_cast<std::uint32_t>(sh.at(c, i)));
    }
  }
}
RadianceSh decode_float32(const std::uint8_t* in) {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) sh.at(c, i) = std::bit_cast<float>(get_u32(in + 4 * (9 * c + i)));
  }
  return sh;
}

void encode_half(const RadianceSh& sh, std::uint8_t* out) {
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) put_u16(out + 2 * (9 * c + i), to_half_saturated(sh.at(c, i)));
  }
}
RadianceSh decode_half(const std::uint8_t* in) {
  RadianceSh sh;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) sh.at(c, i) = half_to_float(get_u16(in + 2 * (9 * c + i)));
  }
  return sh;
}

void encode_compact32(const RadianceSh& sh, std::uint8_t* out) {
  float c0[3];
  float ratio[3][kShCoeffCount] = {};
  for (int c = 0; c < 3; ++c) {
    const std::uint16_t h = to_half_saturated(sh.at(c, 0));
    put_u16(out + 2 * c, h);
    c0[c] = half_to_float(h);
    const bool black = !(std::fabs(c0[c]) >= kCompactMinC0);
    for (int i = 1; i < kShCoeffCount; ++i) {
      const float v = sh.at(c, i);
      ratio[c][i] = (black || !std::isfinite(v)) ? 0.0f : v / c0[c];
      if (!std::isfinite(ratio[c][i])) ratio[c][i] = 0.0f;
    }
  }
  float range[3] = {0.0f, 0.0f, 0.0f};
  for (int band = 1; band <= 2; ++band) {
    const int first = band == 1 ? 1 : 4;
    const int last = band == 1 ? 3 : 8;
    float max_ratio = 0.0f;
    for (int c = 0; c < 3; ++c) {
      for (int i = first; i <= last; ++i) max_ratio = std::max(max_ratio, std::fabs(ratio[c][i]));
    }
    const float rmax = band_range_max(band);
    int k = 0;
    if (max_ratio > 0.0f) {
      k = static_cast<int>(std::ceil(std::min(max_ratio, rmax) / rmax * 255.0f));
      k = std::clamp(k, 1, 255);
    }
    out[5 + band] = static_cast<std::uint8_t>(k);
    range[band] = static_cast<float>(k) / 255.0f * rmax;
  }
  for (int c = 0; c < 3; ++c) {
    for (int i = 1; i < kShCoeffCount; ++i) {
      const int band = i < 4 ? 1 : 2;
      int q = 0;
      if (range[band] > 0.0f) {
        q = static_cast<int>(std::lround(ratio[c][i] / range[band] * 127.0f));
        q = std::clamp(q, -127, 127);
      }
      out[8 + 8 * c + (i - 1)] = static_cast<std::uint8_t>(static_cast<std::uint8_t>(q & 0xff));
    }
  }
}
RadianceSh decode_compact32(const std::uint8_t* in) {
  RadianceSh sh;
  const float range1 = static_cast<float>(in[6]) / 255.0f * kCompactRange1;
  const float range2 = static_cast<float>(in[7]) / 255.0f * kCompactRange2;
  for (int c = 0; c < 3; ++c) {
    const float c0 = half_to_float(get_u16(in + 2 * c));
    sh.at(c, 0) = c0;
    for (int i = 1; i < kShCoeffCount; ++i) {
      const std::uint8_t byte = in[8 + 8 * c + (i - 1)];
      int q = byte < 128 ? static_cast<int>(byte) : static_cast<int>(byte) - 256;
      q = std::max(q, -127);
      const float range = i < 4 ? range1 : range2;
      sh.at(c, i) = static_cast<float>(q) / 127.0f * range * c0;
    }
  }
  return sh;
}

}  // namespace

const char* to_string(ShEncoding e) {
  switch (e) {
    case ShEncoding::float32: return "float32";
    case ShEncoding::half: return "half";
    case ShEncoding::compact32: return "compact32";
  }
  return "unknown";
}

std::optional<ShEncoding> sh_encoding_from_string(std::string_view name) {
  for (const ShEncoding e : {ShEncoding::float32, ShEncoding::half, ShEncoding::compact32}) {
    if (name == to_string(e)) return e;
  }
  return std::nullopt;
}

void encode_sh(const RadianceSh& sh, ShEncoding e, std::span<std::uint8_t> out) {
  PROBEKIT_ASSERT(out.size() >= sh_encoded_size(e), "out is smaller than one encoded probe");
  switch (e) {
    case ShEncoding::float32: encode_float32(sh, out.data()); return;
    case ShEncoding::half: encode_half(sh, out.data()); return;
    case ShEncoding::compact32: encode_compact32(sh, out.data()); return;
  }
  PROBEKIT_ASSERT(false, "unknown ShEncoding");
}

RadianceSh decode_sh(ShEncoding e, std::span<const std::uint8_t> in) {
  PROBEKIT_ASSERT(in.size() >= sh_encoded_size(e), "in is smaller than one encoded probe");
  switch (e) {
    case ShEncoding::float32: return decode_float32(in.data());
    case ShEncoding::half: return decode_half(in.data());
    case ShEncoding::compact32: return decode_compact32(in.data());
  }
  PROBEKIT_ASSERT(false, "unknown ShEncoding");
  return {};
}

std::array<std::uint8_t, kShFloat32Bytes> encode_sh_float32(const RadianceSh& sh) {
  std::array<std::uint8_t, kShFloat32Bytes> out{};
  encode_float32(sh, out.data());
  return out;
}
std::array<std::uint8_t, kShHalfBytes> encode_sh_half(const RadianceSh& sh) {
  std::array<std::uint8_t, kShHalfBytes> out{};
  encode_half(sh, out.data());
  return out;
}
std::array<std::uint8_t, kShCompact32Bytes> encode_sh_compact32(const RadianceSh& sh) {
  std::array<std::uint8_t, kShCompact32Bytes> out{};
  encode_compact32(sh, out.data());
  return out;
}
RadianceSh decode_sh_float32(const std::array<std::uint8_t, kShFloat32Bytes>& bytes) {
  return decode_float32(bytes.data());
}
RadianceSh decode_sh_half(const std::array<std::uint8_t, kShHalfBytes>& bytes) { return decode_half(bytes.data()); }
RadianceSh decode_sh_compact32(const std::array<std::uint8_t, kShCompact32Bytes>& bytes) {
  return decode_compact32(bytes.data());
}

void encode_sh_array(std::span<const RadianceSh> sh, ShEncoding e, std::span<std::uint8_t> out) {
  const std::size_t size = sh_encoded_size(e);
  PROBEKIT_ASSERT(out.size() >= sh.size() * size, "out is smaller than the encoded probes");
  for (std::size_t k = 0; k < sh.size(); ++k) encode_sh(sh[k], e, out.subspan(k * size, size));
}

void decode_sh_array(ShEncoding e, std::span<const std::uint8_t> in, std::span<RadianceSh> out) {
  const std::size_t size = sh_encoded_size(e);
  PROBEKIT_ASSERT(in.size() >= out.size() * size, "in is smaller than the encoded probes");
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = decode_sh(e, in.subspan(k * size, size));
}

bool sh_all_finite(const RadianceSh& sh) {
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) {
      if (!std::isfinite(sh.at(c, i))) return false;
    }
  }
  return true;
}

}  // namespace probekit
