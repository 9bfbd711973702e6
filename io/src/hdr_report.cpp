// The HDR format report (hdr_report.h): measurements of every runtime codec on real images,
// written as an HTML page with SVG charts and PNG pictures. Each image is measured in bands of
// rows, so that nothing but the decoded image itself is ever held at full size.
#include "probekit/io/hdr_report.h"

#include <algorithm>
#include <array>
#include <bitset>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "probekit/hdr/luminance.h"
#include "probekit/io/exr.h"
#include "probekit/io/hdr.h"
#include "probekit/io/image.h"
#include "probekit/io/png.h"
#include "probekit/io/staging_folder.h"
#include "probekit/io/svg_chart.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "box_downscale.h"
#include "signed_read.h"

namespace probekit::io {
namespace {

namespace fs = std::filesystem;

constexpr float kAverageDelta = 1e-6f;
constexpr float kFloorBelowAverage = 0x1p-12f;  // relative errors count values above avg * this
constexpr double kLossyRelative = 0.01;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// 0.25 -> "1/4", 4 -> "4": exposure targets are powers of two.
std::string ratio(float v) {
  if (v > 0 && v < 1) {
    const double inv = 1.0 / static_cast<double>(v);
    if (inv == std::floor(inv)) return "1/" + fmt("%g", inv);
  }
  return fmt("%g", static_cast<double>(v));
}

std::string percent(std::size_t part, std::size_t whole) {
  return whole == 0 ? "0" : fmt("%.2f", 100.0 * static_cast<double>(part) / static_cast<double>(whole));
}

Result<ImageRgb> read_image(const fs::path& path) {
  auto bytes = detail::read_signed_file(path, detail::Signature::openexr_or_radiance_hdr, kMaxReadFileBytes);
  if (!bytes) return Error{path.string(), "", bytes.error().message, bytes.error().kind};
  if (is_exr(*bytes)) {
    auto exr = read_exr_from_memory(*bytes, path.string());
    if (!exr) return exr.error();
    return std::move(exr->image);
  }
  if (is_radiance_hdr(*bytes)) return read_hdr_from_memory(*bytes, path.string());
  return Error{path.string(), "", "not an OpenEXR or Radiance HDR file"};
}

// A file-name-safe stem: letters, digits, '-' and '_' only.
std::string safe_stem(const fs::path& path) {
  std::string s;
  for (char c : path.stem().string())
    s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return s.empty() ? std::string("image") : s;
}

std::string format_file_name(HdrFormat f) { return std::string(hdr_format_info(f).name); }

struct Writer {
  fs::path dir;
  std::vector<std::string>* files = nullptr;

  Status text(const std::string& name, const std::string& content) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(content.data());
    Status s = write_file_atomic(dir / name, std::span<const std::uint8_t>(p, content.size()));
    if (s) files->push_back(name);
    return s;
  }
  Status png(const std::string& name, const ImageRgb8& image) {
    Status s = write_png(dir / name, image);
    if (s) files->push_back(name);
    return s;
  }
};

// Through a format: stored = scene * pre (NaN replaced by 0, as the renderer writes it), then
// decoded / pre, into decoded; words is scratch. The buffers are resized and reused.
void round_trip(HdrFormat f, std::span<const float> scene, float pre, std::vector<std::uint32_t>& words,
                std::vector<float>& decoded) {
  decoded.resize(scene.size());
  apply_pre_exposure(scene, pre, decoded);
  words.resize(scene.size() / 3 * words_per_pixel(f));
  hdr_encode(f, decoded, words);
  hdr_decode(f, words, decoded);
  for (float& v : decoded) v = v / pre;
}

// The display pipeline's 8-bit codes of rgb, into codes (resized).
void display(std::span<const float> rgb, float exposure, const TonemapSettings& tm, std::vector<std::uint32_t>& codes) {
  codes.resize(rgb.size() / 3);
  tonemap_to_srgb8(rgb, exposure, tm, codes);
}

std::vector<std::uint32_t> display(std::span<const float> rgb, float exposure, const TonemapSettings& tm) {
  std::vector<std::uint32_t> codes;
  display(rgb, exposure, tm, codes);
  return codes;
}

void put_codes(std::span<const std::uint32_t> codes, std::uint8_t* rgb8) {
  for (std::size_t i = 0; i < codes.size(); ++i) {
    for (std::size_t c = 0; c < 3; ++c) rgb8[3 * i + c] = static_cast<std::uint8_t>((codes[i] >> (8 * c)) & 0xffu);
  }
}

ImageRgb8 to_image8(const std::vector<std::uint32_t>& codes, int w, int h) {
  ImageRgb8 out(w, h);
  put_codes(codes, out.pixels.data());
  return out;
}

// Rows per band of an image `width` wide: about 2^16 pixels, so that the buffers of a band stay
// a few MB whatever the size of the image.
int band_rows(int width) { return std::max(1, (1 << 16) / std::max(width, 1)); }

// The band of `rows` rows from row y0.
std::span<const float> band_of(const ImageRgb& image, int y0, int rows) {
  return std::span<const float>(image.pixels)
      .subspan(image.index(0, y0), static_cast<std::size_t>(rows) * static_cast<std::size_t>(image.width) * 3);
}

// Per pixel flags for the clamped map.
enum : std::uint8_t { kFlagClamped = 1, kFlagLossy = 2, kFlagNonFinite = 4 };

struct ImageFormatStats {
  HdrFormatErrors errors;
  double sum_relative = 0, sum_code = 0;
};

void accumulate(HdrFormatErrors& into, double& sum_rel, double& sum_code, const HdrFormatErrors& add,
                double add_sum_rel, double add_sum_code) {
  sum_rel += add_sum_rel;
  sum_code += add_sum_code;
  into.values += add.values;
  into.pixels += add.pixels;
  into.max_relative = std::max(into.max_relative, add.max_relative);
  into.max_code = std::max(into.max_code, add.max_code);
  into.clamped_pixels += add.clamped_pixels;
  into.lossy_pixels += add.lossy_pixels;
}

// Errors of one format on one band of an image, one pipeline, added to s; fills flags (one a
// pixel) when given.
void measure(const HdrFormatInfo& info, std::span<const float> scene, std::span<const float> decoded,
             std::span<const std::uint32_t> ref_codes, std::span<const std::uint32_t> codes, float pre, float floor,
             ImageFormatStats& s, std::uint8_t* flags) {
  const std::size_t n = scene.size() / 3;
  for (std::size_t p = 0; p < n; ++p) {
    const float* x = &scene[3 * p];
    const float* d = &decoded[3 * p];
    if (!(std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]))) {
      if (flags) flags[p] = kFlagNonFinite;
      continue;
    }
    std::uint8_t flag = 0;
    // A channel far dimmer than the pixel's brightest is invisible beside it: its error counts
    // relative to at least 1/256 of that channel.
    const double bright = std::max({static_cast<double>(x[0]), static_cast<double>(x[1]), static_cast<double>(x[2])});
    for (int c = 0; c < 3; ++c) {
      if (x[c] * pre > info.max_value || !std::isfinite(d[c])) flag |= kFlagClamped;
      if (x[c] > floor) {
        const double rel = std::isfinite(d[c]) ? std::fabs(static_cast<double>(d[c]) - static_cast<double>(x[c])) /
                                                     std::max(static_cast<double>(x[c]), bright / 256)
                                               : 1.0;  // overflowed to Inf: lost entirely
        s.sum_relative += rel;
        s.errors.max_relative = std::max(s.errors.max_relative, rel);
        ++s.errors.values;
        if (rel > kLossyRelative) flag |= kFlagLossy;
      }
    }
    int code_error = 0;
    for (int shift = 0; shift < 24; shift += 8) {
      const int a = static_cast<int>((ref_codes[p] >> shift) & 0xffu),
                b = static_cast<int>((codes[p] >> shift) & 0xffu);
      code_error = std::max(code_error, std::abs(a - b));
    }
    s.sum_code += code_error;
    s.errors.max_code = std::max(s.errors.max_code, code_error);
    ++s.errors.pixels;
    if (flag & kFlagClamped) ++s.errors.clamped_pixels;
    if (flag != 0) ++s.errors.lossy_pixels;
    if (flags) flags[p] = flag;
  }
}

