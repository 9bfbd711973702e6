// Lighting many objects, and many vertices of one large object, per frame on the CPU.
//
// Objects: positions in, SH (and environment-map blends) out, for every dynamic object of every
// player's view in one call: the caller gathers the positions (world space, e.g. each object's
// bounds centre), calls once, and uploads the results. With four split-screen players the same
// object seen by two players needs one entry, not two.
//
// Vertices: one colour per object is wrong for a long or large mesh (a truck trailer half in a
// tunnel). light_vertices gives every vertex its own irradiance from the probes at its
// position, evaluated at its normal.
//
// All functions here run on WorldLookup::sample_batch (grouped lookups); they allocate nothing, and the results equal
// per-point sample() calls exactly. They are const on the lookup, so callers may split a batch across their own job
// threads (one sub-span per job) and get identical results.
#pragma once

#include <cstddef>
#include <span>

#include "probekit/runtime/core/math.h"
#include "probekit/runtime/sh/types.h"
#include "probekit/runtime/world/lookup.h"

namespace probekit {

// sh_out[k] = lookup.sample(positions[k]).sh and, when env_out is not empty,
// env_out[k] = the environment blend. sh_out.size() == positions.size(); env_out.size() is
// positions.size() or 0 (asserted). scratch: as for WorldLookup::sample_batch (a thread's
// kSampleBatchScratchBytes make scattered objects faster; the results are the same).
void sample_lighting_batch(const WorldLookup& lookup, std::span<const Vec3> positions, std::span<RadianceSh> sh_out,
                           std::span<EnvBlend> env_out = {}, std::span<std::byte> scratch = {});

// The same with the cosine lobe already folded in (convolve_cosine): what a shader that
// evaluates irradiance per pixel with one dot product per channel wants uploaded.
void sample_irradiance_sh_batch(const WorldLookup& lookup, std::span<const Vec3> positions,
                                std::span<IrradianceSh> sh_out, std::span<EnvBlend> env_out = {});

// Per-vertex lighting: irradiance_out[k] = E(normals[k]) of the lighting at positions[k]
// (RGB, irradiance units of the probes). Normals must be unit length. All spans have the same
// length (asserted). Positions and normals are in world space.
void light_vertices(const WorldLookup& lookup, std::span<const Vec3> positions, std::span<const Vec3> normals,
                    std::span<Vec3> irradiance_out);

}  // namespace probekit
