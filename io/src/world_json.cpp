// JSON import and export of a probe world (format in world_json.h).
//
// The parser throws a private FieldError internally (it keeps the code a plain walk over the
// document) and turns it into an Error at the boundary: no exception leaves this file.
#include "probekit/io/world_json.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <span>
#include <vector>

#include "probekit/io/json_parse.h"
#include "probekit/runtime/format/file_io.h"
#include "probekit/runtime/format/file_io_fs.h"

namespace probekit::io {

namespace {

using nlohmann::json;
using ojson = nlohmann::ordered_json;

// ---------------------------------------------------------------------------------------------
// Writing

// The double whose shortest text reads back as f (so 0.1f is written "0.1", not
// "0.10000000149011612"); falls back to f's exact double in the (rare) case where reading that
// text as a double and rounding to float would not give f back.
double shortest(float f) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, f);
  *r.ptr = '\0';
  const double d = std::strtod(buf, nullptr);
  return static_cast<float>(d) == f ? d : static_cast<double>(f);
}

ojson vec3_json(const Vec3& v) { return ojson::array({shortest(v.x), shortest(v.y), shortest(v.z)}); }

ojson probe_json(const RadianceSh& sh) {
  ojson out = ojson::array();
  for (int i = 0; i < kShCoeffCount; ++i)
    out.push_back(ojson::array({shortest(sh.at(0, i)), shortest(sh.at(1, i)), shortest(sh.at(2, i))}));
  return out;
}

ojson overrides_json(const LightingOverrides& o) {
  ojson out = ojson::object();
  if (!o.directional.empty()) {
    ojson list = ojson::array();
    for (const auto& d : o.directional)
      list.push_back({{"direction", vec3_json(d.direction)}, {"illuminance", vec3_json(d.illuminance)}});
    out["directional"] = std::move(list);
  }
  if (!o.ambient.empty()) {
    ojson list = ojson::array();
    for (const auto& a : o.ambient) list.push_back({{"radiance", vec3_json(a.radiance)}});
    out["ambient"] = std::move(list);
  }
  if (!o.spheres.empty()) {
    ojson list = ojson::array();
    for (const auto& s : o.spheres) {
      list.push_back(
          {{"centre", vec3_json(s.centre)}, {"radius", shortest(s.radius)}, {"radiance", vec3_json(s.radiance)}});
    }
    out["spheres"] = std::move(list);
  }
  if (!o.rectangles.empty()) {
    ojson list = ojson::array();
    for (const auto& r : o.rectangles) {
      list.push_back({{"centre", vec3_json(r.centre)},
                      {"half_u", vec3_json(r.half_u)},
                      {"half_v", vec3_json(r.half_v)},
                      {"radiance", vec3_json(r.radiance)},
                      {"two_sided", r.two_sided}});
    }
    out["rectangles"] = std::move(list);
  }
  return out;
}

// Pretty printing with leaf arrays (arrays of scalars, or of arrays of scalars: vectors, probes,
// validity lists) kept on one line.
bool is_leaf_array(const ojson& j) {
  if (!j.is_array()) return false;
  for (const ojson& e : j) {
    if (e.is_object()) return false;
    if (e.is_array()) {
      for (const ojson& x : e) {
        if (x.is_structured()) return false;
      }
    }
  }
  return true;
}

void pretty(const ojson& j, int depth, std::string& out) {
  const std::string pad(static_cast<std::size_t>(2 * depth), ' ');
  const std::string pad_in(static_cast<std::size_t>(2 * (depth + 1)), ' ');
  if (j.is_object() && !j.empty()) {
    out += "{\n";
    std::size_t k = 0;
    for (auto it = j.begin(); it != j.end(); ++it, ++k) {
      out += pad_in + ojson(it.key()).dump(-1, ' ', false, ojson::error_handler_t::replace) + ": ";
      pretty(it.value(), depth + 1, out);
      out += k + 1 < j.size() ? ",\n" : "\n";
    }
    out += pad + "}";
  } else if (j.is_array() && !j.empty() && !is_leaf_array(j)) {
    out += "[\n";
    for (std::size_t k = 0; k < j.size(); ++k) {
      out += pad_in;
      pretty(j[k], depth + 1, out);
      out += k + 1 < j.size() ? ",\n" : "\n";
    }
    out += pad + "]";
  } else {
    // Leaves: nlohmann writes the shortest text that reads back to the same double.
    std::string s = j.dump(-1, ' ', false, ojson::error_handler_t::replace);
    // One space after commas keeps long probe lines readable.
    std::string spaced;
    spaced.reserve(s.size() + s.size() / 8);
    bool in_string = false;
    for (std::size_t k = 0; k < s.size(); ++k) {
      const char c = s[k];
      spaced += c;
      if (c == '"' && (k == 0 || s[k - 1] != '\\')) in_string = !in_string;
      if (c == ',' && !in_string) spaced += ' ';
    }
    out += spaced;
  }
}