// Sum over pixels with a finite input of the largest |code difference| of R, G, B.
double code_error_sum(std::span<const float> scene, const std::vector<std::uint32_t>& ref,
                      const std::vector<std::uint32_t>& codes, std::size_t& pixels) {
  double sum = 0;
  for (std::size_t p = 0; p < ref.size(); ++p) {
    if (!(std::isfinite(scene[3 * p]) && std::isfinite(scene[3 * p + 1]) && std::isfinite(scene[3 * p + 2]))) continue;
    int e = 0;
    for (int shift = 0; shift < 24; shift += 8) {
      e = std::max(
          e, std::abs(static_cast<int>((ref[p] >> shift) & 0xffu) - static_cast<int>((codes[p] >> shift) & 0xffu)));
    }
    sum += e;
    ++pixels;
  }
  return sum;
}

// The clamped picture of one format, built band by band: the decoded image box-downscaled and
// tone-mapped (left) beside a map of the same blocks (right): magenta where an input pixel was
// not finite, red where the format clamped or lost more than 1%, else the reference in dim grey.
class ClampedPicture {
 public:
  static constexpr int kGap = 4;

  ClampedPicture(const detail::BlockGrid& grid, float exposure, const TonemapSettings& tm)
      : decoded_(grid), exposure_(exposure), tm_(tm), image_(2 * grid.out_width + kGap, grid.out_height),
        flags_(static_cast<std::size_t>(grid.out_width), 0), grey_(static_cast<std::size_t>(grid.out_width), 0.0) {
    std::fill(image_.pixels.begin(), image_.pixels.end(), std::uint8_t{255});
  }

  // One band: its decoded values, the reference's codes and the flags measure() gave its pixels.
  void add_rows(int y0, std::span<const float> decoded, std::span<const std::uint32_t> ref_codes,
                std::span<const std::uint8_t> flags) {
    decoded_.add_rows(y0, decoded, [&](int by, std::span<const float> rgb) {
      display(rgb, exposure_, tm_, codes_);
      put_codes(codes_, row_pixels(by));
    });
    const detail::BlockGrid& g = decoded_.grid();
    detail::walk_blocks(
        g, y0, static_cast<int>(flags.size() / static_cast<std::size_t>(g.width)),
        [&](int bx, std::size_t i) {
          const std::uint32_t c = ref_codes[i];
          flags_[static_cast<std::size_t>(bx)] |= flags[i];
          grey_[static_cast<std::size_t>(bx)] +=
              0.2126 * (c & 0xffu) + 0.7152 * ((c >> 8) & 0xffu) + 0.0722 * ((c >> 16) & 0xffu);
        },
        [&](int by) { put_map_row(by); });
  }

  const ImageRgb8& image() const { return image_; }

 private:
  std::uint8_t* row_pixels(int y) {
    return &image_.pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(image_.width) * 3];
  }

  void put_map_row(int by) {
    const detail::BlockGrid& g = decoded_.grid();
    std::uint8_t* right = row_pixels(by) + static_cast<std::size_t>(g.out_width + kGap) * 3;
    for (std::size_t bx = 0; bx < flags_.size(); ++bx, right += 3) {
      const auto grey = static_cast<std::uint8_t>(40 + 0.5 * grey_[bx] / g.block_pixels(static_cast<int>(bx), by));
      if (flags_[bx] & kFlagNonFinite) {
        right[0] = 255, right[1] = 0, right[2] = 255;
      } else if (flags_[bx] & (kFlagClamped | kFlagLossy)) {
        right[0] = 230, right[1] = 0, right[2] = 0;
      } else {
        right[0] = grey, right[1] = grey, right[2] = grey;
      }
    }
    std::fill(flags_.begin(), flags_.end(), std::uint8_t{0});
    std::fill(grey_.begin(), grey_.end(), 0.0);
  }

  detail::BoxDownscale decoded_;
  float exposure_;
  TonemapSettings tm_;
  ImageRgb8 image_;
  std::vector<std::uint8_t> flags_;  // the block row being gathered: OR of its pixels' flags
  std::vector<double> grey_;         // and the sum of the reference's grey
  std::vector<std::uint32_t> codes_;
};

// A gray ramp for the banding study, NaN-free.
struct Ramp {
  std::string name;  // for tables
  std::string stem;  // for file names
  ImageRgb image;
  int crop_row = 0;  // the row shown in the crops
};

Ramp smooth_ramp() {
  // A dim linear gradient from 0 to 2^-6 (a night sky): with auto-exposure it fills the display
  // range, stored as is it sits in the formats' least precise range.
  Ramp r{"smooth ramp (0 to 1/64, linear)", "smooth", ImageRgb(1024, 8), 4};
  for (int y = 0; y < r.image.height; ++y) {
    for (int x = 0; x < r.image.width; ++x) {
      const float v = (static_cast<float>(x) + 0.5f) / static_cast<float>(r.image.width) * 0x1p-6f;
      for (std::size_t c = 0; c < 3; ++c) r.image.pixels[r.image.index(x, y) + c] = v;
    }
  }
  return r;
}

