// Shared argument parsing (cli_args.h).
#include "cli_args.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

#include "command_registry.h"
#include "probekit/scene/volume_description.h"

namespace probekit::cli {

Vec3 parse_point(const std::string& text, const std::string& what) {
  Vec3 p;
  std::stringstream in(text);
  std::string part;
  int n = 0;
  while (std::getline(in, part, ',')) {
    if (n == 3) throw UsageError(what + ": expected X,Y,Z");
    try {
      std::size_t used = 0;
      p[n] = std::stof(part, &used);
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw UsageError(what + ": '" + part + "' is not a number");
    }
    ++n;
  }
  if (n != 3 || !is_finite(p)) throw UsageError(what + ": expected three finite numbers X,Y,Z");
  if (!scene::within_world_limit(p)) throw UsageError(what + ": " + kOutsideWorld);
  return p;
}

std::vector<float> parse_numbers(const std::string& text, std::size_t count, const std::string& what,
                                 const std::string& form) {
  std::vector<float> values;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, ',')) {
    try {
      std::size_t used = 0;
      values.push_back(std::stof(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw UsageError(what + ": '" + part + "' is not a number (expected " + form + ")");
    }
    if (!std::isfinite(values.back())) throw UsageError(what + ": expected finite numbers " + form);
  }
  if (values.size() != count || (!text.empty() && text.back() == ','))
    throw UsageError(what + ": expected " + std::to_string(count) + " numbers " + form);
  return values;
}

namespace {

// Whether two paths name one file: by identity when both exist, else by spelling.
bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  const std::filesystem::path pa(a), pb(b);
  if (std::filesystem::exists(pa, ec) && std::filesystem::exists(pb, ec)) {
    const bool same = std::filesystem::equivalent(pa, pb, ec);
    return !ec && same;
  }
  const std::filesystem::path ca = std::filesystem::weakly_canonical(pa, ec);
  if (ec) return false;
  const std::filesystem::path cb = std::filesystem::weakly_canonical(pb, ec);
  return !ec && ca == cb;
}

// Whether a command can create files in the folder an output goes to, tried by creating one:
// a read-only folder is found before the work, not after it. A folder that does not exist yet
// is the command's to create (or to report).
void check_folder_writable(const NamedPath& out) {
  std::filesystem::path folder = std::filesystem::path(out.path).parent_path();
  if (folder.empty()) folder = ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) return;
  const std::filesystem::path probe = folder / (".probekit-write-check-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0 && errno != EEXIST) {
    throw ToolError(out.path,
                    "(" + out.role + ") cannot be written: its folder " + folder.string() + " refuses new files (" +
                        std::strerror(errno) + ")",
                    ErrorKind::io);
  }
  if (fd >= 0) {
    ::close(fd);
    std::filesystem::remove(probe, ec);
  }
}

}  // namespace

void check_outputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    const NamedPath& out = outputs[o];
    if (out.path.empty()) continue;
    std::error_code ec;
    const std::filesystem::file_status status = std::filesystem::status(out.path, ec);
    if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
      throw ToolError(out.path, "(" + out.role + ") exists and is not a regular file; it is not replaced",
                      ErrorKind::io);
    }
    check_folder_writable(out);
    for (const NamedPath& in : inputs) {
      if (!in.path.empty() && same_file(out.path, in.path)) {
        throw UsageError(out.role + ": '" + out.path + "' is the same file as " + in.role +
                         "; the command would overwrite its own input");
      }
    }
    for (std::size_t k = o + 1; k < outputs.size(); ++k) {
      if (!outputs[k].path.empty() && same_file(out.path, outputs[k].path)) {
        throw UsageError(outputs[k].role + ": '" + outputs[k].path + "' is the same file as " + out.role +
                         "; each output needs its own file");
      }
    }
  }
}

CLI::Validator finite_range(double lo, double hi) {
  const CLI::Range range(lo, hi);
  CLI::Validator v(
      [range](std::string& text) {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value)) return std::string("Value " + text + " is not a number");
        if (!std::isfinite(value)) return std::string("Value " + text + " is not a finite number");
        return range(text);
      },
      range.get_description());
  return v;
}

void refuse_empty_values(CLI::App& app) {
  const CLI::Validator non_empty(
      [](std::string& value) { return value.empty() ? std::string("an empty value is not allowed") : std::string(); },
      "", "non-empty");
  for (CLI::Option* option : app.get_options()) {
    if (option->get_type_size_max() == 0) continue;  // a flag: no value to check
    option->check(non_empty);
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) refuse_empty_values(*sub);
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

PixelSize parse_pixel_size(const std::string& text, const std::string& option) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 16 || h < 16 ||
      w > 8192 || h > 8192) {
    throw UsageError(option + " " + text + ": give WIDTHxHEIGHT, each 16 to 8192 (e.g. 1280x720)");
  }
  return {w, h};
}

}  // namespace probekit::cli