// ---------------------------------------------------------------------------------------------
// Reading

struct FieldError {
  std::string element;
  std::string message;
  ErrorKind kind = ErrorKind::malformed;
};

[[noreturn]] void fail(std::string element, std::string message, ErrorKind kind = ErrorKind::malformed) {
  throw FieldError{std::move(element), std::move(message), kind};
}

std::string at(const std::string& base, const char* key) { return base.empty() ? key : base + "." + key; }
std::string idx(const std::string& base, std::size_t index) { return base + "[" + std::to_string(index) + "]"; }

void only_keys(const json& j, const std::string& where, std::initializer_list<const char*> allowed) {
  if (!j.is_object()) fail(where.empty() ? "document" : where, "must be an object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* k : allowed) known = known || it.key() == k;
    if (!known) fail(where.empty() ? it.key() : where + "." + it.key(), "unknown field");
  }
}

const json& member(const json& j, const std::string& where, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) fail(at(where, key), "missing");
  return *it;
}

float number(const json& j, const std::string& where) {
  if (!j.is_number()) fail(where, "must be a number");
  const double d = j.get<double>();
  if (!std::isfinite(d) || std::fabs(d) > static_cast<double>(std::numeric_limits<float>::max())) {
    fail(where, "must be a finite number in float range");
  }
  return static_cast<float>(d);
}

