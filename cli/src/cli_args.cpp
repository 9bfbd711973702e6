// Shared argument parsing (cli_args.h).
#include "cli_args.h"

#include <cctype>
#include <filesystem>
#include <sstream>
#include <stdexcept>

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

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace probekit::cli