// The banding of one pipeline on a ramp, counted band by band: distinct green codes per row
// (averaged over the rows at the end) and the largest step between horizontal neighbours; and
// the codes of the crop row, for its strip.
struct BandingCount {
  double levels = 0;
  int max_step = 0;
  std::vector<std::uint32_t> crop;

  void add_rows(std::span<const std::uint32_t> codes, int width, int y0, int crop_row) {
    const std::size_t w = static_cast<std::size_t>(width);
    for (std::size_t r = 0; r < codes.size() / w; ++r) {
      const std::span<const std::uint32_t> row = codes.subspan(r * w, w);
      std::bitset<256> seen;
      int previous = -1;
      for (const std::uint32_t c : row) {
        const int g = static_cast<int>((c >> 8) & 0xffu);
        seen.set(static_cast<std::size_t>(g));
        if (previous >= 0) max_step = std::max(max_step, std::abs(g - previous));
        previous = g;
      }
      levels += static_cast<double>(seen.count());
      if (y0 + static_cast<int>(r) == crop_row) crop.assign(row.begin(), row.end());
    }
  }

  HdrBandingResult result(const std::string& ramp, int height) const {
    return {ramp, levels / std::max(height, 1), max_step};
  }
};

// One row of a ramp's codes, magnified to a strip (width x 24).
ImageRgb8 strip(std::span<const std::uint32_t> row, int height = 24) {
  ImageRgb8 out(static_cast<int>(row.size()), height);
  for (std::size_t y = 0; y < static_cast<std::size_t>(height); ++y) put_codes(row, &out.pixels[y * row.size() * 3]);
  return out;
}

// Strips stacked with a white gap between them.
ImageRgb8 stack(const std::vector<ImageRgb8>& strips, int gap = 4) {
  int w = 0, h = 0;
  for (const ImageRgb8& s : strips) {
    w = std::max(w, s.width);
    h += s.height + gap;
  }
  ImageRgb8 out(w, std::max(h - gap, 1));
  std::fill(out.pixels.begin(), out.pixels.end(), std::uint8_t{255});
  int y0 = 0;
  for (const ImageRgb8& s : strips) {
    for (int y = 0; y < s.height; ++y) {
      std::copy_n(&s.pixels[static_cast<std::size_t>(y * s.width) * 3], static_cast<std::size_t>(s.width) * 3,
                  &out.pixels[static_cast<std::size_t>((y0 + y) * w) * 3]);
    }
    y0 += s.height + gap;
  }
  return out;
}

std::string html_escape(const std::string& s) { return xml_escape(s); }

// The pre-exposure settings a format is measured with.
PreExposureSettings target_settings(const HdrReportOptions& options, const HdrFormatInfo& format) {
  PreExposureSettings s = options.pre_exposure;
  if (options.per_format_pre_exposure) s.expected_exposure = format.preferred_average;
  return s;
}

const char* kColours[] = {"#1f77b4", "#aec7e8", "#d62728", "#ff9896", "#2ca02c", "#98df8a"};
// Dark to light along the sweep (a sequential palette).
const char* kSweepColours[] = {"#08306b", "#2171b5", "#6baed6", "#a1d99b", "#fd8d3c", "#d94801", "#7f2704"};

// Per image, per format: the pre-exposed stats and the clamped picture's file, for the page.
struct PictureRow {
  std::string file;
  HdrFormatErrors errors;
};

// A ramp's strip pictures, for the page.
struct RampPictures {
  std::string reference;
  std::vector<std::string> raw, pre;
  std::string combined_raw, combined_pre;
};

// Sums of one format over every image, turned into the summary's means at the end.
struct FormatSums {
  double relative_raw = 0, code_raw = 0, relative_pre = 0, code_pre = 0;
};

// What the phases of write_hdr_report share: the summary they fill, the files they write and
// what the page needs besides the summary.
struct ReportState {
  ReportState(const HdrReportOptions& report_options, const std::atomic<bool>* cancel_flag)
      : options(report_options), cancel(cancel_flag), table(hdr_format_table()) {}

  const HdrReportOptions& options;
  const std::atomic<bool>* cancel;
  std::span<const HdrFormatInfo> table;
  HdrReportSummary summary;
  Writer out;
  std::vector<FormatSums> sums;
  std::size_t sweep_pixels = 0;
  std::vector<std::string> stems;                 // per image: its name in the report's file names
  fs::path gray_ramp;                             // the banding study's ramp image; empty: none
  std::optional<ImageRgb> kept_image;             // the only input, so that it is decoded once
  std::vector<std::vector<PictureRow>> pictures;  // per image, per format
  std::vector<detail::BlockGrid> picture_grids;   // per image: the clamped pictures' size
  std::vector<std::string> thumbnails;            // per image
  std::vector<Ramp> ramps;
  std::vector<RampPictures> ramp_pictures;  // per ramp

  void progress(const std::string& line) const {
    if (options.progress) options.progress(line);
  }
  bool cancelled() const { return cancel != nullptr && cancel->load(); }
  Error cancelled_error() const { return Error{options.output_dir.string(), "", "cancelled", ErrorKind::cancelled}; }
};

// Calls work(y0, rows) for the bands of an image `width` x `height`, top to bottom; a raised
// cancel flag stops it between two bands.
template <class Work>
Status for_each_band(const ReportState& st, int width, int height, Work&& work) {
  const int step = band_rows(width);
  for (int y0 = 0; y0 < height; y0 += step) {
    if (st.cancelled()) return st.cancelled_error();
    work(y0, std::min(step, height - y0));
  }
  return Ok{};
}

HdrReportImage describe_image(const fs::path& path, const ImageRgb& image) {
  HdrReportImage info;
  info.path = path.string();
  info.width = image.width;
  info.height = image.height;
  const ImageValueStats stats = image_value_stats(image);
  info.nan_values = stats.nan_count;
  info.inf_values = stats.inf_count;
  info.negative_values = stats.negative_count;
  info.max_value = stats.max_finite;
  const LogAverage avg = log_average(image.pixels, kAverageDelta);
  info.nonfinite_pixels = avg.nonfinite_pixels;
  info.log_average = avg.luminance > 0 ? avg.luminance : 1.0f;
  return info;
}

