// libFuzzer target for the .probes reader (probekit/runtime/format/probes_file.h) and the view
// over a file's bytes (format/probes_view.h).
//
// The first input byte chooses whether CRCs are checked (most mutations would otherwise stop at
// the first CRC and never reach the structural checks); the rest is the file. Whatever the
// bytes, read_probes must return without crashing or reading out of bounds; when it accepts a
// file, the world must pass validation, serve lookups, and survive a write/read round trip, and
// ProbesView::open must accept the same bytes and sample the same lighting in place.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>

#include "probekit/runtime/format/probes_file.h"
#include "probekit/runtime/format/probes_view.h"
#include "probekit/runtime/world/lookup.h"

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
