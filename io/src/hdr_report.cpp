// The HDR format report (hdr_report.h): measurements of every runtime codec on real images,
// written as an HTML page with SVG charts and PNG pictures.
#include "probekit/io/hdr_report.h"

#include <algorithm>
#include <array>
#include <bitset>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <span>
#include <string>
#include <system_error>
#include <utility>

#include "probekit/hdr/luminance.h"
#include "probekit/io/exr.h"
#include "probekit/io/hdr.h"
#include "probekit/io/image.h"
#include "probekit/io/png.h"
#include "probekit/io/svg_chart.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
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
  std::vector<std::string>* files;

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

// Scene values with NaN replaced by 0 (what the renderer writes after apply_pre_exposure).
std::vector<float> sanitized(std::span<const float> rgb) {
  std::vector<float> out(rgb.size());
  apply_pre_exposure(rgb, 1.0f, out);
  return out;
}

// Through a format: stored = scene * pre, decoded / pre.
std::vector<float> round_trip(HdrFormat f, std::span<const float> scene, float pre) {
  std::vector<float> stored(scene.size());
  apply_pre_exposure(scene, pre, stored);
  std::vector<std::uint32_t> words(scene.size() / 3 * words_per_pixel(f));
  hdr_encode(f, stored, words);
  hdr_decode(f, words, stored);
  for (float& v : stored) v = v / pre;
  return stored;
}

std::vector<std::uint32_t> display(std::span<const float> rgb, float exposure, const TonemapSettings& tm) {
  std::vector<std::uint32_t> codes(rgb.size() / 3);
  tonemap_to_srgb8(rgb, exposure, tm, codes);
  return codes;
}

ImageRgb8 to_image8(const std::vector<std::uint32_t>& codes, int w, int h) {
  ImageRgb8 out(w, h);
  for (std::size_t i = 0; i < codes.size(); ++i) {
    out.pixels[3 * i] = static_cast<std::uint8_t>(codes[i] & 0xffu);
    out.pixels[3 * i + 1] = static_cast<std::uint8_t>((codes[i] >> 8) & 0xffu);
    out.pixels[3 * i + 2] = static_cast<std::uint8_t>((codes[i] >> 16) & 0xffu);
  }
  return out;
}