// Reads every input once before anything is written, so that a file that cannot be read fails
// the report before the output folder is touched: records each image's description and
// file-name stem, finds the gray ramp and reads it too. Only a single input is kept for
// measuring; with more, each is decoded again when its turn comes, so that one is held at a time.
Status check_inputs(ReportState& st) {
  const std::size_t count = st.options.images.size();
  std::map<std::string, int> stems;
  st.gray_ramp = st.options.gray_ramp;
  for (std::size_t index = 0; index < count; ++index) {
    if (st.cancelled()) return st.cancelled_error();
    const fs::path& path = st.options.images[index];
    st.progress("reading image " + std::to_string(index + 1) + "/" + std::to_string(count) + ": " + path.string());
    auto read = read_image(path);
    if (!read) return read.error();
    const HdrReportImage& info = st.summary.images.emplace_back(describe_image(path, *read));
    if (info.nonfinite_pixels > 0) {
      st.progress("  " + std::to_string(info.nonfinite_pixels) + " non-finite pixels (" +
                  std::to_string(info.nan_values) + " NaN, " + std::to_string(info.inf_values) +
                  " Inf channel values): skipped in the statistics");
    }
    std::string stem = safe_stem(path);
    if (const int seen = stems[stem]++; seen > 0) stem += "_" + std::to_string(seen + 1);
    st.stems.push_back(stem);
    if (st.gray_ramp.empty() && path.filename() == "GrayRampsHorizontal.exr") st.gray_ramp = path;
    if (count == 1) st.kept_image = std::move(*read);
  }
  if (st.options.gray_ramp.empty()) return Ok{};
  if (st.cancelled()) return st.cancelled_error();
  st.progress("reading gray ramp: " + st.gray_ramp.string());
  auto ramp = read_image(st.gray_ramp);
  return ramp ? Status(Ok{}) : Status(ramp.error());
}

// The previews' sizes: at most `width` wide and twice that tall (a latitude-longitude map or a
// cube cross gets the size its width gives; a tall strip is made narrower).
detail::BlockGrid preview_grid(const ImageRgb& image, int width) {
  return {image.width, image.height, detail::BlockGrid::factor_to_fit(image.width, image.height, width, 2 * width)};
}

constexpr int kSweepWidth = 256;  // the pre-exposure sweep's copy of each image

// Scratch buffers of one band, reused from band to band and from format to format.
struct BandBuffers {
  std::vector<float> scene, decoded;
  std::vector<std::uint32_t> words, ref_codes, codes;
  std::vector<std::uint8_t> flags;
};

// What measuring one image gathers over its bands: per format its errors stored as is and
// pre-exposed and its clamped picture, and the small copies for the thumbnail and the sweep.
struct ImageMeasurement {
  ImageMeasurement(const ReportState& st, const ImageRgb& input, const HdrReportImage& description)
      : image(input), info(description), exposure(st.options.display_key / description.log_average),
        floor(description.log_average * kFloorBelowAverage), picture_grid(preview_grid(input, st.options.picture_width)),
        stats(st.table.size()), thumbnail(preview_grid(input, st.options.thumbnail_width)),
        sweep(preview_grid(input, kSweepWidth)) {
    for (const HdrFormatInfo& fi : st.table) {
      pre.push_back(pre_exposure_for(info.log_average, target_settings(st.options, fi)));
      pictures.emplace_back(picture_grid, exposure, st.options.tonemap);
    }
  }

  const ImageRgb& image;
  const HdrReportImage& info;
  float exposure, floor;
  detail::BlockGrid picture_grid;
  std::vector<float> pre;                              // per format: its pre-exposure
  std::vector<std::array<ImageFormatStats, 2>> stats;  // per format: stored as is, pre-exposed
  std::vector<ClampedPicture> pictures;                // per format, pre-exposed
  detail::BoxDownscale thumbnail, sweep;
  std::vector<float> thumbnail_pixels, sweep_pixels;
  BandBuffers band;
};

// One band of an image through every format, stored as is (mode 0) and pre-exposed (mode 1).
void measure_band(const ReportState& st, ImageMeasurement& m, int y0, int rows) {
  const TonemapSettings& tm = st.options.tonemap;
  const std::span<const float> pixels = band_of(m.image, y0, rows);
  BandBuffers& b = m.band;
  b.scene.resize(pixels.size());
  apply_pre_exposure(pixels, 1.0f, b.scene);  // NaN-free, for the reference and the small copies
  display(b.scene, m.exposure, tm, b.ref_codes);
  m.thumbnail.add_rows(y0, b.scene, detail::append_rows_to(m.thumbnail_pixels));
  m.sweep.add_rows(y0, b.scene, detail::append_rows_to(m.sweep_pixels));
  b.flags.resize(pixels.size() / 3);
  for (std::size_t f = 0; f < st.table.size(); ++f) {
    for (std::size_t mode = 0; mode < 2; ++mode) {
      const float p = mode == 0 ? 1.0f : m.pre[f];
      round_trip(st.table[f].format, pixels, p, b.words, b.decoded);
      display(b.decoded, m.exposure, tm, b.codes);
      measure(st.table[f], pixels, b.decoded, b.ref_codes, b.codes, p, m.floor, m.stats[f][mode],
              mode == 1 ? b.flags.data() : nullptr);
      if (mode == 1) m.pictures[f].add_rows(y0, b.decoded, b.ref_codes, b.flags);
    }
  }
}

// The pre-exposure sweep, on the image's small copy.
void sweep_pre_exposure(ReportState& st, const ImageMeasurement& m) {
  const HdrReportOptions& options = st.options;
  if (options.sweep_exposures.empty()) return;
  const std::vector<std::uint32_t> small_ref = display(m.sweep_pixels, m.exposure, options.tonemap);
  std::vector<std::uint32_t> words, codes;
  std::vector<float> decoded;
  std::size_t pixels = 0;
  for (std::size_t f = 0; f < st.table.size(); ++f) {
    for (std::size_t k = 0; k < options.sweep_exposures.size(); ++k) {
      PreExposureSettings settings = options.pre_exposure;
      settings.expected_exposure = options.sweep_exposures[k];
      round_trip(st.table[f].format, m.sweep_pixels, pre_exposure_for(m.info.log_average, settings), words, decoded);
      display(decoded, m.exposure, options.tonemap, codes);
      pixels = 0;
      st.summary.formats[f].sweep_mean_code[k] += code_error_sum(m.sweep_pixels, small_ref, codes, pixels);
    }
  }
  st.sweep_pixels += pixels;
}

