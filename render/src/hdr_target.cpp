// The render-target encodings: their GL storage, shader numbers and blend/filter behaviour.
#include "probekit/render/hdr_target.h"

#include <array>
#include <string>

#include "hdr_target.h"  // shaders/hdr_target.h: the PK_TARGET_* numbers

namespace probekit::render {
namespace {

static_assert(PK_TARGET_SRGB8 == static_cast<int>(HdrFormat::srgb8));
static_assert(PK_TARGET_RGBM == static_cast<int>(HdrFormat::rgbm));
static_assert(PK_TARGET_RGBM_GAMMA == static_cast<int>(HdrFormat::rgbm_gamma));
static_assert(PK_TARGET_LOGLUV == static_cast<int>(HdrFormat::logluv));
static_assert(PK_TARGET_PS3LUV == static_cast<int>(HdrFormat::ps3luv));
static_assert(PK_TARGET_7E3 == static_cast<int>(HdrFormat::r10g10b10_7e3));
static_assert(PK_TARGET_R11G11B10F == static_cast<int>(HdrFormat::r11g11b10f));
static_assert(PK_TARGET_RGBA16F == static_cast<int>(HdrFormat::rgba16f));

constexpr HdrTarget entry(HdrFormat f, std::string_view name, TargetFormat storage, bool blends, bool filters,
                          bool alpha_is_data) {
  return {f, name, storage, static_cast<int>(f), blends, filters, alpha_is_data};
}

constexpr std::array kTargets = {
    entry(HdrFormat::rgba16f, "rgba16f", TargetFormat::rgba16f, true, true, false),
    entry(HdrFormat::r11g11b10f, "r11g11b10f", TargetFormat::r11g11b10f, true, true, false),
    entry(HdrFormat::r10g10b10_7e3, "7e3", TargetFormat::rgb10_a2, false, false, false),
    entry(HdrFormat::rgbm, "rgbm", TargetFormat::rgba8, false, false, true),
    entry(HdrFormat::rgbm_gamma, "rgbm-gamma", TargetFormat::rgba8, false, false, true),
    entry(HdrFormat::logluv, "logluv", TargetFormat::rgba8, false, false, true),
    entry(HdrFormat::ps3luv, "ps3luv", TargetFormat::rgba8, false, false, true),
    entry(HdrFormat::srgb8, "srgb8", TargetFormat::srgb8_alpha8, true, true, false),
};

}  // namespace

std::span<const HdrTarget> hdr_targets() { return kTargets; }

const HdrTarget* find_hdr_target(HdrFormat format) {
  for (const HdrTarget& t : kTargets) {
    if (t.format == format) return &t;
  }
  return nullptr;
}

Result<HdrTarget> parse_hdr_target(std::string_view name) {
  for (const HdrTarget& t : kTargets) {
    if (t.name == name) return t;
  }
  std::string valid;
  for (const HdrTarget& t : kTargets) {
    if (!valid.empty()) valid += ", ";
    valid += t.name;
  }
  // A runtime format that is no render target (rgb9e5) gets its own words: the name is right.
  const bool known = hdr_format_from_string(name).has_value();
  return Error{"", "",
               "'" + std::string(name) + "' is " + (known ? "not a render-target format" : "not a format name") +
                   " (valid: " + valid + ")",
               ErrorKind::invalid_argument};
}

ShaderSources shader_sources_for_target(const HdrTarget& target) {
  ShaderSources sources = ShaderSources::embedded();
  sources.add("target_options.glsl", "#define PK_TARGET_FORMAT " + std::to_string(target.shader_id) + "\n");
  return sources;
}

std::array<float, 4> target_clear_value(const HdrTarget& target, const Vec3& rgb) {
  if (target.storage != TargetFormat::rgba8 && target.storage != TargetFormat::rgb10_a2) {
    return {rgb.x, rgb.y, rgb.z, 0.0f};
  }
  const float in[3] = {rgb.x, rgb.y, rgb.z};
  std::uint32_t word = 0;
  hdr_encode(target.format, in, std::span<std::uint32_t>(&word, 1));
  if (target.storage == TargetFormat::rgba8) {
    return {static_cast<float>(word & 0xffu) / 255.0f, static_cast<float>((word >> 8) & 0xffu) / 255.0f,
            static_cast<float>((word >> 16) & 0xffu) / 255.0f, static_cast<float>(word >> 24) / 255.0f};
  }
  return {static_cast<float>(word & 0x3ffu) / 1023.0f, static_cast<float>((word >> 10) & 0x3ffu) / 1023.0f,
          static_cast<float>((word >> 20) & 0x3ffu) / 1023.0f, static_cast<float>(word >> 30) / 3.0f};
}

}  // namespace probekit::render