std::int64_t integer(const json& j, const std::string& where, std::int64_t lo, std::int64_t hi) {
  std::int64_t v = 0;
  if (j.is_number_integer()) {
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)) {
      fail(where, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    v = j.get<std::int64_t>();
  } else if (j.is_number_float()) {
    const double d = j.get<double>();
    if (!(d == std::floor(d)) || !(d >= static_cast<double>(lo) && d <= static_cast<double>(hi))) {
      fail(where, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    v = static_cast<std::int64_t>(d);
  } else {
    fail(where, "must be an integer");
  }
  if (v < lo || v > hi) fail(where, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

const json& array_of(const json& j, const std::string& where, std::size_t n) {
  if (!j.is_array() || j.size() != n) fail(where, "must be an array of " + std::to_string(n));
  return j;
}

Vec3 vec3(const json& j, const std::string& where) {
  array_of(j, where, 3);
  return {number(j[0], idx(where, 0)), number(j[1], idx(where, 1)), number(j[2], idx(where, 2))};
}

RadianceSh probe(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != kShCoeffCount) fail(where, "a probe must be 9 [R, G, B] triples");
  RadianceSh sh;
  for (std::size_t i = 0; i < kShCoeffCount; ++i) {
    const std::string e = idx(where, i);
    if (!j[i].is_array() || j[i].size() != 3) fail(e, "a probe must be 9 [R, G, B] triples");
    for (std::size_t c = 0; c < 3; ++c) sh.at(static_cast<int>(c), static_cast<int>(i)) = number(j[i][c], idx(e, c));
  }
  return sh;
}

std::int32_t env_index(const json& j, const std::string& where) {
  if (j.is_null()) return kNoEnvironmentMap;
  return static_cast<std::int32_t>(integer(j, where, -1, std::numeric_limits<std::int32_t>::max()));
}

LightingOverrides overrides(const json& j, const std::string& where) {
  only_keys(j, where, {"directional", "ambient", "spheres", "rectangles"});
  LightingOverrides o;
  auto list = [&](const char* key) -> const json* {
    const auto it = j.find(key);
    if (it == j.end()) return nullptr;
    if (!it->is_array()) fail(at(where, key), "must be an array");
    if (it->size() > kMaxOverridesPerVolume) fail(at(where, key), "more than 4096 lights", ErrorKind::limit);
    return &*it;
  };
  if (const json* l = list("directional")) {
    for (std::size_t k = 0; k < l->size(); ++k) {
      const std::string e = idx(at(where, "directional"), k);
      only_keys((*l)[k], e, {"direction", "illuminance"});
      o.directional.push_back({vec3(member((*l)[k], e, "direction"), at(e, "direction")),
                               vec3(member((*l)[k], e, "illuminance"), at(e, "illuminance"))});
    }
  }
  if (const json* l = list("ambient")) {
    for (std::size_t k = 0; k < l->size(); ++k) {
      const std::string e = idx(at(where, "ambient"), k);
      only_keys((*l)[k], e, {"radiance"});
      o.ambient.push_back({vec3(member((*l)[k], e, "radiance"), at(e, "radiance"))});
    }
  }
  if (const json* l = list("spheres")) {
    for (std::size_t k = 0; k < l->size(); ++k) {
      const std::string e = idx(at(where, "spheres"), k);
      only_keys((*l)[k], e, {"centre", "radius", "radiance"});
      o.spheres.push_back({vec3(member((*l)[k], e, "centre"), at(e, "centre")),
                           number(member((*l)[k], e, "radius"), at(e, "radius")),
                           vec3(member((*l)[k], e, "radiance"), at(e, "radiance"))});
    }
  }
  if (const json* l = list("rectangles")) {
    for (std::size_t k = 0; k < l->size(); ++k) {
      const std::string e = idx(at(where, "rectangles"), k);
      const json& r = (*l)[k];
      only_keys(r, e, {"centre", "half_u", "half_v", "radiance", "two_sided"});
      RectLightOverride rect;
      rect.centre = vec3(member(r, e, "centre"), at(e, "centre"));
      rect.half_u = vec3(member(r, e, "half_u"), at(e, "half_u"));
      rect.half_v = vec3(member(r, e, "half_v"), at(e, "half_v"));
      rect.radiance = vec3(member(r, e, "radiance"), at(e, "radiance"));
      if (const auto it = r.find("two_sided"); it != r.end()) {
        if (!it->is_boolean()) fail(at(e, "two_sided"), "must be true or false");
        rect.two_sided = it->get<bool>();
      }
      o.rectangles.push_back(rect);
    }
  }
  return o;
}

ProbeVolume volume(const json& j, const std::string& where, std::size_t& probe_budget) {
  only_keys(j, where,
            {"name", "centre", "rotation", "half_extents", "density", "fade_distance", "priority", "environment_map",
             "probes", "validity", "overrides"});
  ProbeVolume v;
  if (const auto it = j.find("name"); it != j.end()) {
    if (!it->is_string()) fail(at(where, "name"), "must be a string");
    v.name = it->get<std::string>();
  }
  v.box.centre = vec3(member(j, where, "centre"), at(where, "centre"));
  if (const auto it = j.find("rotation"); it != j.end()) {
    const std::string e = at(where, "rotation");
    array_of(*it, e, 4);
    v.box.rotation = {number((*it)[0], idx(e, 0)), number((*it)[1], idx(e, 1)), number((*it)[2], idx(e, 2)),
                      number((*it)[3], idx(e, 3))};
  }
  v.box.half_extents = vec3(member(j, where, "half_extents"), at(where, "half_extents"));
  {
    const std::string e = at(where, "density");
    const json& d = array_of(member(j, where, "density"), e, 3);
    v.density = {static_cast<std::uint32_t>(integer(d[0], idx(e, 0), 1, kMaxDensityPerAxis)),
                 static_cast<std::uint32_t>(integer(d[1], idx(e, 1), 1, kMaxDensityPerAxis)),
                 static_cast<std::uint32_t>(integer(d[2], idx(e, 2), 1, kMaxDensityPerAxis))};
  }
  v.fade_distance = vec3(member(j, where, "fade_distance"), at(where, "fade_distance"));
  if (const auto it = j.find("priority"); it != j.end()) {
    v.priority = static_cast<std::int32_t>(integer(*it, at(where, "priority"), std::numeric_limits<std::int32_t>::min(),
                                                   std::numeric_limits<std::int32_t>::max()));
  }
  if (const auto it = j.find("environment_map"); it != j.end())
    v.environment_map = env_index(*it, at(where, "environment_map"));

  const std::uint64_t count = v.density.count();
  if (count > probe_budget) {
    fail(at(where, "density"),
         "asks for " + std::to_string(count) + " probes, more than the " + std::to_string(probe_budget) +
             " this reader allows for the rest of the world",
         ErrorKind::limit);
  }
  probe_budget -= static_cast<std::size_t>(count);
  const std::string pe = at(where, "probes");
  const json& probes = member(j, where, "probes");
  if (probes.is_object()) {
    only_keys(probes, pe, {"fill"});
    v.probes.assign(static_cast<std::size_t>(count), probe(member(probes, pe, "fill"), at(pe, "fill")));
  } else {
    if (!probes.is_array() || probes.size() != count) {
      fail(pe, "must be an array of " + std::to_string(count) + " probes (the density's count) or {\"fill\": probe}");
    }
    v.probes.reserve(static_cast<std::size_t>(count));
    for (std::size_t k = 0; k < probes.size(); ++k) v.probes.push_back(probe(probes[k], idx(pe, k)));
  }
  if (const auto it = j.find("validity"); it != j.end()) {
    const std::string e = at(where, "validity");
    if (!it->is_array() || it->size() != count) fail(e, "must be an array of " + std::to_string(count) + " 0/1 flags");
    v.validity.reserve(static_cast<std::size_t>(count));
    for (std::size_t k = 0; k < it->size(); ++k)
      v.validity.push_back(static_cast<std::uint8_t>(integer((*it)[k], idx(e, k), 0, 1)));
  } else {
    v.validity.assign(static_cast<std::size_t>(count), 1);
  }
  if (const auto it = j.find("overrides"); it != j.end()) v.overrides = overrides(*it, at(where, "overrides"));
  return v;
}

ProbeWorld world(const json& j, const WorldJsonReadOptions& options) {
  only_keys(j, "", {"format", "version", "settings", "global_probe", "environment_maps", "volumes"});
  const json& format = member(j, "", "format");
  if (!format.is_string() || format.get<std::string>() != kWorldJsonFormat)
    fail("format", "must be \"probekit.world\"");
  const json& version = member(j, "", "version");
  if (!version.is_number_integer() || version.get<std::int64_t>() != kWorldJsonVersion) {
    fail("version", "unsupported version " + version.dump() + " (this reader reads version 1)", ErrorKind::unsupported);
  }
  ProbeWorld w;
  if (const auto it = j.find("settings"); it != j.end()) {
    only_keys(*it, "settings", {"time_averaging_half_life", "validity_fade", "global_environment_map"});
    if (const auto s = it->find("time_averaging_half_life"); s != it->end()) {
      w.settings.time_averaging_half_life = number(*s, "settings.time_averaging_half_life");
    }
    if (const auto s = it->find("validity_fade"); s != it->end())
      w.settings.validity_fade = number(*s, "settings.validity_fade");
    if (const auto s = it->find("global_environment_map"); s != it->end()) {
      w.settings.global_environment_map = env_index(*s, "settings.global_environment_map");
    }
  }
  w.global_probe = probe(member(j, "", "global_probe"), "global_probe");
  if (const auto it = j.find("environment_maps"); it != j.end()) {
    if (!it->is_array()) fail("environment_maps", "must be an array");
    if (it->size() > kMaxEnvironmentMaps)
      fail("environment_maps", "more than 65536 environment maps", ErrorKind::limit);
    for (std::size_t k = 0; k < it->size(); ++k) {
      const std::string e = idx("environment_maps", k);
      const json& m = (*it)[k];
      only_keys(m, e, {"path", "capture_position"});
      const json& path = member(m, e, "path");
      if (!path.is_string()) fail(at(e, "path"), "must be a string");
      EnvironmentMap env;
      env.path = path.get<std::string>();
      if (const auto c = m.find("capture_position"); c != m.end())
        env.capture_position = vec3(*c, at(e, "capture_position"));
      w.environment_maps.push_back(std::move(env));
    }
  }
  if (const auto it = j.find("volumes"); it != j.end()) {
    if (!it->is_array()) fail("volumes", "must be an array");
    if (it->size() > kMaxVolumes) fail("volumes", "more than 65536 volumes", ErrorKind::limit);
    std::size_t budget = options.max_probes;
    w.volumes.reserve(it->size());
    for (std::size_t k = 0; k < it->size(); ++k) w.volumes.push_back(volume((*it)[k], idx("volumes", k), budget));
  }
  return w;
}

}  // namespace

nlohmann::ordered_json world_to_json(const ProbeWorld& w) {
  ojson out = ojson::object();
  out["format"] = kWorldJsonFormat;
  out["version"] = kWorldJsonVersion;
  out["settings"] = {{"time_averaging_half_life", shortest(w.settings.time_averaging_half_life)},
                     {"validity_fade", shortest(w.settings.validity_fade)},
                     {"global_environment_map", w.settings.global_environment_map}};
  out["global_probe"] = probe_json(w.global_probe);
  ojson maps = ojson::array();
  for (const EnvironmentMap& m : w.environment_maps)
    maps.push_back({{"path", m.path}, {"capture_position", vec3_json(m.capture_position)}});
  out["environment_maps"] = std::move(maps);
  ojson vols = ojson::array();
  for (const ProbeVolume& v : w.volumes) {
    ojson j = ojson::object();
    if (!v.name.empty()) j["name"] = v.name;
    j["centre"] = vec3_json(v.box.centre);
    j["rotation"] = ojson::array({shortest(v.box.rotation.x), shortest(v.box.rotation.y), shortest(v.box.rotation.z),
                                  shortest(v.box.rotation.w)});
    j["half_extents"] = vec3_json(v.box.half_extents);
    j["density"] = ojson::array({v.density.x, v.density.y, v.density.z});
    j["fade_distance"] = vec3_json(v.fade_distance);
    j["priority"] = v.priority;
    j["environment_map"] = v.environment_map;
    ojson probes = ojson::array();
    for (const RadianceSh& p : v.probes) probes.push_back(probe_json(p));
    j["probes"] = std::move(probes);
    bool all_valid = true;
    for (const std::uint8_t b : v.validity) all_valid = all_valid && b != 0;
    if (!all_valid) {
      ojson flags = ojson::array();
      for (const std::uint8_t b : v.validity) flags.push_back(b != 0 ? 1 : 0);
      j["validity"] = std::move(flags);
    }
    if (!v.overrides.empty()) j["overrides"] = overrides_json(v.overrides);
    vols.push_back(std::move(j));
  }
  out["volumes"] = std::move(vols);
  return out;
}

std::string world_to_json_text(const ProbeWorld& world) {
  std::string out;
  pretty(world_to_json(world), 0, out);
  out += '\n';
  return out;
}

Result<ProbeWorld> world_from_json(const nlohmann::json& json_doc, std::string_view file,
                                   const WorldJsonReadOptions& options) {
  ProbeWorld w;
  try {
    w = world(json_doc, options);
  } catch (const FieldError& e) {
    return Error{std::string(file), e.element, e.message, e.kind};
  } catch (const nlohmann::json::exception& e) {
    return Error{std::string(file), "", std::string("unexpected JSON structure: ") + e.what()};
  }
  if (Status st = validate_world(w, file); !st) return st.error();
  return w;
}

Result<ProbeWorld> parse_world_json(std::string_view text, std::string_view file, const WorldJsonReadOptions& options) {
  json doc;
  try {
    doc = parse_json_unique_keys(text);
  } catch (const DuplicateJsonKey& e) {
    return Error{std::string(file), e.element(), e.what()};
  } catch (const nlohmann::json::exception& e) {
    // Every parse failure, also a number too large for a double (out_of_range.406, "1e400"):
    // e.what() carries the byte position ("parse error at line 3, column 14: ...").
    return Error{std::string(file), "", std::string("invalid JSON: ") + e.what()};
  }
  return world_from_json(doc, file, options);
}

Result<ProbeWorld> read_world_json(const std::filesystem::path& path, const WorldJsonReadOptions& options) {
  Result<std::vector<std::uint8_t>> bytes = read_file(path, options.max_file_bytes);
  if (!bytes) return bytes.error();
  const std::string_view text(reinterpret_cast<const char*>(bytes->data()), bytes->size());
  return parse_world_json(text, path.string(), options);
}

Status write_world_json(const std::filesystem::path& path, const ProbeWorld& world) {
  if (Status st = validate_world(world, path.string()); !st) return st;
  const std::string text = world_to_json_text(world);
  return write_file_atomic(path, std::string_view(text));
}

}  // namespace probekit::io