// After an image's last band: its thumbnail and clamped pictures, its errors added to every
// format's, and the sweep.
Status finish_image(ReportState& st, const ImageMeasurement& m, const std::string& stem) {
  const detail::BlockGrid& tg = m.thumbnail.grid();
  const std::string thumbnail = "input_" + stem + ".png";
  const ImageRgb8 thumb = to_image8(display(m.thumbnail_pixels, m.exposure, st.options.tonemap), tg.out_width,
                                    tg.out_height);
  if (Status s = st.out.png(thumbnail, thumb); !s) return s;
  st.thumbnails.push_back(thumbnail);
  st.picture_grids.push_back(m.picture_grid);
  st.pictures.emplace_back();
  for (std::size_t f = 0; f < st.table.size(); ++f) {
    HdrReportFormat& r = st.summary.formats[f];
    FormatSums& sums = st.sums[f];
    const ImageFormatStats& raw = m.stats[f][0];
    const ImageFormatStats& pre = m.stats[f][1];
    accumulate(r.raw, sums.relative_raw, sums.code_raw, raw.errors, raw.sum_relative, raw.sum_code);
    accumulate(r.pre_exposed, sums.relative_pre, sums.code_pre, pre.errors, pre.sum_relative, pre.sum_code);
    const std::string name = "clamped_" + stem + "_" + format_file_name(st.table[f].format) + ".png";
    if (Status s = st.out.png(name, m.pictures[f].image()); !s) return s;
    st.pictures.back().push_back({name, pre.errors});
  }
  sweep_pre_exposure(st, m);
  return Ok{};
}

// Measures every format on one input, band by band (the input read again unless it was kept).
Status measure_image(ReportState& st, std::size_t index) {
  const fs::path& path = st.options.images[index];
  st.progress("image " + std::to_string(index + 1) + "/" + std::to_string(st.options.images.size()) + ": " +
              path.string());
  ImageRgb image;
  if (st.kept_image) {
    image = std::move(*st.kept_image);
    st.kept_image.reset();
  } else {
    auto read = read_image(path);
    if (!read) return read.error();
    image = std::move(*read);
  }
  ImageMeasurement m(st, image, st.summary.images[index]);
  const Status bands =
      for_each_band(st, image.width, image.height, [&](int y0, int rows) { measure_band(st, m, y0, rows); });
  if (!bands) return bands;
  return finish_image(st, m, st.stems[index]);
}

void finish_means(ReportState& st) {
  for (std::size_t f = 0; f < st.table.size(); ++f) {
    HdrReportFormat& r = st.summary.formats[f];
    const FormatSums& s = st.sums[f];
    r.raw.mean_relative = r.raw.values ? s.relative_raw / static_cast<double>(r.raw.values) : 0;
    r.raw.mean_code = r.raw.pixels ? s.code_raw / static_cast<double>(r.raw.pixels) : 0;
    r.pre_exposed.mean_relative = r.pre_exposed.values ? s.relative_pre / static_cast<double>(r.pre_exposed.values) : 0;
    r.pre_exposed.mean_code = r.pre_exposed.pixels ? s.code_pre / static_cast<double>(r.pre_exposed.pixels) : 0;
    for (double& v : r.sweep_mean_code) v = st.sweep_pixels ? v / static_cast<double>(st.sweep_pixels) : 0;
  }
}

// The smooth ramp, and the gray-ramp image when there is one (made NaN-free in place).
Status load_ramps(ReportState& st) {
  st.ramps.push_back(smooth_ramp());
  if (st.gray_ramp.empty()) return Ok{};
  st.progress("banding: " + st.gray_ramp.string());
  auto read = read_image(st.gray_ramp);
  if (!read) return read.error();
  ImageRgb& image = *read;
  apply_pre_exposure(image.pixels, 1.0f, image.pixels);
  const int crop_row = std::min(image.height - 1, 25);
  st.ramps.push_back({st.gray_ramp.filename().string(), safe_stem(st.gray_ramp), std::move(image), crop_row});
  return Ok{};
}

// A ramp's banding results into the summary, and its strips.
Status write_banding(ReportState& st, const Ramp& ramp, const BandingCount& reference,
                     const std::vector<std::array<BandingCount, 2>>& counts) {
  const int height = ramp.image.height;
  st.summary.banding_reference.push_back(reference.result(ramp.name, height));
  RampPictures pics;
  pics.reference = "banding_" + ramp.stem + "_reference.png";
  const ImageRgb8 ref_strip = strip(reference.crop);
  if (Status s = st.out.png(pics.reference, ref_strip); !s) return s;
  std::vector<ImageRgb8> all_raw{ref_strip}, all_pre{ref_strip};
  for (std::size_t f = 0; f < st.table.size(); ++f) {
    for (std::size_t mode = 0; mode < 2; ++mode) {
      (mode == 0 ? st.summary.formats[f].banding_raw : st.summary.formats[f].banding_pre_exposed)
          .push_back(counts[f][mode].result(ramp.name, height));
      const std::string name =
          "banding_" + ramp.stem + "_" + format_file_name(st.table[f].format) + (mode == 0 ? "_raw" : "_pre") + ".png";
      const ImageRgb8 s8 = strip(counts[f][mode].crop);
      if (Status s = st.out.png(name, s8); !s) return s;
      (mode == 0 ? pics.raw : pics.pre).push_back(name);
      (mode == 0 ? all_raw : all_pre).push_back(s8);
    }
  }
  pics.combined_raw = "banding_" + ramp.stem + "_all_raw.png";
  pics.combined_pre = "banding_" + ramp.stem + "_all_pre.png";
  if (Status s = st.out.png(pics.combined_raw, stack(all_raw)); !s) return s;
  if (Status s = st.out.png(pics.combined_pre, stack(all_pre)); !s) return s;
  st.ramp_pictures.push_back(pics);
  return Ok{};
}

// The banding of one ramp through every format, stored as is and pre-exposed, band by band.
Status study_banding(ReportState& st, const Ramp& ramp) {
  const TonemapSettings& tm = st.options.tonemap;
  st.progress("banding: " + ramp.name);
  const ImageRgb& image = ramp.image;
  const float average = log_average(image.pixels, kAverageDelta).luminance;
  const float exposure = st.options.display_key / average;
  BandingCount reference;
  std::vector<std::array<BandingCount, 2>> counts(st.table.size());
  BandBuffers b;
  const Status bands = for_each_band(st, image.width, image.height, [&](int y0, int rows) {
    const std::span<const float> pixels = band_of(image, y0, rows);
    display(pixels, exposure, tm, b.ref_codes);
    reference.add_rows(b.ref_codes, image.width, y0, ramp.crop_row);
    for (std::size_t f = 0; f < st.table.size(); ++f) {
      const float pre = pre_exposure_for(average, target_settings(st.options, st.table[f]));
      for (std::size_t mode = 0; mode < 2; ++mode) {
        round_trip(st.table[f].format, pixels, mode == 0 ? 1.0f : pre, b.words, b.decoded);
        display(b.decoded, exposure, tm, b.codes);
        counts[f][mode].add_rows(b.codes, image.width, y0, ramp.crop_row);
      }
    }
  });
  if (!bands) return bands;
  return write_banding(st, ramp, reference, counts);
}

