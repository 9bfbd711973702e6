// probekit runtime, area world: the baked probe world a game lights its dynamic objects from,
// and the lookup that answers "what light arrives here?" for any point.
//
// Including this header is enough to use the area; it includes every world header, core.h
// and sh.h. Read the world from a file with format.h.
//
// What is here, in reading order
//   world/volume.h          ProbeVolume: an oriented box of probes (density, validity, fade,
//                           priority, environment map, overrides); the fade curve.
//   world/visibility.h      occluder planes per probe octant: what keeps interpolation from
//                           carrying light through walls.
//   world/overrides.h       lights an artist attaches to a volume (directional, ambient,
//                           sphere, rectangle), added as SH inside it.
//   world/probe_world.h     ProbeWorld: global probe, volumes, environment maps, settings;
//                           the size limits and validate_world().
//   world/world_view.h      WorldView: a world that owns nothing (a ProbeWorld's, a .probes
//                           file's bytes through format/probes_view.h, an engine's storage);
//                           what the lookup is built from.
//   world/lookup.h          WorldLookup: the sampling rule (fade, invalid probes, layering by
//                           priority, overrides, environment-map blend) in full.
//   world/index.h           VolumeIndex: the uniform grid that finds a point's volumes.
//   world/batch_lighting.h  many objects per call; per-vertex lighting of large meshes.
//   world/time_averaging.h  frame-rate-independent smoothing of an object's lighting.
//   world/gpu_pack.h        the 3D-texture atlas and std140 constants for a shader, and a CPU
//                           model of that shader.
//
// Main entry points
//   validate_world(world)                 every invariant of the data model; an Error names the
//                                         element. Run it on worlds you built by hand.
//   WorldLookup lookup(world)             builds the index and per-volume data, once; world is
//                                         a ProbeWorld or a WorldView (ProbesView::world()).
//   lookup.sample(p) / sample_sh(p)       the SH (and EnvBlend) at a world point.
//   lookup.sample_batch(positions, ...)   many points, the same bits as one at a time.
//   sample_lighting_batch(), sample_irradiance_sh_batch(), light_vertices()   per frame.
//   TemporalSh::update(target, dt, half_life), update_temporal_sh()   smoothing over frames.
//   pack_volumes_for_gpu(world)           GpuVolumeAtlas: texels, constants, draw order.
//   lookup.explain(p)                     what contributed at p, for tools and tests.
//
// Who allocates
//   - ProbeWorld and ProbeVolume are plain data owning std::vectors (probes, validity,
//     overrides, maps); the caller builds them, or the .probes reader returns them. A WorldView
//     owns nothing: ProbesView (format) describes a file's bytes with one small record a volume.
//   - WorldLookup allocates only when it is built, and only through BuildMemory (world/index.h:
//     std::pmr resources, the default heap when null): `storage` for what it keeps, `scratch`
//     for its build's temporaries, released before the constructor returns. With caller
//     resources it makes no call to the global operator new (tested). What it keeps
//     (memory_bytes() reports it): 400 bytes a volume, the index (8 bytes a cell plus 4 bytes per
//     entry of each distinct candidate list; cells capped by VolumeIndexSettings::max_cells),
//     one byte per probe of each volume that has invalid probes, one per probe of each volume
//     with probe visibility (whose plane words it reads where they lie), and 108 bytes per probe of the
//     volumes it cannot read in place (half and compact32 volumes, or float32 bytes that are not
//     4-byte aligned), which it decodes. Float32 probes are read where they lie: the world or
//     the file's bytes must outlive the lookup and not change (rebuild the lookup after an
//     edit); a temporary ProbeWorld is refused at compile time.
//   - Sampling allocates nothing, except explain(). sample_batch and the batch_lighting
//     functions write into the caller's spans and use stack only. The deepest stack measured
//     over every path, light_vertices over sample_batch (GCC 12 -O2, x86-64): 10.6 KiB with
//     the AVX2 kernels, 7.0 KiB portable (7.4 KiB with overrides); 15.5 KiB counting glibc's
//     thread descriptor and TLS, which sit at the top of a thread's stack. So they run on a
//     16 KiB job-thread stack (a test runs them on one). The AVX2 path of sample_batch takes points 128 at a time on that
//     stack; given WorldLookup::kSampleBatchScratchBytes (32 KiB) of caller scratch, it takes
//     them 1024 at a time, which groups scattered objects of one cell better: a frame of 8000
//     objects scattered over four players' stretches of track is 1.4x faster with scratch
//     (docs/benchmarks.md). The results are the same bits either way.
//   - pack_volumes_for_gpu returns a GpuVolumeAtlas owning its texel and constant vectors.
//   - TemporalSh is 112 bytes of state, one per object; update_temporal_sh works on the
//     caller's arrays.
//
// Untrusted data and caller contracts
//   - validate_world is safe on any contents: it is what the readers run on untrusted data
//     after parsing, and the limits it enforces (kMaxVolumes, kMaxProbesPerVolume, ...) bound
//     what a forged file can make a reader allocate.
//   - A WorldLookup needs a world that passes validate_world (asserted when PROBEKIT_ASSERTS is
//     on); give it worlds or views from the readers, or validate your own (validate_world takes
//     a ProbeWorld or a WorldView). Any point is then safe: a non-finite
//     p gives the global probe.
//   - Caller contracts (asserted): output spans as long as the inputs (env_out may be empty);
//     equal span lengths for light_vertices and update_temporal_sh; box and priority spans of
//     equal length for VolumeIndex::build. Normals must be unit length.
//   - pack_volumes_for_gpu checks the world with validate_world and returns an Error (naming
//     the limit) when the atlas does not fit GpuPackSettings::max_texture_size.
//
// Thread safety
//   - A built WorldLookup (and its VolumeIndex) is immutable: every sampling call is const,
//     and any number of threads may share one lookup. A game may split one batch over its own
//     job threads, one sub-span each, and gets the same results as one call.
//   - ProbeWorld may be read from many threads, never written while a lookup uses it.
//   - TemporalSh and the history arrays of update_temporal_sh are mutable state: one per
//     object, updated by one thread at a time (different objects on different threads is fine).
//
// SIMD dispatch (core.h says how kernels are chosen)
//   A lookup takes its choice from cpu_features() when it is built and keeps it. Within one
//   lookup, sample, sample_to, sample_batch, sample_without_index and explain give the same
//   bits. A lookup built with the AVX2 kernels differs from a portable one only by FMA
//   rounding in the probe sums; the environment-map weights are the same bits on both.
//   docs/probe-world.md, "Performance", says how the fast paths keep the general rule's bits.
//
// Units and conventions (docs/conventions.md; the rule and its reasoning in docs/probe-world.md)
//   glTF frame, metres. A volume's probes sit at -h + 2h i / (n - 1) per local axis (one probe
//   at the centre for n = 1), stored x fastest, then y, then z. Probes are RadianceSh in the
//   scene's radiance unit; overrides give directional lights by their illuminance (lux).
//   Lighting is continuous everywhere: across faces, fades, validity regions and overlaps
//   (the one exception: more than kMaxEnvBlend environment maps meeting at one point).
#pragma once

#include "probekit/runtime/core.h"
#include "probekit/runtime/sh.h"
#include "probekit/runtime/world/batch_lighting.h"
#include "probekit/runtime/world/gpu_pack.h"
#include "probekit/runtime/world/index.h"
#include "probekit/runtime/world/lookup.h"
#include "probekit/runtime/world/overrides.h"
#include "probekit/runtime/world/probe_world.h"
#include "probekit/runtime/world/time_averaging.h"
#include "probekit/runtime/world/visibility.h"
#include "probekit/runtime/world/volume.h"
#include "probekit/runtime/world/world_view.h"
