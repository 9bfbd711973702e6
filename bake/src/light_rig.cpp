// Light-rig JSON (light_rig.h) through nlohmann-json, strict.
#include "probekit/bake/light_rig.h"

#include <cmath>
#include <limits>
#include <optional>

#include <nlohmann/json.hpp>

#include "probekit/io/json_parse.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"
#include "probekit/runtime/sh/lights.h"
#include "probekit/runtime/sh/storage.h"

namespace probekit::bake {

namespace {

using nlohmann::json;

struct Parser {
  const std::string& name;

  Error error(const std::string& element, const std::string& message) const { return Error{name, element, message}; }

  std::optional<float> number(const json& j) const {
    if (!j.is_number()) return std::nullopt;
    const double v = j.get<double>();
    if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max())) return std::nullopt;
    return static_cast<float>(v);
  }

  // [x, y, z] of finite numbers.
  std::optional<Vec3> vec3(const json& j) const {
    if (!j.is_array() || j.size() != 3) return std::nullopt;
    Vec3 v;
    for (int a = 0; a < 3; ++a) {
      const auto x = number(j[static_cast<std::size_t>(a)]);
      if (!x) return std::nullopt;
      v[a] = *x;
    }
    return v;
  }

  // A colour: [r, g, b] or one number for grey.
  std::optional<Vec3> color(const json& j) const {
    if (const auto s = number(j)) return Vec3{*s, *s, *s};
    return vec3(j);
  }
};

}  // namespace

Result<RadianceSh> parse_light_rig(std::string_view text, const std::string& name) {
  json doc;
  try {
    doc = io::parse_json_unique_keys(text);
  } catch (const io::DuplicateJsonKey& e) {
    return Error{name, e.element(), e.what()};
  } catch (const json::exception& e) {  // also a number too large for a double ("1e400")
    return Error{name, "", std::string("not valid JSON: ") + e.what()};
  }
  if (!doc.is_object()) return Error{name, "", "a light rig is a JSON object"};
  const Parser p{name};
  RadianceSh sh{};
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    const std::string& key = it.key();
    const json& value = it.value();
    if (key == "version") {
      if (!value.is_number_integer() || value.get<long long>() != 1)
        return p.error("version", "only version 1 is known");
      continue;
    }
    if (key != "directional" && key != "ambient" && key != "hemisphere") {
      return p.error(key, "unknown key (expected directional, ambient, hemisphere or version)");
    }
    if (!value.is_array()) return p.error(key, "must be an array of light objects");
    for (std::size_t i = 0; i < value.size(); ++i) {
      const std::string element = key + "[" + std::to_string(i) + "]";
      const json& light = value[i];
      if (!light.is_object()) return p.error(element, "must be an object");
      const auto expect_keys = [&](std::initializer_list<const char*> allowed) -> std::optional<Error> {
        for (auto f = light.begin(); f != light.end(); ++f) {
          bool known = false;
          for (const char* a : allowed) known = known || f.key() == a;
          if (!known) return p.error(element + "." + f.key(), "unknown key");
        }
        for (const char* a : allowed) {
          if (!light.contains(a)) return p.error(element + "." + a, "missing");
        }
        return std::nullopt;
      };
      if (key == "directional") {
        if (auto e = expect_keys({"direction", "illuminance"})) return *e;
        const auto d = p.vec3(light["direction"]);
        if (!d || !(length(*d) > 0.0f))
          return p.error(element + ".direction", "must be [x, y, z], finite and non-zero");
        const auto e = p.color(light["illuminance"]);
        if (!e) return p.error(element + ".illuminance", "must be a finite number or [r, g, b]");
        sh += sh_directional_light(normalize(*d), *e);
      } else if (key == "ambient") {
        if (auto e = expect_keys({"radiance"})) return *e;
        const auto l = p.color(light["radiance"]);
        if (!l) return p.error(element + ".radiance", "must be a finite number or [r, g, b]");
        sh += sh_ambient_light(*l);
      } else {
        if (auto e = expect_keys({"up", "sky", "ground"})) return *e;
        const auto up = p.vec3(light["up"]);
        if (!up || !(length(*up) > 0.0f)) return p.error(element + ".up", "must be [x, y, z], finite and non-zero");
        const auto sky = p.color(light["sky"]);
        if (!sky) return p.error(element + ".sky", "must be a finite number or [r, g, b]");
        const auto ground = p.color(light["ground"]);
        if (!ground) return p.error(element + ".ground", "must be a finite number or [r, g, b]");
        sh += sh_hemisphere_light(normalize(*up), *sky, *ground);
      }
    }
  }
  if (!sh_all_finite(sh)) return Error{name, "", "the rig's lights add up to non-finite values"};
  return sh;
}

Result<RadianceSh> read_light_rig(const std::filesystem::path& path) {
  auto bytes = read_file(path, std::size_t{16} << 20);
  if (!bytes.ok()) return bytes.error();
  const auto& b = bytes.value();
  return parse_light_rig(std::string_view(reinterpret_cast<const char*>(b.data()), b.size()), path.string());
}

}  // namespace probekit::bake