std::vector<std::string> format_titles(std::span<const HdrFormatInfo> table) {
  std::vector<std::string> names;
  for (const HdrFormatInfo& fi : table) names.emplace_back(fi.title);
  return names;
}

// One bar per format: value(summary entry).
template <class Value>
BarSeries format_series(const HdrReportSummary& summary, const std::string& name, int colour, Value value) {
  BarSeries s{name, kColours[colour], {}};
  for (const HdrReportFormat& r : summary.formats) s.values.push_back(value(r));
  return s;
}

BarChart relative_error_chart(const ReportState& st) {
  const HdrReportSummary& s = st.summary;
  BarChart rel;
  rel.title = "Linear relative error per format (all images)";
  rel.y_label = "relative error";
  rel.categories = format_titles(st.table);
  rel.log_scale = true;
  rel.series = {
      format_series(s, "mean, pre-exposed", 0, [](const HdrReportFormat& r) { return r.pre_exposed.mean_relative; }),
      format_series(s, "max, pre-exposed", 1, [](const HdrReportFormat& r) { return r.pre_exposed.max_relative; }),
      format_series(s, "mean, stored as is", 2, [](const HdrReportFormat& r) { return r.raw.mean_relative; }),
      format_series(s, "max, stored as is", 3, [](const HdrReportFormat& r) { return r.raw.max_relative; })};
  rel.note = "Channel values above 2^-12 x the image's log-average luminance; NaN/Inf inputs skipped. Log scale.";
  return rel;
}

BarChart display_error_chart(const ReportState& st) {
  const HdrReportSummary& s = st.summary;
  BarChart disp;
  disp.title =
      "Error after exposure, tone mapping (" + std::string(to_string(st.options.tonemap.op)) + ") and 8-bit sRGB";
  disp.y_label = "sRGB code values";
  disp.categories = format_titles(st.table);
  disp.log_scale = true;
  disp.series = {
      format_series(s, "mean, pre-exposed", 0, [](const HdrReportFormat& r) { return r.pre_exposed.mean_code; }),
      format_series(s, "max, pre-exposed", 1,
                    [](const HdrReportFormat& r) { return static_cast<double>(r.pre_exposed.max_code); }),
      format_series(s, "mean, stored as is", 2, [](const HdrReportFormat& r) { return r.raw.mean_code; }),
      format_series(s, "max, stored as is", 3,
                    [](const HdrReportFormat& r) { return static_cast<double>(r.raw.max_code); })};
  disp.note =
      "Per pixel: the largest |code difference| of R, G, B against the same pipeline without a codec. Log scale.";
  return disp;
}

// The banding levels and steps charts: per ramp, one series stored as is and one pre-exposed.
std::pair<BarChart, BarChart> banding_charts(const ReportState& st) {
  const std::vector<std::string> names = format_titles(st.table);
  BarChart levels;
  levels.title = "Banding: distinct 8-bit levels per ramp row (more is smoother)";
  levels.y_label = "distinct green levels";
  levels.categories = {"float (no codec)"};
  levels.categories.insert(levels.categories.end(), names.begin(), names.end());
  BarChart steps = levels;
  steps.title = "Banding: largest step between neighbouring pixels (smaller is smoother)";
  steps.y_label = "sRGB code values";
  for (std::size_t r = 0; r < st.ramps.size(); ++r) {
    for (int mode = 0; mode < 2; ++mode) {
      BarSeries lv{st.ramps[r].stem + (mode == 0 ? ", stored as is" : ", pre-exposed"),
                   kColours[(2 * r + (mode == 0 ? 1u : 0u)) % 6],
                   {}};
      BarSeries sp = lv;
      lv.values.push_back(st.summary.banding_reference[r].mean_levels);
      sp.values.push_back(st.summary.banding_reference[r].max_step);
      for (const HdrReportFormat& fr : st.summary.formats) {
        const HdrBandingResult& b = (mode == 0 ? fr.banding_raw : fr.banding_pre_exposed)[r];
        lv.values.push_back(b.mean_levels);
        sp.values.push_back(b.max_step);
      }
      levels.series.push_back(lv);
      steps.series.push_back(sp);
    }
  }
  levels.note = "Green channel after auto-exposure and tone mapping; mean over the ramp's rows.";
  steps.note = "Largest |difference| of green codes between horizontal neighbours, any row.";
  return {levels, steps};
}

BarChart sweep_chart(const ReportState& st) {
  BarChart sweep;
  sweep.title = "Mean display error against the pre-exposure target (where the average is stored)";
  sweep.y_label = "mean sRGB code error";
  sweep.categories = format_titles(st.table);
  sweep.log_scale = true;
  for (std::size_t k = 0; k < st.options.sweep_exposures.size(); ++k) {
    BarSeries sk{"average at " + ratio(st.options.sweep_exposures[k]), kSweepColours[k % 7], {}};
    for (const HdrReportFormat& r : st.summary.formats) sk.values.push_back(r.sweep_mean_code[k]);
    sweep.series.push_back(sk);
  }
  sweep.note = "All images, downscaled to at most 256 pixels wide; per pixel the largest |code difference| of R, G, B.";
  return sweep;
}

Status write_charts(ReportState& st) {
  st.progress("charts and page");
  const BarChart rel = relative_error_chart(st);
  const BarChart disp = display_error_chart(st);
  const auto [levels, steps] = banding_charts(st);
  const BarChart sweep = sweep_chart(st);
  for (const auto& [file, chart] : {std::pair{"errors_relative.svg", &rel}, std::pair{"errors_display.svg", &disp},
                                    std::pair{"banding_levels.svg", &levels}, std::pair{"banding_steps.svg", &steps},
                                    std::pair{"pre_exposure_sweep.svg", &sweep}}) {
    if (chart == &sweep && st.options.sweep_exposures.empty()) continue;
    if (Status s = st.out.text(file, render_bar_chart_svg(*chart)); !s) return s;
  }
  return Ok{};
}

// ---- the page -------------------------------------------------------------------------------

