// libFuzzer target for the .probes reader (probekit/runtime/format/probes_file.h) and the view
// over a file's bytes (format/probes_view.h).
//
// The first input byte chooses whether CRCs are checked (most mutations would otherwise stop at
// the first CRC and never reach the structural checks); the rest is the file. Whatever the
// bytes, read_probes must return without crashing or reading out of bounds; when it accepts a
// file, the world must pass validation, serve lookups, and survive a write/read round trip, and
// ProbesView::open must accept the same bytes and sample the same lighting in place.
// Seeds (PROBEKIT_FUZZ_SEEDS, fuzz_util.h): a small hand-built world in every probe encoding,
// with CRC checking on and off; fuzz/run.sh adds examples/worlds converted when it can.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <string>

#include "fuzz_util.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/runtime/format/probes_view.h"
#include "probekit/runtime/world/lookup.h"

void probekit::fuzz::write_seeds(SeedWriter& seeds) {
  ProbeWorld world;
  world.global_probe.at(0, 0) = 1.0f;
  world.environment_maps.push_back({"env/hall.exr", {0.0f, 1.5f, 0.0f}});
  for (int v = 0; v < 2; ++v) {
    ProbeVolume vol;
    vol.name = "v" + std::to_string(v);
    vol.box.centre = {3.0f * static_cast<float>(v), 0.0f, 0.0f};
    vol.box.rotation = v == 0 ? Quat{} : Quat{0.0f, 0.38268343f, 0.0f, 0.9238795f};
    vol.box.half_extents = {2.0f, 1.0f, 1.0f};
    vol.density = {3, 2, 1 + static_cast<std::uint32_t>(v)};
    vol.priority = v;
    vol.environment_map = v == 1 ? 0 : kNoEnvironmentMap;
    vol.probes.resize(vol.density.count());
    for (std::size_t p = 0; p < vol.probes.size(); ++p) {
      for (int c = 0; c < 3; ++c) vol.probes[p].at(c, static_cast<int>(p % 9)) = 0.25f * static_cast<float>(c + 1);
    }
    vol.validity.assign(vol.probes.size(), 1);
    vol.validity[1] = 0;
    world.volumes.push_back(vol);
  }
  for (const auto& [name, encoding] : {std::pair<const char*, ShEncoding>{"float32", ShEncoding::float32},
                                       {"half", ShEncoding::half},
                                       {"compact32", ShEncoding::compact32}}) {
    ProbesWriteOptions options;
    options.encoding = encoding;
    const auto bytes = write_probes(world, options);
    PROBEKIT_FUZZ_CHECK(bytes.ok());
    seeds.write(std::string("small.") + name + ".crc", *bytes, 1);
    seeds.write(std::string("small.") + name + ".nocrc", *bytes, 0);
  }
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  probekit::ProbesReadOptions options;
  options.verify_crc = (data[0] & 1u) != 0;
  const std::span<const std::uint8_t> file(data + 1, size - 1);
  probekit::ProbesFileInfo info;
  probekit::Result<probekit::ProbeWorld> world = probekit::read_probes(file, "fuzz.probes", &info, options);
  probekit::Result<probekit::ProbesView> view = probekit::ProbesView::open(file, "fuzz.probes", nullptr, options);
  if (view.ok() != world.ok()) std::abort();  // the view checks exactly what the reader checks
  if (!world.ok()) {
    if (world.error().message.empty()) std::abort();  // every failure must say why
    if (view.error().kind != world.error().kind) std::abort();
    return 0;
  }
  if (!probekit::validate_world(*world).ok()) std::abort();
  const probekit::WorldLookup lookup(*world);
  const probekit::WorldLookup in_place(view->world());
  // A few lookups at probe positions and box centres of the accepted world, the same from both.
  for (std::size_t v = 0; v < world->volumes.size() && v < 8; ++v) {
    const probekit::ProbeVolume& vol = world->volumes[v];
    for (const probekit::Vec3& p : {vol.box.centre, vol.probe_position(vol.density.x - 1, 0, vol.density.z - 1)}) {
      const probekit::RadianceSh a = lookup.sample(p).sh, b = in_place.sample(p).sh;
      if (std::memcmp(&a, &b, sizeof a) != 0) std::abort();  // bits: extreme probes may sum to NaN
    }
  }
  probekit::ProbesWriteOptions write;
  write.per_volume_encoding = info.volume_encodings;
  const auto bytes = probekit::write_probes(*world, write);
  if (!bytes.ok()) std::abort();
  if (!probekit::read_probes(*bytes, "rewritten").ok()) std::abort();
  return 0;
}