// Box downscale by an integer factor (linear values; the caller has removed NaNs).
std::vector<float> downscale(std::span<const float> rgb, int w, int h, int factor, int& out_w, int& out_h) {
  out_w = std::max(1, w / factor);
  out_h = std::max(1, h / factor);
  std::vector<float> out(static_cast<std::size_t>(out_w) * static_cast<std::size_t>(out_h) * 3, 0.0f);
  for (int y = 0; y < out_h; ++y) {
    for (int x = 0; x < out_w; ++x) {
      double sum[3] = {0, 0, 0};
      int n = 0;
      for (int sy = y * factor; sy < std::min(h, (y + 1) * factor); ++sy) {
        for (int sx = x * factor; sx < std::min(w, (x + 1) * factor); ++sx) {
          const std::size_t i =
              (static_cast<std::size_t>(sy) * static_cast<std::size_t>(w) + static_cast<std::size_t>(sx)) * 3;
          for (int c = 0; c < 3; ++c) sum[c] += static_cast<double>(rgb[i + static_cast<std::size_t>(c)]);
          ++n;
        }
      }
      const std::size_t o =
          (static_cast<std::size_t>(y) * static_cast<std::size_t>(out_w) + static_cast<std::size_t>(x)) * 3;
      for (int c = 0; c < 3; ++c) out[o + static_cast<std::size_t>(c)] = static_cast<float>(sum[c] / std::max(n, 1));
    }
  }
  return out;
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

// Errors of one format on one image, one pipeline; fills flags when given.
ImageFormatStats measure(const HdrFormatInfo& info, std::span<const float> scene, std::span<const float> decoded,
                         const std::vector<std::uint32_t>& ref_codes, const std::vector<std::uint32_t>& codes,
                         float pre, float floor, std::vector<std::uint8_t>* flags) {
  ImageFormatStats s;
  const std::size_t n = scene.size() / 3;
  for (std::size_t p = 0; p < n; ++p) {
    const float* x = &scene[3 * p];
    const float* d = &decoded[3 * p];
    if (!(std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]))) {
      if (flags) (*flags)[p] = kFlagNonFinite;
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
    if (flags) (*flags)[p] = flag;
  }
  return s;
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

// The clamped picture: decoded image (left) beside the reference in dim grey with red where the
// format clamped or lost more than 1% and magenta where the input was not finite (right).
ImageRgb8 clamped_picture(std::span<const float> decoded, const std::vector<std::uint32_t>& ref_codes,
                          const std::vector<std::uint8_t>& flags, int w, int h, int factor, float exposure,
                          const TonemapSettings& tm) {
  int dw = 0, dh = 0;
  const std::vector<float> small = downscale(decoded, w, h, factor, dw, dh);
  const std::vector<std::uint32_t> codes = display(small, exposure, tm);
  const int gap = 4;
  ImageRgb8 out(2 * dw + gap, dh);
  std::fill(out.pixels.begin(), out.pixels.end(), std::uint8_t{255});
  for (int y = 0; y < dh; ++y) {
    for (int x = 0; x < dw; ++x) {
      const std::size_t src = static_cast<std::size_t>(y) * static_cast<std::size_t>(dw) + static_cast<std::size_t>(x);
      std::uint8_t* left = &out.pixels[(static_cast<std::size_t>(y) * static_cast<std::size_t>(out.width) +
                                        static_cast<std::size_t>(x)) *
                                       3];
      for (int c = 0; c < 3; ++c) left[c] = static_cast<std::uint8_t>((codes[src] >> (8 * c)) & 0xffu);
      // Map: OR of the block's flags over a dimmed grey reference.
      std::uint8_t flag = 0;
      double grey = 0;
      int count = 0;
      for (int sy = y * factor; sy < std::min(h, (y + 1) * factor); ++sy) {
        for (int sx = x * factor; sx < std::min(w, (x + 1) * factor); ++sx) {
          const std::size_t i =
              static_cast<std::size_t>(sy) * static_cast<std::size_t>(w) + static_cast<std::size_t>(sx);
          flag |= flags[i];
          grey += 0.2126 * (ref_codes[i] & 0xffu) + 0.7152 * ((ref_codes[i] >> 8) & 0xffu) +
                  0.0722 * ((ref_codes[i] >> 16) & 0xffu);
          ++count;
        }
      }
      std::uint8_t* right = left + static_cast<std::size_t>(dw + gap) * 3;
      const auto g = static_cast<std::uint8_t>(40 + 0.5 * grey / std::max(count, 1));
      if (flag & kFlagNonFinite) {
        right[0] = 255, right[1] = 0, right[2] = 255;
      } else if (flag & (kFlagClamped | kFlagLossy)) {
        right[0] = 230, right[1] = 0, right[2] = 0;
      } else {
        right[0] = g, right[1] = g, right[2] = g;
      }
    }
  }
  return out;
}

struct Ramp {
  std::string name;  // for tables
  std::string stem;  // for file names
  int width = 0, height = 0;
  std::vector<float> rgb;
  int crop_row = 0;  // the row shown in the crops
};

Ramp smooth_ramp() {
  // A dim linear gradient from 0 to 2^-6 (a night sky): with auto-exposure it fills the display
  // range, stored as is it sits in the formats' least precise range.
  Ramp r{"smooth ramp (0 to 1/64, linear)", "smooth", 1024, 8, {}, 4};
  r.rgb.resize(static_cast<std::size_t>(r.width * r.height * 3));
  for (int y = 0; y < r.height; ++y) {
    for (int x = 0; x < r.width; ++x) {
      const float v = (static_cast<float>(x) + 0.5f) / static_cast<float>(r.width) * 0x1p-6f;
      for (int c = 0; c < 3; ++c) r.rgb[static_cast<std::size_t>((y * r.width + x) * 3 + c)] = v;
    }
  }
  return r;
}

// Distinct green codes per row (averaged) and the largest step between neighbours.
HdrBandingResult banding(const std::string& name, const std::vector<std::uint32_t>& codes, int w, int h) {
  HdrBandingResult r;
  r.ramp = name;
  double levels = 0;
  for (int y = 0; y < h; ++y) {
    std::bitset<256> seen;
    int previous = -1;
    for (int x = 0; x < w; ++x) {
      const int g = static_cast<int>((codes[static_cast<std::size_t>(y * w + x)] >> 8) & 0xffu);
      seen.set(static_cast<std::size_t>(g));
      if (previous >= 0) r.max_step = std::max(r.max_step, std::abs(g - previous));
      previous = g;
    }
    levels += static_cast<double>(seen.count());
  }
  r.mean_levels = levels / std::max(h, 1);
  return r;
}

// One row of a ramp, magnified to a strip (w x 24).
ImageRgb8 strip(const std::vector<std::uint32_t>& codes, int w, int row, int height = 24) {
  ImageRgb8 out(w, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::uint32_t c = codes[static_cast<std::size_t>(row * w + x)];
      for (int k = 0; k < 3; ++k) {
        out.pixels[(static_cast<std::size_t>(y * w + x)) * 3 + static_cast<std::size_t>(k)] =
            static_cast<std::uint8_t>((c >> (8 * k)) & 0xffu);
      }
    }
  }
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
  const HdrReportOptions& options;
  std::span<const HdrFormatInfo> table;
  HdrReportSummary summary;
  Writer out;
  std::vector<FormatSums> sums;
  std::size_t sweep_pixels = 0;
  std::vector<std::vector<PictureRow>> pictures;  // per image, per format
  std::vector<std::string> thumbnails;            // per image
  std::vector<Ramp> ramps;
  std::vector<RampPictures> ramp_pictures;  // per ramp

  void progress(const std::string& line) const {
    if (options.progress) options.progress(line);
  }
};

