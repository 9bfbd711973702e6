// Uses an installed probekit the way a game engine would: headers from the install prefix
// through the manual headers only, the two static libraries, nothing else. One thing from each
// area of probekit::runtime and from probekit::hdr, each checked; the exit code is the number
// of failed checks, so a wrong result fails the install.consumer test.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "probekit/hdr.h"
#include "probekit/runtime.h"

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "consumer: FAILED: %s\n", what);
    ++failures;
  }
}

bool near(float a, float b, float tolerance) { return std::fabs(a - b) <= tolerance; }

// A world of one 2 x 2 x 2 volume filled with constant radiance, over a black global probe.
probekit::ProbeWorld one_volume_world(const probekit::RadianceSh& fill) {
  probekit::ProbeWorld world;
  const probekit::OrientedBox box{{1.0f, 2.0f, 3.0f}, probekit::Quat{}, {4.0f, 2.0f, 4.0f}};
  world.volumes.push_back(probekit::make_probe_volume(box, {2, 2, 2}, {1.0f, 1.0f, 1.0f}, fill));
  world.volumes[0].name = "consumer";
  return world;
}

}  // namespace

int main() {
  using namespace probekit;

  // core: binary16 round trip and the version.
  check(half_to_float(float_to_half(2.0f)) == 2.0f, "half round trip of 2");
  check(float_to_half(1.0f) == 0x3C00u, "half bits of 1");
  check(std::strcmp(PROBEKIT_VERSION_STRING, version_string()) == 0,
        "the installed version macros describe the installed library");

  // sh: constant radiance L gives irradiance pi L at every normal (white furnace).
  const RadianceSh ambient = sh_ambient_light({0.5f, 1.0f, 2.0f});
  const Vec3 e = eval_irradiance(convolve_cosine(ambient), normalize(Vec3{1.0f, 1.0f, 0.0f}));
  check(near(e.x, 0.5f * kPi, 1e-5f) && near(e.y, kPi, 1e-5f) && near(e.z, 2.0f * kPi, 1e-5f),
        "irradiance of ambient light is pi L");

  // world: the lookup inside the volume returns its (constant) probes; outside, the global probe.
  const ProbeWorld world = one_volume_world(ambient);
  check(validate_world(world).ok(), "the one-volume world validates");
  const WorldLookup lookup(world);
  const RadianceSh inside = lookup.sample_sh({1.0f, 2.0f, 3.0f});
  bool inside_ok = true;
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < kShCoeffCount; ++i) inside_ok = inside_ok && near(inside.at(c, i), ambient.at(c, i), 1e-5f);
  }
  check(inside_ok, "lookup at the volume's centre gives its probes");
  check(lookup.sample_sh({100.0f, 0.0f, 0.0f}) == RadianceSh{}, "lookup outside every volume gives the global probe");

  // format: a .probes round trip in memory, lossless with float32 probes.
  const Result<std::vector<std::uint8_t>> bytes = write_probes(world);
  check(bytes.ok(), "write_probes succeeds");
  if (bytes.ok()) {
    ProbesFileInfo info;
    const Result<ProbeWorld> back = read_probes(*bytes, "<memory>", &info);
    check(back.ok(), "read_probes reads what write_probes wrote");
    if (back.ok()) {
      check(back->volumes.size() == 1 && back->volumes[0].probes == world.volumes[0].probes &&
                back->volumes[0].box == world.volumes[0].box && back->volumes[0].name == "consumer",
            "the world read back equals the one written");
      check(info.version == kProbesFileVersion, "the file has the current version");
    }
    // The same bytes used in place: the lookup reads the file's float32 probes.
    const Result<ProbesView> view = ProbesView::open(*bytes, "<memory>");
    check(view.ok(), "ProbesView opens what write_probes wrote");
    if (view.ok()) {
      const WorldLookup in_place(view->world());
      check(in_place.sample_sh({1.0f, 2.0f, 3.0f}) == inside, "a lookup on the view samples like one on the world");
    }
    std::vector<std::uint8_t> damaged = *bytes;
    damaged.resize(damaged.size() / 2);
    check(!read_probes(damaged).ok(), "a truncated file is an error, not a crash");
  }

  // hdr: an exactly representable colour survives R11G11B10F, directly and through the uniform
  // interface; the display pipeline maps black to opaque black and saturates a bright white.
  const Vec3 colour{1.0f, 0.5f, 0.25f};
  const Vec3 decoded = decode_r11g11b10f(encode_r11g11b10f(colour));
  check(decoded == colour, "R11G11B10F round trip of a representable colour");
  const auto format = hdr_format_from_string("r11g11b10f");
  check(format.has_value(), "the format table knows r11g11b10f");
  if (format) {
    const float rgb[3] = {colour.x, colour.y, colour.z};
    std::uint32_t word = 0;
    float rgb_back[3] = {};
    hdr_encode(*format, rgb, std::span<std::uint32_t>(&word, 1));
    hdr_decode(*format, std::span<const std::uint32_t>(&word, 1), rgb_back);
    check(word == encode_r11g11b10f(colour) && rgb_back[0] == 1.0f && rgb_back[2] == 0.25f,
          "hdr_encode / hdr_decode equal the codec");
  }
  const TonemapSettings tonemap{};
  check(tonemap_to_srgb8(Vec3{}, 1.0f, tonemap) == 0xFF000000u, "tone-mapped black is opaque black");
  check(tonemap_to_srgb8(Vec3{1e6f, 1e6f, 1e6f}, 1.0f, tonemap) == 0xFFFFFFFFu, "tone-mapped bright white saturates");

  std::printf("probekit %s: %zu-byte probe, %zu-byte file, %d failed checks\n", version_string(), sizeof(RadianceSh),
              bytes.ok() ? bytes->size() : std::size_t{0}, failures);
  return failures;
}
