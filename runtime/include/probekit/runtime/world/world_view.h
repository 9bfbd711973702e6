// A probe world that owns nothing: the description WorldLookup reads.
//
// A WorldView points at probes, validity flags and overrides held elsewhere: in a ProbeWorld
// (ProbeWorldView below), in the validated bytes of a .probes file (format/probes_view.h, which
// reads nothing into vectors), or in an engine's own storage. The lookup keeps pointers into
// that storage, never into the view's arrays, so a WorldView may be a temporary; the storage
// must outlive every lookup built on it and must not change while one exists.
//
// Probes are stored as in a .probes file: density.count() probes in one of the sh/storage.h
// encodings, sh_encoded_size() bytes each, little-endian, x fastest, then y, then z. The lookup
// reads float32 probes where they lie (4-byte aligned, little-endian host) and decodes the
// others into its own memory (world/lookup.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory_resource>
#include <span>
#include <string_view>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/sh/storage.h"
#include "probekit/runtime/world/probe_world.h"
#include "probekit/runtime/world/visibility.h"

namespace probekit {

struct VolumeView {
  std::string_view name;
  OrientedBox box;
  ProbeGridDims density;
  Vec3 fade_distance{0.5f, 0.5f, 0.5f};
  std::int32_t priority = 0;
  std::int32_t environment_map = kNoEnvironmentMap;
  ShEncoding encoding = ShEncoding::float32;
  const std::uint8_t* probes = nullptr;  // probe_bytes() bytes
  // One flag per probe: a byte each (1 valid, 0 invalid), or with validity_bits one bit each,
  // least significant bit first (the .probes layout).
  const std::uint8_t* validity = nullptr;
  bool validity_bits = false;
  const LightingOverrides* overrides = nullptr;  // nullptr: none
  // nullptr, or kOctantsPerProbe little-endian u32 occluder-plane words per probe
  // (world/visibility.h), any alignment.
  const std::uint8_t* visibility = nullptr;

  std::size_t probe_count() const { return static_cast<std::size_t>(density.count()); }
  std::size_t probe_bytes() const { return probe_count() * sh_encoded_size(encoding); }
  std::size_t visibility_bytes() const { return visibility == nullptr ? 0 : probe_count() * kOctantsPerProbe * 4; }
  // Octant o's word of probe i (visibility must be set).
  std::uint32_t occluder_word(std::size_t i, int o) const {
    std::uint32_t w;
    std::memcpy(&w, visibility + (i * kOctantsPerProbe + static_cast<std::size_t>(o)) * 4, 4);
    return w;
  }
  bool is_valid(std::size_t i) const {
    return validity_bits ? ((static_cast<unsigned>(validity[i / 8]) >> (i % 8)) & 1u) != 0 : validity[i] != 0;
  }
  std::span<const std::uint8_t> probe(std::size_t i) const {
    const std::size_t stride = sh_encoded_size(encoding);
    return {probes + i * stride, stride};
  }
};

struct EnvironmentMapView {
  std::string_view path;
  Vec3 capture_position{};
};

struct WorldView {
  WorldSettings settings;
  RadianceSh global_probe{};
  std::span<const VolumeView> volumes;
  std::span<const EnvironmentMapView> environment_maps;

  std::size_t probe_count() const;
};

// Every invariant validate_world(ProbeWorld) checks, on a view, with the same element names
// ("volumes[3].probes[7]"). Reads every probe (decoding it) to check its coefficients are
// finite. Safe on any contents the view's pointers actually cover.
Status validate_world(const WorldView& world, std::string_view file = {});

// The view of one ProbeVolume (its vectors must hold density.count() entries, as validate_world
// checks): float32 probes and validity bytes where they lie.
VolumeView view_of(const ProbeVolume& volume);

// An owning copy: probes decoded to RadianceSh, validity to one byte a probe.
ProbeWorld to_probe_world(const WorldView& world);

// The view of a ProbeWorld, with the small arrays it needs (one VolumeView a volume, one
// EnvironmentMapView a map). The world must outlive it and not change; so must any lookup built
// on it, which is why a temporary world is refused.
class ProbeWorldView {
 public:
  explicit ProbeWorldView(const ProbeWorld& world, std::pmr::memory_resource* memory = nullptr);
  explicit ProbeWorldView(const ProbeWorld&& world, std::pmr::memory_resource* memory = nullptr) = delete;
  ProbeWorldView(const ProbeWorldView&) = delete;
  ProbeWorldView& operator=(const ProbeWorldView&) = delete;
  const WorldView& view() const { return view_; }

 private:
  std::pmr::vector<VolumeView> volumes_;
  std::pmr::vector<EnvironmentMapView> maps_;
  WorldView view_;
};

}  // namespace probekit