Status create_output_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    return Error{dir.string(), "", "cannot create the output folder: " + ec.message(), ErrorKind::io};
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

// One image under its display pipeline: the input, its NaN-free copy and the reference codes.
struct DisplayedImage {
  const ImageRgb& image;
  std::string stem;
  float average = 0;
  float exposure = 0;
  std::vector<float> scene;
  std::vector<std::uint32_t> ref_codes;
};

Status write_thumbnail(ReportState& st, const DisplayedImage& d) {
  const int width = st.options.thumbnail_width;
  const int factor = std::max(1, (d.image.width + width - 1) / std::max(width, 1));
  int tw = 0, th = 0;
  const std::vector<float> thumb = downscale(d.scene, d.image.width, d.image.height, factor, tw, th);
  const std::string name = "input_" + d.stem + ".png";
  if (Status s = st.out.png(name, to_image8(display(thumb, d.exposure, st.options.tonemap), tw, th)); !s) return s;
  st.thumbnails.push_back(name);
  return Ok{};
}

// Every format, stored as is (mode 0) and pre-exposed (mode 1), with the pre-exposed clamped
// pictures.
Status measure_formats(ReportState& st, const DisplayedImage& d) {
  const TonemapSettings& tm = st.options.tonemap;
  const ImageRgb& image = d.image;
  const float floor = d.average * kFloorBelowAverage;
  const int pic_factor =
      std::max(1, (image.width + st.options.picture_width - 1) / std::max(st.options.picture_width, 1));
  st.pictures.emplace_back();
  for (std::size_t f = 0; f < st.table.size(); ++f) {
    const HdrFormatInfo& fi = st.table[f];
    const float pre = pre_exposure_for(d.average, target_settings(st.options, fi));
    HdrReportFormat& r = st.summary.formats[f];
    FormatSums& sums = st.sums[f];
    for (int mode = 0; mode < 2; ++mode) {
      const float p = mode == 0 ? 1.0f : pre;
      const std::vector<float> decoded = round_trip(fi.format, image.pixels, p);
      const std::vector<std::uint32_t> codes = display(decoded, d.exposure, tm);
      std::vector<std::uint8_t> flags(mode == 1 ? d.scene.size() / 3 : 0);
      const ImageFormatStats s =
          measure(fi, image.pixels, decoded, d.ref_codes, codes, p, floor, mode == 1 ? &flags : nullptr);
      if (mode == 0) {
        accumulate(r.raw, sums.relative_raw, sums.code_raw, s.errors, s.sum_relative, s.sum_code);
        continue;
      }
      accumulate(r.pre_exposed, sums.relative_pre, sums.code_pre, s.errors, s.sum_relative, s.sum_code);
      const std::string name = "clamped_" + d.stem + "_" + format_file_name(fi.format) + ".png";
      const ImageRgb8 pic =
          clamped_picture(decoded, d.ref_codes, flags, image.width, image.height, pic_factor, d.exposure, tm);
      if (Status written = st.out.png(name, pic); !written) return written;
      st.pictures.back().push_back({name, s.errors});
    }
  }
  return Ok{};
}

