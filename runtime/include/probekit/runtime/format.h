// probekit runtime, area format: the .probes file (a baked probe world in one little-endian
// binary file), its CRC-32, and whole-file reads and crash-safe writes.
//
// Including this header is enough to use the area; it includes every format header, core.h,
// sh.h and world.h (a file holds a ProbeWorld).
//
// What is here, in reading order
//   format/probes_file.h  write_probes / read_probes (memory) and write_probes_file /
//                         read_probes_file (files); the sections and what a reader checks.
//   format/probes_view.h  ProbesView: the same checks, then the world described where it lies
//                         in the bytes (a WorldView a lookup is built on), nothing copied.
//   format/crc32.h        crc32(): the zlib/PNG CRC each section carries.
//   format/file_io.h      read_file (with a size cap) and write_file_atomic (temporary file
//                         in the target's folder, then a rename).
// The byte-exact specification, for readers in other engines: docs/probes-file-format.md.
//
// Main entry points
//   read_probes(bytes, name, info, options)     Result<ProbeWorld> from memory.
//   read_probes_file(path, info, options)       the same from a file (one read).
//   write_probes(world, options)                Result<bytes>; per-volume probe encodings.
//   write_probes_file(path, world, options)     the same, written atomically.
//   ProbesView::open(bytes, name, ...)          Result<ProbesView>; view.world() for a lookup.
//   ProbesFileInfo                              version, sections and encodings of a file.
//
// Who allocates
//   The library: read_probes returns a ProbeWorld owning its vectors, write_probes a
//   std::vector of bytes, read_file the file's bytes. The reader checks every count, offset
//   and size against the file length and the limits of world/probe_world.h before it
//   allocates, and probe blocks may not overlap, so what it allocates stays within a small
//   multiple of the file's size. read_file refuses files above max_bytes (4 GiB by default).
//   read_probes copies every probe into the world's vectors. ProbesView copies none: it keeps
//   one VolumeView (128 bytes) a volume and an EnvironmentMapView a map, through a
//   std::pmr resource of the caller's choice, plus the decoded override lights; names, paths,
//   probes and validity bits stay in the bytes, which must outlive the view and its lookups.
//   A lookup on the view reads float32 probes in place (bytes 4-byte aligned, as a
//   std::vector's data or a mapped file are) and decodes half and compact32 volumes.
//
// Untrusted data and caller contracts
//   - read_probes and ProbesView::open are safe on any bytes (it is fuzzed and tested with every truncated length
//     and with bit flips): every section's CRC is checked (unless ProbesReadOptions::verify_crc
//     is off), the structure is checked field by field, and the assembled world must pass
//     validate_world. Any violation is an Error naming the file, the section and the problem;
//     the reader never crashes and never reads out of bounds. read_probes_file adds only the
//     file read. crc32 is safe on any bytes.
//   - write_probes fails, writing nothing, when the world fails validate_world or
//     per_volume_encoding has the wrong size; it is deterministic (same world and options,
//     same bytes).
//   - File errors (missing file, a directory, over the size cap, a failed write or rename) come
//     back as an Error with the file name; write_file_atomic never leaves a damaged file where
//     a good one was, and removes its temporary file on failure.
//
// Thread safety
//   Reading, writing and checksumming may run on any number of threads at once: nothing here
//   keeps state between calls (write_file_atomic's temporary names come from an atomic
//   counter, so concurrent writes never share a temporary file). Two writes to the same target
//   each replace it whole; the last rename wins.
//
// SIMD dispatch
//   None of its own. Probe blocks are decoded with sh/storage.h, whose half decoding uses
//   core's binary16 conversion.
//
// Units and conventions (docs/conventions.md, docs/probes-file-format.md)
//   Little-endian; a magic "PKPROBES" and a version (kProbesFileVersion) in a 64-byte header;
//   sections at multiples of 64 bytes, each with a CRC-32; probes stored verbatim in an
//   sh/storage.h encoding chosen per volume (float32 108 bytes, half 54, compact32 32 a probe).
//   A float32 file on a little-endian machine can be used in place.
#pragma once

#include "probekit/runtime/core.h"
#include "probekit/runtime/format/crc32.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/probes_file.h"
#include "probekit/runtime/format/probes_view.h"
#include "probekit/runtime/sh.h"
#include "probekit/runtime/world.h"
