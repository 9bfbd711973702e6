// The HDR format report behind `probekit hdr report`: every render-target format of
// probekit/hdr/formats.h measured on real images, written as a self-contained folder
// (index.html plus the SVG charts and PNG pictures it shows; open it in a browser, no server).
//
// What it measures (docs/hdr.md explains how to read it):
//  - Errors, per format, over all input images: mean and max relative error of the decoded
//    linear channel values, and the error after the display pipeline (exposure, tone mapping,
//    8-bit sRGB) in code values; with pre-exposure (the realistic case) and without.
//  - Banding, per format, with and without pre-exposure, on gray ramps: a generated smooth ramp
//    (a dim linear gradient, like a night sky) and, when found, OpenEXR's
//    GrayRampsHorizontal.exr: distinct 8-bit output levels per row and the largest step
//    between neighbouring pixels, with crops of the tone-mapped ramps.
//  - "Clamped" pictures: per image and format, the decoded, tone-mapped image beside a map
//    marking in red where the format clamped the value or lost more than 1% of it (magenta:
//    the input itself was NaN or Inf).
//  - A thumbnail of each input, with its size and its non-finite and negative channel counts.
//
// Method. Per image, the scene average is the log-average luminance (delta 1e-6) of its finite
// pixels. Display exposure = display_key / average. With pre-exposure the stored value is
// scene * pre (pre = expected_exposure / average, the steady state of PreExposure in
// hdr/exposure.h; expected_exposure is the format's preferred_average unless options say otherwise)
// and the decoded value is divided by pre again; without, the scene values are
// stored as they are. Relative errors count channel values above a floor 2^-12 times the
// average (darker values are invisible after exposure and their relative error is noise), each
// relative to max(the value, 1/256 of the pixel's brightest channel) (a channel that dim beside
// a bright one is invisible too); a finite input decoded as Inf (half overflow) counts as 100%
// and as clamped. NaN and Inf inputs are skipped and counted.
//  - Pre-exposure sweep: the mean display error of every format for several expected_exposure
//    values (sweep_exposures), on the images downscaled to at most 256 pixels wide (512 tall):
//    where each format wants the average stored.
// Every statistic but the sweep counts every pixel. The pictures are box-filtered by a whole
// factor to at most picture_width (thumbnails: thumbnail_width) wide and twice that tall; the
// page says by how much.
//
// Memory: one decoded input (12 bytes a pixel) and a few MB besides, whatever the image size.
// The image is measured in bands of rows (about 2^16 pixels each), every format in turn on a
// band, and the pictures and the sweep's copy are filtered down as the bands pass; the gray
// ramp is studied the same way. Each input is read once to check it before anything is
// written, and again when it is measured (a single input only once).
//
// Outputs appear together or not at all: everything is written into a staging folder inside
// output_dir (staging_folder.h) and moved into place at the end; a failure or a cancellation
// removes the staging folder and leaves output_dir as it was (not even created when it did
// not exist). Safe on untrusted input files: a file that cannot be read is an Error naming it,
// before anything is written; pixels may hold anything (NaN, Inf, negatives).
#pragma once

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "probekit/hdr/exposure.h"
#include "probekit/hdr/formats.h"
#include "probekit/hdr/tonemap.h"
#include "probekit/runtime/core/error.h"

namespace probekit::io {

struct HdrReportOptions {
  std::vector<std::filesystem::path> images;  // .exr or .hdr files (recognised by content)
  std::filesystem::path output_dir;           // created if missing
  // The banding study's gray-ramp image. Empty: an input named GrayRampsHorizontal.exr, if any.
  std::filesystem::path gray_ramp;
  TonemapSettings tonemap;           // the display pipeline's operator (ACES, Hill's fit)
  float display_key = 0.18f;         // the scene average maps to this before tone mapping
  PreExposureSettings pre_exposure;  // min/max clamps; expected_exposure when not per format
  // Pre-expose each format to the average its table entry prefers (HdrFormatInfo::
  // preferred_average), so every format is measured at its best; false: pre_exposure's
  // expected_exposure for all of them.
  bool per_format_pre_exposure = true;
  int picture_width = 384;  // largest width of each half of a clamped picture
  int thumbnail_width = 256;
  std::vector<float> sweep_exposures = {1.0f / 256, 1.0f / 64, 1.0f / 16, 0.25f, 1.0f, 4.0f, 16.0f};
  std::function<void(const std::string&)> progress;  // one line per step (the CLI prints to stderr)
};

// Errors of one format over all images, one pipeline (with or without pre-exposure).
struct HdrFormatErrors {
  double mean_relative = 0;  // over channel values above the floor
  double max_relative = 0;
  double mean_code = 0;  // display error: max |code difference| over R, G, B, averaged over pixels
  int max_code = 0;
  std::size_t values = 0;          // channel values counted in the relative errors
  std::size_t pixels = 0;          // pixels counted in the display error
  std::size_t clamped_pixels = 0;  // pixels with a channel outside the format's range
  std::size_t lossy_pixels = 0;    // pixels with a channel off by more than 1% (clamped included)
};

struct HdrBandingResult {
  std::string ramp;        // "smooth ramp" or the ramp image's file name
  double mean_levels = 0;  // distinct 8-bit green levels per row, averaged over the rows
  int max_step = 0;        // largest code step between horizontal neighbours (any row)
};

struct HdrReportFormat {
  HdrFormat format;
  HdrFormatErrors raw;                  // scene values stored as they are
  HdrFormatErrors pre_exposed;          // stored pre-exposed (the renderer's pipeline)
  std::vector<double> sweep_mean_code;  // per sweep_exposures entry: mean display error (codes)
  std::vector<HdrBandingResult> banding_raw, banding_pre_exposed;  // per ramp
};

struct HdrReportImage {
  std::string path;
  int width = 0, height = 0;
  std::size_t nan_values = 0, inf_values = 0, negative_values = 0;
  std::size_t nonfinite_pixels = 0;  // pixels with at least one NaN or Inf channel
  float log_average = 0;             // scene average luminance (finite pixels)
  float max_value = 0;               // largest finite channel value
};

struct HdrReportSummary {
  std::vector<HdrReportImage> images;
  std::vector<HdrReportFormat> formats;             // hdr_format_table() order
  std::vector<HdrBandingResult> banding_reference;  // the float pipeline (no codec), per ramp
  std::vector<std::string> files;                   // written, relative to output_dir; index.html first
};

// Reads every image, measures every format, writes the report. Fails (an Error, with nothing
// written) when an image cannot be read, no image is given, or a file cannot be written. cancel,
// when given, is polled between bands and images: once it is raised the report stops with an
// Error of kind cancelled, naming output_dir, and writes nothing.
Result<HdrReportSummary> write_hdr_report(const HdrReportOptions& options,
                                          const std::atomic<bool>* cancel = nullptr);

}  // namespace probekit::io