std::string page_head(const HdrReportOptions& options) {
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>probekit HDR format report</title>\n";
  h +=
      "<style>body{font-family:sans-serif;margin:24px;max-width:1200px}table{border-collapse:collapse;margin:8px 0}"
      "td,th{border:1px solid #ccc;padding:3px 6px;font-size:13px;text-align:right}th{background:#f0f0f0}"
      "td.l,th.l{text-align:left}img{image-rendering:pixelated}.note{color:#555;font-size:13px}</style></head><body>\n";
  h += "<h1>HDR render-target formats</h1>\n<p class=\"note\">Display pipeline: exposure = " +
       fmt("%g", options.display_key) + " / log-average luminance, tone mapping " +
       std::string(to_string(options.tonemap.op)) +
       ", 8-bit sRGB. Pre-exposure stores scene &times; target / log-average, so the average lands at the target: " +
       (options.per_format_pre_exposure ? std::string("each format's preferred average (formats table)")
                                        : fmt("%g", options.pre_exposure.expected_exposure) + " for every format") +
       ". Relative errors count channel values above 2<sup>-12</sup> &times; the average.</p>\n";
  return h;
}

std::string inputs_section(const ReportState& st) {
  std::string h;
  h += "<h2>Inputs</h2>\n<table><tr><th class=\"l\">image</th><th>size</th><th>log-average</th><th>max</th><th>NaN "
       "values</th>"
       "<th>Inf values</th><th>non-finite pixels</th><th>negative values</th><th class=\"l\">thumbnail</th></tr>\n";
  for (std::size_t i = 0; i < st.summary.images.size(); ++i) {
    const HdrReportImage& im = st.summary.images[i];
    h += "<tr><td class=\"l\">" + html_escape(im.path) + "</td><td>" + std::to_string(im.width) + "&times;" +
         std::to_string(im.height) + "</td><td>" + fmt("%.4g", im.log_average) + "</td><td>" +
         fmt("%.4g", im.max_value) + "</td><td>" + std::to_string(im.nan_values) + "</td><td>" +
         std::to_string(im.inf_values) + "</td><td>" + std::to_string(im.nonfinite_pixels) + "</td><td>" +
         std::to_string(im.negative_values) + "</td><td class=\"l\"><img src=\"" + st.thumbnails[i] + "\" alt=\"" +
         html_escape(im.path) + "\"></td></tr>\n";
  }
  h += "</table>\n<p class=\"note\">Thumbnails: each image box-filtered to at most " +
       std::to_string(st.options.thumbnail_width) + " pixels wide (" + std::to_string(2 * st.options.thumbnail_width) +
       " tall).</p>\n";
  return h;
}

std::string formats_section(std::span<const HdrFormatInfo> table) {
  std::string h;
  h += "<h2>Formats</h2>\n<table><tr><th class=\"l\">format</th><th "
       "class=\"l\">storage</th><th>bits/pixel</th><th>max</th>"
       "<th>min positive</th><th class=\"l\">precision</th><th>blending</th><th>filtering</th><th>decode ALU</th>"
       "<th>preferred average</th><th class=\"l\">notes</th></tr>\n";
  for (const HdrFormatInfo& fi : table) {
    h += "<tr><td class=\"l\">" + html_escape(std::string(fi.title)) + "</td><td class=\"l\">" +
         html_escape(std::string(fi.storage)) + "</td><td>" + std::to_string(fi.bits_per_pixel) + "</td><td>" +
         fmt("%.4g", fi.max_value) + "</td><td>" + fmt("%.3g", fi.min_positive) + "</td><td class=\"l\">" +
         html_escape(std::string(fi.precision)) + "</td><td>" + std::string(to_string(fi.alpha_blending)) +
         "</td><td>" + std::string(to_string(fi.bilinear_filtering)) + "</td><td>" + std::to_string(fi.decode_alu) +
         "</td><td>" + ratio(fi.preferred_average) + "</td><td class=\"l\">" + html_escape(std::string(fi.notes)) +
         "</td></tr>\n";
  }
  h += "</table>\n";
  return h;
}

std::string errors_section(const HdrReportSummary& summary) {
  std::string h;
  h += "<h2>Errors</h2>\n<p><img src=\"errors_relative.svg\" alt=\"relative error chart\"></p>\n"
       "<p><img src=\"errors_display.svg\" alt=\"display error chart\"></p>\n";
  h += "<table><tr><th class=\"l\" rowspan=\"2\">format</th><th colspan=\"6\">pre-exposed</th><th colspan=\"6\">stored "
       "as is</th></tr>"
       "<tr><th>mean rel.</th><th>max rel.</th><th>mean codes</th><th>max codes</th><th>clamped %</th><th>lossy %</th>"
       "<th>mean rel.</th><th>max rel.</th><th>mean codes</th><th>max codes</th><th>clamped %</th><th>lossy "
       "%</th></tr>\n";
  for (const HdrReportFormat& r : summary.formats) {
    h += "<tr><td class=\"l\">" + html_escape(std::string(hdr_format_info(r.format).title)) + "</td>";
    for (const HdrFormatErrors* e : {&r.pre_exposed, &r.raw}) {
      h += "<td>" + fmt("%.3g", e->mean_relative) + "</td><td>" + fmt("%.3g", e->max_relative) + "</td><td>" +
           fmt("%.3f", e->mean_code) + "</td><td>" + std::to_string(e->max_code) + "</td><td>" +
           percent(e->clamped_pixels, e->pixels) + "</td><td>" + percent(e->lossy_pixels, e->pixels) + "</td>";
    }
    h += "</tr>\n";
  }
  h += "</table>\n<p class=\"note\">clamped: a channel above the format's maximum (after pre-exposure); lossy: clamped "
       "or a "
       "channel off by more than 1%.</p>\n";
  return h;
}

std::string sweep_section(const ReportState& st) {
  if (st.options.sweep_exposures.empty()) return {};
  std::string h;
  h += "<h2>Pre-exposure sweep</h2>\n<p><img src=\"pre_exposure_sweep.svg\" alt=\"pre-exposure sweep chart\"></p>\n"
       "<table><tr><th class=\"l\">format</th>";
  for (float e : st.options.sweep_exposures) h += "<th>at " + ratio(e) + "</th>";
  h += "</tr>\n";
  for (const HdrReportFormat& r : st.summary.formats) {
    h += "<tr><td class=\"l\">" + html_escape(std::string(hdr_format_info(r.format).title)) + "</td>";
    const auto best = std::min_element(r.sweep_mean_code.begin(), r.sweep_mean_code.end());
    for (auto it = r.sweep_mean_code.begin(); it != r.sweep_mean_code.end(); ++it) {
      h += std::string(it == best ? "<td><b>" : "<td>") + fmt("%.3f", *it) + (it == best ? "</b></td>" : "</td>");
    }
    h += "</tr>\n";
  }
  h += "</table>\n<p class=\"note\">Mean display error in sRGB code values (bold: the best target for the "
       "format).</p>\n";
  return h;
}

