// The .probes file: a baked probe world in one little-endian binary file.
//
// Layout (byte-exact specification in docs/probes-file-format.md): a 64-byte header (magic
// "PKPROBES", version, file size, section table offset and count, CRCs), a table of 32-byte
// section entries (tag, flags, offset, size, CRC-32), and the sections, each starting at a
// multiple of 64 bytes:
//   WRLD  world settings and the global probe
//   VOLS  one 128-byte record per volume (box, density, fade, priority, maps, block offsets)
//   PRBS  the probes of every volume, stored verbatim in an sh/storage.h encoding chosen per
//         volume when writing (float32 108 bytes, half 54, compact32 32 a probe), each volume's
//         block 16-byte aligned
//   VALD  validity bits, one per probe
//   ENVM  environment-map references (capture position, path)
//   OVRD  override lights, 64 bytes each
//   STRS  UTF-8 string pool (environment-map paths, volume names)
// Everything is fixed-size records and flat arrays: a reader maps or reads the file once and
// finds every probe by offset arithmetic; nothing is parsed per probe.
//
// Reading is safe on untrusted bytes: every count, offset and size is checked against the file
// length and against the limits in world/probe_world.h before anything is allocated (blocks may not
// overlap, so the memory a reader allocates is bounded by a small multiple of the file size),
// every section's CRC-32 is checked, and the assembled world must pass validate_world (finite
// numbers, sane boxes and densities). Any violation returns an Error naming the file, the
// section and the problem; the reader never crashes and never reads out of bounds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/sh/storage.h"
#include "probekit/runtime/world/probe_world.h"

namespace probekit {

inline constexpr std::uint32_t kProbesFileVersion = 1;
inline constexpr std::size_t kProbesHeaderBytes = 64;
inline constexpr std::size_t kProbesSectionEntryBytes = 32;
inline constexpr std::size_t kProbesSectionAlignment = 64;
inline constexpr std::size_t kProbesWorldRecordBytes = 160;
inline constexpr std::size_t kProbesVolumeRecordBytes = 128;
inline constexpr std::size_t kProbesEnvRecordBytes = 32;
inline constexpr std::size_t kProbesOverrideRecordBytes = 64;
inline constexpr std::size_t kProbesMaxSections = 64;

struct ProbesWriteOptions {
  // Encoding of every volume's probes, unless per_volume_encoding names one per volume.
  ShEncoding encoding = ShEncoding::float32;
  // Empty, or one encoding per volume (size == world.volumes.size()).
  std::vector<ShEncoding> per_volume_encoding;
};

// One section as found in a file.
struct ProbesSectionInfo {
  std::string tag;  // four characters
  std::uint32_t flags = 0;
  std::uint64_t offset = 0;
  std::uint64_t size = 0;
  std::uint32_t crc = 0;
};

// What a reader learnt about the file besides the world (probekit inspect shows it).
struct ProbesFileInfo {
  std::uint32_t version = 0;
  std::uint64_t file_size = 0;
  std::vector<ProbesSectionInfo> sections;
  std::vector<ShEncoding> volume_encodings;  // one per volume
};

struct ProbesReadOptions {
  // Skip the CRC checks (for a file just written by this process, or when the storage already
  // guarantees integrity). Structure and value checks still run.
  bool verify_crc = true;
};

// Serialises a world. Fails (without writing anything) when validate_world fails or
// per_volume_encoding has the wrong size. The same world and options give the same bytes.
Result<std::vector<std::uint8_t>> write_probes(const ProbeWorld& world, const ProbesWriteOptions& options = {});

// Writes a world to `path` through a temporary file in the same folder and a rename
// (write_file_atomic), so a crash never leaves a damaged world where a good one was.
// Paths as in format/file_io.h (std::filesystem::path overloads: format/file_io_fs.h).
Status write_probes_file(std::string_view path, const ProbeWorld& world, const ProbesWriteOptions& options = {});

// Reads a world from bytes. `name` is used in error messages (the file name, or "<memory>").
// `info`, when given, receives the file's layout and per-volume encodings. Safe on any bytes.
Result<ProbeWorld> read_probes(std::span<const std::uint8_t> bytes, std::string_view name = "<memory>",
                               ProbesFileInfo* info = nullptr, const ProbesReadOptions& options = {});

// Reads a world from a file (one read; files over 4 GiB are refused).
Result<ProbeWorld> read_probes_file(std::string_view path, ProbesFileInfo* info = nullptr,
                                    const ProbesReadOptions& options = {});

}  // namespace probekit
