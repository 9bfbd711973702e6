// probekit::hdr: the pixels of an HDR render target. Codecs for the 32-bit (and 64-bit) HDR
// formats games render to, pre-exposure, average luminance and eye adaptation, and tone mapping
// to 8-bit sRGB for the display.
//
// A separate library from probekit::runtime: a game that only lights objects from probes does
// not link it. It depends on runtime's core alone (Vec3, cpu_features, binary16) and, like the
// runtime, on nothing outside the C++ standard library. Link probekit::hdr; including this
// header is enough to use it (it includes every hdr header and core/half.h).
//
// What is here, in reading order
//   hdr/formats.h      HdrFormat and the property table (range, precision, blending,
//                      filtering, decode cost, preferred average) as data, and hdr_encode /
//                      hdr_decode: one interface over every codec. Start here.
//   The codecs, one header each, each with its exact bit layout, clamp rules and error bound:
//   hdr/srgb.h (RGBA8 sRGB, the LDR baseline), hdr/rgbm.h (RGBM, linear and gamma 2),
//   hdr/logluv.h (LogLuv in RGBA8), hdr/ward_logluv.h (Ward's LogLuv32), hdr/ps3luv.h (sqrt
//   luminance + u'v'), hdr/7e3.h (Xbox 360 R10G10B10_7E3_A2), hdr/r11g11b10f.h,
//   hdr/rgb9e5.h (shared exponent), hdr/rgbe.h (Radiance RGBE); RGBA16F is
//   probekit/runtime/core/half.h.
//   hdr/exposure.h     PreExposure: scale scene colour so the frame's average lands where the
//                      target's format is precise, and undo it before tone mapping.
//   hdr/luminance.h    luminance(), log_average(), luminance histograms with a percentile
//                      average, adapt_luminance() and EyeAdaptation.
//   hdr/tonemap.h      Reinhard (plain and with a white point), Hable, two ACES fits, their
//                      inverses, and tonemap_to_srgb8(): exposure, operator, sRGB8.
//
// Main entry points
//   encode_<format>(rgb) / decode_<format>(word)     one pixel (Vec3 <-> uint32).
//   encode_<format>(rgb_span, word_span), decode_...  batched, bit-identical to the scalar ones.
//   hdr_encode(format, rgb, words), hdr_decode(...)   any format by HdrFormat.
//   hdr_format_info(format), hdr_format_from_string(name), to_string(format)   properties; names.
//   PreExposure::exposure() / end_frame(measured)     per frame.
//   histogram_average_luminance(build_luminance_histogram(rgb))   auto-exposure input.
//   EyeAdaptation::update(measured, dt)               per frame.
//   tonemap_to_srgb8(rgb, exposure, settings)         to the display, scalar or batched.
//
// Who allocates
//   The caller. Every codec, the uniform interface, apply_pre_exposure and the batched tone
//   mapping read and write the caller's buffers (interleaved RGB floats, one word per pixel;
//   words_per_pixel() for the uniform interface). The library keeps only small constant tables
//   (sRGB, the LogLuv family's constants and decode tables, the ACES matrix inverses), built
//   on first use.
//   build_luminance_histogram returns a LuminanceHistogram owning its counts.
//
// Untrusted data and caller contracts
//   - Safe on any values: every codec defines its result for every float (NaN, +-Inf,
//     negatives, denormals) and every 32-bit word; the luminance averages skip and count
//     pixels with a NaN or Inf channel; PreExposure and EyeAdaptation ignore a measurement that
//     is not finite or not positive; tone mapping counts NaN and negative input as 0.
//   - Caller contracts (asserted): rgb spans hold 3 floats per pixel and match the word span
//     (words_per_pixel(format) words a pixel for hdr_encode / hdr_decode); RGBM's range in
//     (0, 65536]; a histogram of at least one bin with max_log2 > min_log2; percentiles
//     0 <= low < high <= 100; a positive white point; log_average's delta > 0. Buffers must not
//     overlap, except that apply_pre_exposure may work in place.
//   - The codecs assume the default rounding mode (round to nearest even).
//
// Thread safety
//   Every function is pure (the first-use tables are function-local statics, initialised
//   once whichever thread gets there first), so codecs and tone mapping may run on any number
//   of threads at once. PreExposure and EyeAdaptation are per-view state: keep one per camera
//   or split-screen view, updated by one thread at a time.
//
// SIMD dispatch (probekit/runtime/core.h says how kernels are chosen)
//   Every codec's batched functions have AVX2 kernels (F16C for RGBA16F through binary16). They
//   perform the scalar reference's IEEE operations in the same order, so the results are equal
//   bit for bit; the library is compiled without FMA contraction for that reason, and the
//   LogLuv family computes log2 with its own polynomial in both paths instead of libm.
//   Exposure, luminance and tone mapping are portable code only.
//
// Units and conventions (docs/conventions.md; docs/hdr.md for the format study)
//   Colour is linear Rec.709, scene-referred; luminance Y = 0.2126 R + 0.7152 G + 0.0722 B.
//   Packed words are little-endian uint32 (bit 0 least significant); RGBA8 formats hold R in
//   bits 0-7 up to A in bits 24-31. Tone-mapped output is display-referred [0, 1]. How the
//   formats compare on real images, where pre-exposure should put each format's average, how
//   the codecs relate to DirectXMath, DirectXTex and Imath, and their speed: docs/hdr.md and
//   docs/benchmarks.md.
#pragma once

#include "probekit/hdr/7e3.h"
#include "probekit/hdr/exposure.h"
#include "probekit/hdr/formats.h"
#include "probekit/hdr/logluv.h"
#include "probekit/hdr/luminance.h"
#include "probekit/hdr/ps3luv.h"
#include "probekit/hdr/r11g11b10f.h"
#include "probekit/hdr/rgb9e5.h"
#include "probekit/hdr/rgbe.h"
#include "probekit/hdr/rgbm.h"
#include "probekit/hdr/srgb.h"
#include "probekit/hdr/tonemap.h"
#include "probekit/hdr/ward_logluv.h"
#include "probekit/runtime/core/half.h"
