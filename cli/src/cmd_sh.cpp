// probekit sh project | render: environment maps to L2 radiance SH, and pictures of what an SH
// probe lights. Thin glue over probekit::io (files, preview, JSON) and the runtime SH code.
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_args.h"
#include "command_registry.h"
#include "probekit/hdr/tonemap.h"
#include "probekit/io/environment_io.h"
#include "probekit/io/exr.h"
#include "probekit/io/hdr.h"
#include "probekit/io/png.h"
#include "probekit/io/sh_json.h"
#include "probekit/io/sh_preview.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/sh/eval.h"
#include "probekit/runtime/sh/project.h"
#include "probekit/runtime/sh/window.h"

namespace probekit::cli {
namespace {

struct ProjectOptions {
  std::string input;
  std::string window = "none";
  float window_width = 3.0f;
  bool json = false;
};

struct RenderOptions {
  std::string input;
  std::string output;
  std::string window = "none";
  float window_width = 3.0f;
  int size = 256;
  std::optional<float> exposure_ev;
};

io::ShSourceInfo describe(const std::string& path, const io::EnvironmentFile& file) {
  const io::EnvironmentImage& env = file.environment;
  const io::ImageValueStats stats = io::image_value_stats(env.image);
  io::ShSourceInfo info;
  info.file = path;
  info.format = io::to_string(file.format);
  info.layout = io::to_string(env.layout);
  info.source_layout = io::to_string(file.source_layout);
  info.width = env.image.width;
  info.height = env.image.height;
  info.face_size = env.face_size();
  info.nan_channel_values = stats.nan_count;
  info.inf_channel_values = stats.inf_count;
  info.negative_channel_values = stats.negative_count;
  info.max_channel_value = static_cast<double>(stats.max_finite);
  return info;
}

// Radiance near the float range (an OpenEXR image of 1.7e38) projects to coefficients that only
// a double holds: refused where they would become infinite, naming the file.
ToolError overflow_error(const std::string& path, const io::ImageRgb& image, const char* precision) {
  char largest[32];
  std::snprintf(largest, sizeof largest, "%g", static_cast<double>(io::image_value_stats(image).max_finite));
  return ToolError(path, std::string("the image's values are too large (largest ") + largest +
                             "): its SH projection overflows " + precision + "precision");
}

// The document's coefficients as the float SH the runtime works with; image (when known) names
// the largest value in the error.
RadianceSh single_precision_sh(const io::ShDocument& doc, const std::string& path, const io::ImageRgb* image) {
  for (const double c : doc.coefficients) {
    if (!(std::fabs(c) <= static_cast<double>(std::numeric_limits<float>::max()))) {
      if (image != nullptr) throw overflow_error(path, *image, "single ");
      throw ToolError(path, "its SH projection overflows single precision");
    }
  }
  return doc.to_radiance_sh();
}

std::array<double, 27> project_double(const io::ImageRgb& image, io::EnvironmentLayout layout) {
  const EnvImageView view = EnvImageView::rgb_f32(image.pixels.data(), image.width, image.height);
  return layout == io::EnvironmentLayout::cube ? project_cubemap_double(cube_from_vertical_strip(view, CubeLayout::gl))
                                               : project_latlong_double(view);
}

bool all_finite(const std::array<double, 27>& coefficients) {
  return std::all_of(coefficients.begin(), coefficients.end(), [](double c) { return std::isfinite(c); });
}

// Projects an environment; without a window the double sums are kept, with one the float probe
// is windowed or deringed by the runtime.
io::ShDocument project(const std::string& path, const io::EnvironmentFile& file, const std::string& window,
                       float window_width) {
  const io::EnvironmentImage& env = file.environment;
  io::ShDocument doc;
  doc.coefficients = project_double(env.image, env.layout);
  if (!all_finite(doc.coefficients)) {
    // The kernels weight texels in single precision, which values near the float range overflow
    // (an OpenEXR test image reaches 1.7e38): project a copy scaled by 2^-64 and scale the sums
    // back in double, exactly (powers of two; only values below about 2^-85 are lost, which
    // next to such values is no change).
    io::ImageRgb scaled = env.image;
    for (float& v : scaled.pixels) v = std::ldexp(v, -64);
    doc.coefficients = project_double(scaled, env.layout);
    for (double& c : doc.coefficients) c = std::ldexp(c, 64);
  }
  if (!all_finite(doc.coefficients)) throw overflow_error(path, file.environment.image, "double ");
  doc.window = window;
  doc.source = describe(path, file);
  if (window != "none") {
    RadianceSh sh = single_precision_sh(doc, path, &env.image);
    if (window == "hann") {
      sh = apply_window(sh, sh_window_hann(window_width));
    } else if (window == "lanczos") {
      sh = apply_window(sh, sh_window_lanczos(window_width));
    } else {
      sh = dering_sh(sh);
    }
    for (int c = 0; c < 3; ++c) {
      for (int i = 0; i < kShCoeffCount; ++i) doc.coefficients[static_cast<std::size_t>(c * 9 + i)] = sh.at(c, i);
    }
  }
  return doc;
}

io::EnvironmentFile read_environment_or_throw(const std::string& path) {
  return value_or_throw(io::read_environment(path));
}

void print_table(const io::ShDocument& doc) {
  if (doc.source) {
    const io::ShSourceInfo& s = *doc.source;
    std::printf("image: %s\n", s.file.c_str());
    if (s.layout == "cube") {
      std::printf("  %s, cube map, 6 faces of %d x %d (%s)\n", s.format.c_str(), s.face_size, s.face_size,
                  s.source_layout == "openexr_cube" ? "OpenEXR cube layout, re-laid out to D3D/GL faces"
                                                    : "vertical strip of D3D/GL faces");
    } else {
      std::printf("  %s, lat-long map, %d x %d%s\n", s.format.c_str(), s.width, s.height,
                  s.source_layout == "openexr_latlong" ? " (OpenEXR envmap attribute)" : "");
    }
    std::printf(
        "  largest value %.6g; %zu negative channel values (kept); %zu NaN and %zu Inf channel values (skipped)\n",
        s.max_channel_value, s.negative_channel_values, s.nan_channel_values, s.inf_channel_values);
  }
  std::printf("window: %s\n\n", doc.window.c_str());
  std::printf("radiance SH, c_i = integral of L(w) Y_i(w) dw (glTF frame, +Y up)\n");
  std::printf("   i   l   m             R             G             B\n");
  for (int i = 0; i < kShCoeffCount; ++i) {
    const int l = i == 0 ? 0 : (i < 4 ? 1 : 2);
    const int m = i - l * (l + 1);
    std::printf("  %2d  %2d  %2d  %12.6g  %12.6g  %12.6g\n", i, l, m, doc.coefficients[static_cast<std::size_t>(i)],
                doc.coefficients[static_cast<std::size_t>(9 + i)], doc.coefficients[static_cast<std::size_t>(18 + i)]);
  }
  std::printf("\nirradiance E(n) on surfaces facing\n");
  const IrradianceSh irradiance =
      convolve_cosine(single_precision_sh(doc, doc.source ? doc.source->file : std::string(), nullptr));
  const struct {
    const char* name;
    Vec3 n;
  } axes[] = {{"+X", {1, 0, 0}},         {"-X", {-1, 0, 0}}, {"+Y (up)", {0, 1, 0}},
              {"-Y (down)", {0, -1, 0}}, {"+Z", {0, 0, 1}},  {"-Z", {0, 0, -1}}};
  for (const auto& axis : axes) {
    const Vec3 e = eval_irradiance(irradiance, axis.n);
    std::printf("  %-10s %12.6g  %12.6g  %12.6g\n", axis.name, static_cast<double>(e.x), static_cast<double>(e.y),
                static_cast<double>(e.z));
  }
}

void run_project(const ProjectOptions& options) {
  const io::EnvironmentFile file = read_environment_or_throw(options.input);
  const io::ShDocument doc = project(options.input, file, options.window, options.window_width);
  if (options.json) {
    std::fputs(io::sh_document_to_json(doc).c_str(), stdout);
  } else {
    print_table(doc);
  }
}

// The SH to render: projected from an image, or read from a coefficients file. The content
// decides, not the name.
io::ShDocument load_sh(const RenderOptions& options) {
  // What the content must start with is checked before the whole file is read.
  const auto check = [&](std::span<const std::uint8_t> head, std::uint64_t) -> Status {
    const auto first = std::find_if(head.begin(), head.end(), [](std::uint8_t c) { return !std::isspace(c); });
    if (io::is_exr(head) || io::is_radiance_hdr(head) || first == head.end() || *first == '{') return Ok{};
    return Error{options.input, "", "not an OpenEXR or Radiance HDR image, nor an SH coefficients JSON file"};
  };
  std::vector<std::uint8_t> bytes = value_or_throw(read_file_checked(options.input, std::size_t{1} << 31, 16, check));
  if (io::is_exr(bytes) || io::is_radiance_hdr(bytes)) {
    const io::EnvironmentFile file = value_or_throw(io::read_environment_from_memory(bytes, options.input));
    return project(options.input, file, options.window, options.window_width);
  }
  const auto first = std::find_if(bytes.begin(), bytes.end(), [](std::uint8_t c) { return !std::isspace(c); });
  if (first == bytes.end() || *first != '{') {
    throw ToolError(options.input, "not an OpenEXR or Radiance HDR image, nor an SH coefficients JSON file");
  }
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  io::ShDocument doc = value_or_throw(io::parse_sh_document(text, options.input));
  if (options.window != "none")
    throw UsageError("--window applies to images; " + options.input + " holds coefficients");
  return doc;
}

// Scene level that automatic exposure maps the mean of E / pi to, before the ACES tone curve:
// chosen by eye on the example and the sample images, so the sphere's shadow side stays
// visible and its lit side keeps a gradient instead of saturating.
constexpr float kAutoExposureTarget = 0.35f;

void run_render(const RenderOptions& options) {
  const std::string ext = lower_extension(options.output);
  if (ext != ".png" && ext != ".exr") throw UsageError("-o must name a .png or .exr file: " + options.output);
  check_outputs({{"-o", options.output}}, {{"the input", options.input}});
  const io::ShDocument doc = load_sh(options);
  const RadianceSh sh = single_precision_sh(doc, options.input, nullptr);
  io::ImageRgb picture = io::render_sh_preview(sh, options.size);

  std::string exposure_note;
  if (ext == ".exr") {
    // Linear E / pi; an exposure is applied only when asked for.
    if (options.exposure_ev) {
      const float scale = std::exp2(*options.exposure_ev);
      for (float& v : picture.pixels) v *= scale;
      exposure_note = ", exposure " + std::to_string(*options.exposure_ev) + " EV";
    }
    io::ExrWriteOptions exr;
    exr.pixel_type = io::ExrPixelType::float32;
    exr.comments =
        "probekit sh render: irradiance E(n)/pi, left a lat-long map of normals, right a white sphere seen from +Z";
    value_or_throw(io::write_exr(options.output, picture, exr));
  } else {
    // Automatic exposure puts the mean of E / pi at mid grey before tone mapping.
    float ev = 0.0f;
    if (options.exposure_ev) {
      ev = *options.exposure_ev;
    } else {
      const float mean = io::sh_preview_mean_luminance(sh);
      ev = mean > 0.0f && std::isfinite(mean) ? std::log2(kAutoExposureTarget / mean) : 0.0f;
    }
    // Exposure, ACES (Stephen Hill's fit, the runtime's default tone curve), 8-bit sRGB.
    const std::size_t count = static_cast<std::size_t>(picture.width) * static_cast<std::size_t>(picture.height);
    std::vector<std::uint32_t> packed(count);
    tonemap_to_srgb8(picture.pixels, std::exp2(ev), TonemapSettings{}, packed);
    io::ImageRgb8 png(picture.width, picture.height);
    for (std::size_t k = 0; k < count; ++k) {
      png.pixels[3 * k] = static_cast<std::uint8_t>(packed[k] & 0xffu);
      png.pixels[3 * k + 1] = static_cast<std::uint8_t>((packed[k] >> 8) & 0xffu);
      png.pixels[3 * k + 2] = static_cast<std::uint8_t>((packed[k] >> 16) & 0xffu);
    }
    value_or_throw(io::write_png(options.output, png));
    char text[64];
    std::snprintf(text, sizeof text, ", exposure %+.2f EV%s", static_cast<double>(ev),
                  options.exposure_ev ? "" : " (auto)");
    exposure_note = text;
  }
  std::printf("wrote %s (%d x %d: irradiance as a lat-long map of normals | a white sphere lit by it%s)\n",
              options.output.c_str(), picture.width, picture.height, exposure_note.c_str());
}

void add_window_options(CLI::App* command, std::string& window, float& width) {
  command
      ->add_option("--window", window,
                   "ringing control: none (default), hann, lanczos, or dering (non-negative irradiance)")
      ->check(CLI::IsMember({"none", "hann", "lanczos", "dering"}));
  command->add_option("--window-width", width, "width in bands of the hann and lanczos windows (default 3)")
      ->check(finite_range(1.0f, 64.0f));
}

const CommandRegistration kShCommands(20, [](CLI::App& app, int& exit_code) {
  CLI::App* sh =
      app.add_subcommand("sh", "L2 spherical-harmonics probes: project environment maps, render what they light");
  sh->require_subcommand(1);

  auto project_options = std::make_shared<ProjectOptions>();
  CLI::App* project_cmd = sh->add_subcommand(
      "project", "Project an environment map (.exr or .hdr, lat-long or cube) to 9 x RGB radiance SH coefficients");
  project_cmd->add_option("image", project_options->input, "environment map: OpenEXR or Radiance HDR")->required();
  add_window_options(project_cmd, project_options->window, project_options->window_width);
  project_cmd->add_flag(
      "--json", project_options->json,
      "print JSON (sh_radiance_rgb: 9 x [R, G, B] in index order, plus image info) instead of a table");
  project_cmd->callback([project_options, &exit_code]() {
    run_project(*project_options);
    exit_code = 0;
  });

  auto render_options = std::make_shared<RenderOptions>();
  CLI::App* render_cmd = sh->add_subcommand(
      "render", "Render the irradiance an SH probe gives: a lat-long map of normals and a lit sphere, side by side");
  render_cmd
      ->add_option("input", render_options->input,
                   "environment map (.exr, .hdr) or coefficients JSON (sh project --json)")
      ->required();
  render_cmd
      ->add_option("-o,--output", render_options->output,
                   "output picture: .png (exposed, ACES tone-mapped, sRGB) or .exr (linear E/pi)")
      ->required();
  render_cmd
      ->add_option("--size", render_options->size, "panel height N in pixels; the picture is 3N x N (default 256)")
      ->check(CLI::Range(8, 4096));
  render_cmd->add_option("--exposure", render_options->exposure_ev,
                         "exposure in EV (PNG default: automatic, from the mean irradiance; EXR default: none)");
  add_window_options(render_cmd, render_options->window, render_options->window_width);
  render_cmd->callback([render_options, &exit_code]() {
    run_render(*render_options);
    exit_code = 0;
  });
});

}  // namespace
}  // namespace probekit::cli