std::string banding_section(const ReportState& st) {
  std::string h;
  h += "<h2>Banding</h2>\n<p><img src=\"banding_levels.svg\" alt=\"banding levels chart\"></p>\n"
       "<p><img src=\"banding_steps.svg\" alt=\"banding steps chart\"></p>\n";
  for (std::size_t r = 0; r < st.ramps.size(); ++r) {
    const RampPictures& pics = st.ramp_pictures[r];
    h += "<h3>" + html_escape(st.ramps[r].name) +
         "</h3>\n<table><tr><th class=\"l\">format</th><th>levels</th><th>max step</th>"
         "<th class=\"l\">stored as is</th><th>levels</th><th>max step</th><th class=\"l\">pre-exposed</th></tr>\n";
    const HdrBandingResult& ref = st.summary.banding_reference[r];
    h += "<tr><td class=\"l\">float (no codec)</td><td>" + fmt("%.1f", ref.mean_levels) + "</td><td>" +
         std::to_string(ref.max_step) + "</td><td class=\"l\"><img src=\"" + pics.reference +
         "\" alt=\"reference\"></td><td></td><td></td><td></td></tr>\n";
    for (std::size_t f = 0; f < st.table.size(); ++f) {
      const HdrBandingResult& a = st.summary.formats[f].banding_raw[r];
      const HdrBandingResult& b = st.summary.formats[f].banding_pre_exposed[r];
      h += "<tr><td class=\"l\">" + html_escape(std::string(st.table[f].title)) + "</td><td>" +
           fmt("%.1f", a.mean_levels) + "</td><td>" + std::to_string(a.max_step) + "</td><td class=\"l\"><img src=\"" +
           pics.raw[f] + "\" alt=\"\"></td><td>" + fmt("%.1f", b.mean_levels) + "</td><td>" +
           std::to_string(b.max_step) + "</td><td class=\"l\"><img src=\"" + pics.pre[f] + "\" alt=\"\"></td></tr>\n";
    }
    h += "</table>\n<p class=\"note\">All strips stacked (float reference on top, then the formats in table order), "
         "stored as is and pre-exposed:</p>\n<p><img src=\"" +
         pics.combined_raw +
         "\" alt=\"all formats, stored as is\"> "
         "<img src=\"" +
         pics.combined_pre + "\" alt=\"all formats, pre-exposed\"></p>\n";
  }
  return h;
}

// Says how much smaller than the input a clamped picture is, when it is.
std::string downscale_note(const detail::BlockGrid& g) {
  if (g.factor == 1) return {};
  const std::string f = std::to_string(g.factor);
  return "<p class=\"note\">Each half " + std::to_string(g.out_width) + "&times;" + std::to_string(g.out_height) +
         " pixels: the " + std::to_string(g.width) + "&times;" + std::to_string(g.height) + " image box-filtered, " + f +
         "&times;" + f + " pixels to one.</p>\n";
}

std::string clamped_section(const ReportState& st) {
  std::string h;
  h += "<h2>Clamped pictures</h2>\n<p class=\"note\">Pre-exposed pipeline. Left: decoded and tone-mapped. Right: red "
       "where the "
       "format clamped or lost more than 1%, magenta where the input was NaN or Inf, over the reference in dim "
       "grey.</p>\n";
  for (std::size_t i = 0; i < st.summary.images.size(); ++i) {
    h += "<h3>" + html_escape(st.summary.images[i].path) + "</h3>\n" + downscale_note(st.picture_grids[i]) +
         "<table>\n";
    for (std::size_t f = 0; f < st.table.size(); ++f) {
      const PictureRow& row = st.pictures[i][f];
      h += "<tr><td class=\"l\">" + html_escape(std::string(st.table[f].title)) + "<br>clamped " +
           percent(row.errors.clamped_pixels, row.errors.pixels) + "%<br>lossy " +
           percent(row.errors.lossy_pixels, row.errors.pixels) + "%</td><td class=\"l\"><img src=\"" + row.file +
           "\" alt=\"\"></td></tr>\n";
    }
    h += "</table>\n";
  }
  return h;
}

std::string report_page(const ReportState& st) {
  return page_head(st.options) + inputs_section(st) + formats_section(st.table) + errors_section(st.summary) +
         sweep_section(st) + banding_section(st) + clamped_section(st) + "</body></html>\n";
}

// Every phase after the inputs were checked, writing into st.out: the measurements, the banding
// study, the charts and the page.
Status write_report(ReportState& st) {
  st.summary.files.push_back("index.html");  // written last, listed first
  st.summary.formats.resize(st.table.size());
  st.sums.resize(st.table.size());
  for (std::size_t f = 0; f < st.table.size(); ++f) {
    st.summary.formats[f].format = st.table[f].format;
    st.summary.formats[f].sweep_mean_code.assign(st.options.sweep_exposures.size(), 0.0);
  }
  for (std::size_t index = 0; index < st.options.images.size(); ++index) {
    if (Status s = measure_image(st, index); !s) return s;
  }
  finish_means(st);
  if (Status s = load_ramps(st); !s) return s;
  for (const Ramp& ramp : st.ramps) {
    if (Status s = study_banding(st, ramp); !s) return s;
  }
  if (Status s = write_charts(st); !s) return s;
  const std::string page = report_page(st);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(page.data());
  return write_file_atomic(st.out.dir / "index.html", std::span<const std::uint8_t>(bytes, page.size()));
}

}  // namespace

Result<HdrReportSummary> write_hdr_report(const HdrReportOptions& options, const std::atomic<bool>* cancel) {
  if (options.images.empty()) return Error{"", "", "no input images"};
  ReportState st(options, cancel);
  if (Status s = check_inputs(st); !s) return s.error();
  auto staging = StagingFolder::create(options.output_dir);
  if (!staging) return staging.error();
  st.out = Writer{staging->path(), &st.summary.files};
  if (Status s = write_report(st); !s) return s.error();
  if (st.cancelled()) return st.cancelled_error();
  if (Status s = staging->publish(); !s) return s.error();
  return std::move(st.summary);
}

}  // namespace probekit::io
