// probekit hdr formats | report: the HDR render-target format table, and the report that
// measures every format on real images. Thin glue over probekit/hdr/formats.h and
// probekit/io/hdr_report.h.
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cancel_signals.h"
#include "cli_args.h"
#include "command_registry.h"
#include "probekit/bake/publish.h"
#include "probekit/hdr/formats.h"
#include "probekit/hdr/tonemap.h"
#include "probekit/io/hdr_report.h"

namespace probekit::cli {
namespace {

struct FormatsOptions {
  bool csv = false;
};

struct ReportOptions {
  std::vector<std::string> images;
  std::string output;
  std::string gray_ramp;
  std::string tonemap = "aces-hill";
  std::optional<float> expected_exposure;
  float key = 0.18f;
  bool quiet = false;
};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void run_formats(const FormatsOptions& options) {
  const auto table = hdr_format_table();
  if (options.csv) {
    std::printf(
        "name,title,storage,bits_per_pixel,max_value,min_positive,alpha_blending,bilinear_filtering,decode_alu,"
        "preferred_average\n");
    for (const HdrFormatInfo& f : table) {
      std::printf("%s,%s,\"%s\",%d,%s,%s,%s,%s,%d,%s\n", std::string(f.name).c_str(), std::string(f.title).c_str(),
                  std::string(f.storage).c_str(), f.bits_per_pixel, number(f.max_value).c_str(),
                  number(f.min_positive).c_str(), std::string(to_string(f.alpha_blending)).c_str(),
                  std::string(to_string(f.bilinear_filtering)).c_str(), f.decode_alu,
                  number(f.preferred_average).c_str());
    }
    return;
  }
  std::printf("%-12s %-14s %4s %10s %10s %-8s %-8s %6s %8s  %s\n", "name", "format", "bpp", "max", "min>0", "blend",
              "filter", "decode", "average", "precision");
  for (const HdrFormatInfo& f : table) {
    std::printf("%-12s %-14s %4d %10s %10s %-8s %-8s %6d %8s  %s\n", std::string(f.name).c_str(),
                std::string(f.title).c_str(), f.bits_per_pixel, number(f.max_value).c_str(),
                number(f.min_positive).c_str(), std::string(to_string(f.alpha_blending)).c_str(),
                std::string(to_string(f.bilinear_filtering)).c_str(), f.decode_alu, number(f.preferred_average).c_str(),
                std::string(f.precision).c_str());
  }
  std::printf(
      "\ndecode: approximate shader instructions (0: free in hardware). average: where pre-exposure should store\n"
      "the frame's average luminance for this format (hdr/exposure.h). Notes:\n");
  for (const HdrFormatInfo& f : table) {
    std::printf("  %-12s %s (%s)\n", std::string(f.name).c_str(), std::string(f.notes).c_str(),
                std::string(f.storage).c_str());
  }
}

ToneOperator parse_operator(const std::string& name) {
  if (const auto op = tone_operator_from_string(name)) return *op;
  throw UsageError("unknown tone operator: " + name);
}

std::vector<std::string> tone_operator_names() {
  std::vector<std::string> names;
  for (int i = 0; i < kToneOperatorCount; ++i) names.emplace_back(to_string(static_cast<ToneOperator>(i)));
  return names;
}

int run_report(const ReportOptions& options) {
  io::HdrReportOptions r;
  for (const std::string& image : options.images) r.images.emplace_back(image);
  r.output_dir = options.output;
  r.gray_ramp = options.gray_ramp;
  r.tonemap.op = parse_operator(options.tonemap);
  r.display_key = options.key;
  if (options.expected_exposure) {
    r.per_format_pre_exposure = false;
    r.pre_exposure.expected_exposure = *options.expected_exposure;
  }
  if (!options.quiet)
    r.progress = [](const std::string& line) { std::cerr << "probekit hdr report: " << line << "\n"; };
  const bake::OutputLock lock = value_or_throw(bake::OutputLock::acquire_folder(options.output));
  // Ctrl-C, SIGTERM and SIGHUP stop the report between two bands of rows; the library then
  // removes its staging folder, so the output folder is left as it was.
  std::atomic<bool> cancel{false};
  const CancelSignalGuard cancel_signals(cancel);
  auto written = io::write_hdr_report(r, &cancel);
  if (!written && written.error().kind == ErrorKind::cancelled) return report_cancelled("hdr report", options.output);
  const io::HdrReportSummary summary = value_or_throw(std::move(written));

  std::size_t nonfinite = 0;
  for (const io::HdrReportImage& im : summary.images) {
    nonfinite += im.nonfinite_pixels;
    if (im.nonfinite_pixels > 0) {
      std::printf("%s: %zu non-finite pixels (%zu NaN, %zu Inf channel values), skipped in the statistics\n",
                  im.path.c_str(), im.nonfinite_pixels, im.nan_values, im.inf_values);
    }
  }
  std::printf("%-24s %10s %10s %8s %6s %9s\n", "format (pre-exposed)", "mean rel", "max rel", "codes", "max",
              "clamped%");
  for (const io::HdrReportFormat& f : summary.formats) {
    const io::HdrFormatErrors& e = f.pre_exposed;
    const double clamped =
        e.pixels ? 100.0 * static_cast<double>(e.clamped_pixels) / static_cast<double>(e.pixels) : 0.0;
    std::printf("%-24s %10.3g %10.3g %8.3f %6d %9.3f\n", std::string(hdr_format_info(f.format).title).c_str(),
                e.mean_relative, e.max_relative, e.mean_code, e.max_code, clamped);
  }
  std::printf("wrote %zu files to %s (open %s); %zu images, %zu non-finite pixels\n", summary.files.size(),
              options.output.c_str(), (std::filesystem::path(options.output) / "index.html").string().c_str(),
              summary.images.size(), nonfinite);
  return 0;
}

const CommandRegistration kHdrCommands(30, [](CLI::App& app, int& exit_code) {
  CLI::App* hdr =
      app.add_subcommand("hdr", "HDR render-target formats: their properties, and a report measuring them on images");
  hdr->require_subcommand(1);

  auto formats_options = std::make_shared<FormatsOptions>();
  CLI::App* formats_cmd = hdr->add_subcommand(
      "formats", "Print the format table: bits per pixel, range, blending, filtering, decode cost, precision");
  formats_cmd->add_flag("--csv", formats_options->csv, "print comma-separated values instead of a table");
  formats_cmd->callback([formats_options, &exit_code]() {
    run_formats(*formats_options);
    exit_code = 0;
  });

  auto report_options = std::make_shared<ReportOptions>();
  CLI::App* report_cmd = hdr->add_subcommand(
      "report",
      "Measure every format on HDR images; write an HTML page with SVG charts and PNG pictures into a folder");
  report_cmd->add_option("images", report_options->images, "input images: OpenEXR or Radiance HDR")->required();
  report_cmd->add_option("-o,--output", report_options->output, "output folder (created if missing)")->required();
  report_cmd->add_option("--gray-ramp", report_options->gray_ramp,
                         "gray-ramp image for the banding study (default: an input named GrayRampsHorizontal.exr)");
  report_cmd
      ->add_option("--tonemap", report_options->tonemap, "tone operator of the display pipeline (default aces-hill)")
      ->check(CLI::IsMember(tone_operator_names()));
  report_cmd
      ->add_option("--expected-exposure", report_options->expected_exposure,
                   "pre-exposure target for every format: where the average luminance is stored (default: each "
                   "format's preferred average)")
      ->check(finite_range(0x1p-16f, 0x1p16f));
  report_cmd
      ->add_option("--key", report_options->key,
                   "display key: the average maps to this before tone mapping (default 0.18)")
      ->check(finite_range(0x1p-16f, 0x1p16f));
  report_cmd->add_flag("-q,--quiet", report_options->quiet, "no progress lines on stderr");
  report_cmd->callback([report_options, &exit_code]() { exit_code = run_report(*report_options); });
});

}  // namespace
}  // namespace probekit::cli
