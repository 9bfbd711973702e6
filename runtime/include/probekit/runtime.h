// probekit::runtime: baked L2 spherical-harmonics light probes for a game engine. What a game
// links to light its dynamic objects: the SH math, the probe world and its lookup, and the
// .probes file. C++20 and the standard library only; no exception leaves it for bad data.
//
// Including this header is enough to use the whole runtime. It is four areas, each with a
// manual header to read first, in this order:
//   probekit/runtime/core.h    math types, errors (Result), checked byte ranges, binary16, CPU
//                              features, the version; the rules every area follows.
//   probekit/runtime/sh.h      L2 SH: basis, evaluation, lights, rotation, ringing control,
//                              projection of environment maps, probe storage encodings.
//   probekit/runtime/world.h   the probe world (volumes, overrides, environment maps), its
//                              lookup, batch and per-vertex lighting, time averaging, GPU packing.
//   probekit/runtime/format.h  the .probes reader and writer, CRC-32, whole-file I/O.
//
// The HDR render-target codecs, exposure, luminance and tone mapping are a separate library,
// probekit::hdr (manual: probekit/hdr.h), which depends on runtime's core only. Link
// probekit::runtime (and probekit::hdr if you use it) from find_package(probekit).
//
// Conventions for all of it: docs/conventions.md (glTF frame, linear Rec.709 colour, the SH
// basis, cube-map and lat-long layouts, little-endian files).
#pragma once

#include "probekit/runtime/core.h"
#include "probekit/runtime/format.h"
#include "probekit/runtime/sh.h"
#include "probekit/runtime/world.h"