// The pre-exposure sweep, on a copy at most 256 pixels wide.
void sweep_pre_exposure(ReportState& st, const DisplayedImage& d) {
  const HdrReportOptions& options = st.options;
  if (options.sweep_exposures.empty()) return;
  const int factor = std::max(1, (d.image.width + 255) / 256);
  int sw = 0, sh = 0;
  const std::vector<float> small = downscale(d.scene, d.image.width, d.image.height, factor, sw, sh);
  const std::vector<std::uint32_t> small_ref = display(small, d.exposure, options.tonemap);
  std::size_t pixels = 0;
  for (std::size_t f = 0; f < st.table.size(); ++f) {
    for (std::size_t k = 0; k < options.sweep_exposures.size(); ++k) {
      PreExposureSettings settings = options.pre_exposure;
      settings.expected_exposure = options.sweep_exposures[k];
      const std::vector<float> decoded = round_trip(st.table[f].format, small, pre_exposure_for(d.average, settings));
      pixels = 0;
      st.summary.formats[f].sweep_mean_code[k] +=
          code_error_sum(small, small_ref, display(decoded, d.exposure, options.tonemap), pixels);
    }
  }
  st.sweep_pixels += pixels;
}

// Reads one input, records it in the summary and measures every format on it.
Status measure_image(ReportState& st, std::size_t index, std::map<std::string, int>& stems, fs::path& gray_ramp_path) {
  const fs::path& path = st.options.images[index];
  st.progress("image " + std::to_string(index + 1) + "/" + std::to_string(st.options.images.size()) + ": " +
              path.string());
  auto read = read_image(path);
  if (!read) return read.error();
  const ImageRgb& image = *read;
  if (gray_ramp_path.empty() && path.filename() == "GrayRampsHorizontal.exr") gray_ramp_path = path;

  std::string stem = safe_stem(path);
  if (const int seen = stems[stem]++; seen > 0) stem += "_" + std::to_string(seen + 1);

  const HdrReportImage info = describe_image(path, image);
  st.summary.images.push_back(info);
  if (info.nonfinite_pixels > 0) {
    st.progress("  " + std::to_string(info.nonfinite_pixels) + " non-finite pixels (" +
                std::to_string(info.nan_values) + " NaN, " + std::to_string(info.inf_values) +
                " Inf channel values): skipped in the statistics");
  }
  DisplayedImage d{image, stem, info.log_average, st.options.display_key / info.log_average, sanitized(image.pixels),
                   {}};
  d.ref_codes = display(d.scene, d.exposure, st.options.tonemap);
  if (Status s = write_thumbnail(st, d); !s) return s;
  if (Status s = measure_formats(st, d); !s) return s;
  sweep_pre_exposure(st, d);
  return Ok{};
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

// The smooth ramp, and the gray-ramp image when there is one.
Status load_ramps(ReportState& st, const fs::path& gray_ramp_path) {
  st.ramps.push_back(smooth_ramp());
  if (gray_ramp_path.empty()) return Ok{};
  st.progress("banding: " + gray_ramp_path.string());
  auto read = read_image(gray_ramp_path);
  if (!read) return read.error();
  Ramp r{
      gray_ramp_path.filename().string(), safe_stem(gray_ramp_path), read->width, read->height, sanitized(read->pixels),
      std::min(read->height - 1, 25)};
  st.ramps.push_back(std::move(r));
  return Ok{};
}

// The banding of one ramp through every format, with its strips.
Status study_banding(ReportState& st, const Ramp& ramp) {
  const TonemapSettings& tm = st.options.tonemap;
  st.progress("banding: " + ramp.name);
  const float average = log_average(ramp.rgb, kAverageDelta).luminance;
  const float exposure = st.options.display_key / average;
  const std::vector<std::uint32_t> ref = display(ramp.rgb, exposure, tm);
  st.summary.banding_reference.push_back(banding(ramp.name, ref, ramp.width, ramp.height));
  RampPictures pics;
  pics.reference = "banding_" + ramp.stem + "_reference.png";
  const ImageRgb8 ref_strip = strip(ref, ramp.width, ramp.crop_row);
  if (Status s = st.out.png(pics.reference, ref_strip); !s) return s;
  std::vector<ImageRgb8> all_raw{ref_strip}, all_pre{ref_strip};
  for (std::size_t f = 0; f < st.table.size(); ++f) {
    const float pre = pre_exposure_for(average, target_settings(st.options, st.table[f]));
    for (int mode = 0; mode < 2; ++mode) {
      const std::vector<float> decoded = round_trip(st.table[f].format, ramp.rgb, mode == 0 ? 1.0f : pre);
      const std::vector<std::uint32_t> codes = display(decoded, exposure, tm);
      (mode == 0 ? st.summary.formats[f].banding_raw : st.summary.formats[f].banding_pre_exposed)
          .push_back(banding(ramp.name, codes, ramp.width, ramp.height));
      const std::string name =
          "banding_" + ramp.stem + "_" + format_file_name(st.table[f].format) + (mode == 0 ? "_raw" : "_pre") + ".png";
      const ImageRgb8 s8 = strip(codes, ramp.width, ramp.crop_row);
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
  h += "</table>\n";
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

std::string clamped_section(const ReportState& st) {
  std::string h;
  h += "<h2>Clamped pictures</h2>\n<p class=\"note\">Pre-exposed pipeline. Left: decoded and tone-mapped. Right: red "
       "where the "
       "format clamped or lost more than 1%, magenta where the input was NaN or Inf, over the reference in dim "
       "grey.</p>\n";
  for (std::size_t i = 0; i < st.summary.images.size(); ++i) {
    h += "<h3>" + html_escape(st.summary.images[i].path) + "</h3>\n<table>\n";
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

}  // namespace

Result<HdrReportSummary> write_hdr_report(const HdrReportOptions& options) {
  if (options.images.empty()) return Error{"", "", "no input images"};
  if (Status s = create_output_dir(options.output_dir); !s) return s.error();

  ReportState st{options, hdr_format_table(), {}, {options.output_dir, nullptr}, {}, 0, {}, {}, {}, {}};
  st.out.files = &st.summary.files;
  st.summary.files.push_back("index.html");  // written last, listed first
  st.summary.formats.resize(st.table.size());
  st.sums.resize(st.table.size());
  for (std::size_t f = 0; f < st.table.size(); ++f) {
    st.summary.formats[f].format = st.table[f].format;
    st.summary.formats[f].sweep_mean_code.assign(options.sweep_exposures.size(), 0.0);
  }

  fs::path gray_ramp_path = options.gray_ramp;
  std::map<std::string, int> stems;
  for (std::size_t index = 0; index < options.images.size(); ++index) {
    if (Status s = measure_image(st, index, stems, gray_ramp_path); !s) return s.error();
  }
  finish_means(st);
  if (Status s = load_ramps(st, gray_ramp_path); !s) return s.error();
  for (const Ramp& ramp : st.ramps) {
    if (Status s = study_banding(st, ramp); !s) return s.error();
  }
  if (Status s = write_charts(st); !s) return s.error();

  const std::string h = report_page(st);
  const auto* p = reinterpret_cast<const std::uint8_t*>(h.data());
  if (Status s = write_file_atomic(options.output_dir / "index.html", std::span<const std::uint8_t>(p, h.size())); !s) {
    return s.error();
  }
  return std::move(st.summary);
}

}  // namespace probekit::io
