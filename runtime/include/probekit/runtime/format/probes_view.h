// A .probes file used where it lies: the world as a WorldView over the file's bytes.
//
// ProbesView::open runs every check read_probes runs (structure, limits, CRCs, validate_world's
// invariants, every probe finite) and then, instead of copying the probes and validity bits
// into vectors, describes them where they are: each VolumeView points into the PRBS and VALD
// sections. Build a WorldLookup on view.world() and a game samples straight from the file's
// memory (read, or mapped by the caller):
//
//   std::vector<std::uint8_t> bytes = ...;                     // or an mmap'd file
//   Result<ProbesView> view = ProbesView::open(bytes, "level.probes");
//   if (!view) return view.error();
//   WorldLookup lookup(view->world());                          // reads float32 probes in place
//
// What the view allocates (through `memory`, the default resource when null): one VolumeView
// (about 120 bytes) a volume, one EnvironmentMapView (32 bytes) a map, and the override lights of
// volumes that have any, decoded (LightingOverrides, std::vector storage). Names and paths are
// string_views into the file. Nothing proportional to the probe count.
//
// Lifetime: the bytes must outlive the view and every lookup built on it, and must not change.
// The view may be moved (a move keeps its arrays where they are), not copied. The lookup reads
// float32 volumes in place when the bytes are 4-byte aligned (a std::vector's data, a mapped file)
// on a little-endian host, and decodes half and compact32 volumes into its own memory.
#pragma once

#include <cstdint>
#include <memory_resource>
#include <span>
#include <string_view>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/runtime/world/world_view.h"

namespace probekit {

namespace detail {
class ProbesReader;
}

class ProbesView {
 public:
  // Checks the bytes as read_probes does (safe on any bytes); `name` goes into errors.
  static Result<ProbesView> open(std::span<const std::uint8_t> bytes, std::string_view name = "<memory>",
                                 ProbesFileInfo* info = nullptr, const ProbesReadOptions& options = {},
                                 std::pmr::memory_resource* memory = nullptr);

  ProbesView(ProbesView&&) noexcept = default;
  ProbesView(const ProbesView&) = delete;
  ProbesView& operator=(const ProbesView&) = delete;
  ProbesView& operator=(ProbesView&&) = delete;

  const WorldView& world() const { return view_; }
  std::span<const std::uint8_t> bytes() const { return bytes_; }
  // The view's own memory (the arrays above), not counting the file.
  std::size_t memory_bytes() const;

 private:
  friend class detail::ProbesReader;
  ProbesView(std::span<const std::uint8_t> bytes, std::pmr::memory_resource* memory);

  std::span<const std::uint8_t> bytes_;
  std::pmr::vector<VolumeView> volumes_;
  std::pmr::vector<EnvironmentMapView> maps_;
  std::pmr::vector<LightingOverrides> overrides_;  // reserved once: VolumeView::overrides points here
  WorldView view_;
};

}  // namespace probekit
