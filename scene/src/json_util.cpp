// Typed, non-throwing reads of nlohmann::json values; see json_util.h.
#include "json_util.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "probekit/io/json_parse.h"

namespace probekit::scene::detail {

std::size_t json_nesting_depth(std::span<const std::uint8_t> text) {
  std::size_t depth = 0;
  std::size_t deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const std::uint8_t c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character cannot end the string
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

Result<Json> parse_json(std::span<const std::uint8_t> text, const JsonPath& where, bool allow_duplicate_keys) {
  const std::size_t depth = json_nesting_depth(text);
  if (depth > kMaxJsonDepth) {
    return where.error("JSON nests " + std::to_string(depth) + " levels deep; at most " +
                           std::to_string(kMaxJsonDepth) + " are accepted",
                       ErrorKind::limit);
  }
  try {
    if (allow_duplicate_keys) return Json::parse(text.begin(), text.end());
    return io::parse_json_unique_keys({reinterpret_cast<const char*>(text.data()), text.size()});
  } catch (const io::DuplicateJsonKey& e) {
    return JsonPath{where.file, where.element.empty() ? e.element() : where.element + "." + e.element()}.error(
        e.what());
  } catch (const Json::exception& e) {
    // nlohmann's message: "[json.exception.parse_error.101] parse error at line 3, column 7: ..."
    std::string message = e.what();
    if (const std::size_t bracket = message.find("] ");
        message.rfind("[json.exception", 0) == 0 && bracket != std::string::npos) {
      message = message.substr(bracket + 2);
    }
    return where.error("not valid JSON: " + message);
  }
}

std::string describe_kind(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::object: return "an object";
    case Json::value_t::array: return "an array";
    case Json::value_t::string: return "a string";
    case Json::value_t::boolean: return "a boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned: return "an integer";
    case Json::value_t::number_float: return "a number";
    default: return "an unexpected value";
  }
}

const Json* find_member(const Json& object, std::string_view key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

Result<double> read_number(const Json& value, const JsonPath& where) {
  if (!value.is_number()) return where.error("expected a number, found " + describe_kind(value));
  const double d = value.get<double>();
  if (!std::isfinite(d)) return where.error("number is not finite");
  return d;
}

Result<float> read_float(const Json& value, const JsonPath& where) {
  auto d = read_number(value, where);
  if (!d) return d.error();
  if (std::fabs(*d) > static_cast<double>(std::numeric_limits<float>::max())) {
    return where.error("number " + std::to_string(*d) + " does not fit a 32-bit float");
  }
  return static_cast<float>(*d);
}

Result<std::uint64_t> read_uint(const Json& value, const JsonPath& where) {
  if (value.is_number_unsigned()) return value.get<std::uint64_t>();
  if (value.is_number_integer()) {
    const auto i = value.get<std::int64_t>();
    if (i < 0) return where.error("expected an integer >= 0, found " + std::to_string(i));
    return static_cast<std::uint64_t>(i);
  }
  if (value.is_number_float()) {
    // JSON does not tell 1 from 1.0; JSON Schema counts an integral number as an integer.
    const double d = value.get<double>();
    if (std::isfinite(d) && d >= 0.0 && d < 18446744073709551616.0 && std::floor(d) == d) {
      return static_cast<std::uint64_t>(d);
    }
    return where.error("expected an integer >= 0, found " + std::to_string(d));
  }
  return where.error("expected an integer >= 0, found " + describe_kind(value));
}

Result<std::int64_t> read_int(const Json& value, const JsonPath& where) {
  if (value.is_number_integer() && !value.is_number_unsigned()) return value.get<std::int64_t>();
  if (value.is_number_unsigned()) {
    const auto u = value.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      return where.error("integer is too large");
    return static_cast<std::int64_t>(u);
  }
  if (value.is_number_float()) {
    const double d = value.get<double>();
    if (std::isfinite(d) && std::fabs(d) < 9.2e18 && std::floor(d) == d) return static_cast<std::int64_t>(d);
    return where.error("expected an integer, found " + std::to_string(d));
  }
  return where.error("expected an integer, found " + describe_kind(value));
}

Result<bool> read_bool(const Json& value, const JsonPath& where, bool allow_01) {
  if (value.is_boolean()) return value.get<bool>();
  if (allow_01 && value.is_number()) {
    const double d = value.get<double>();
    if (d == 0.0) return false;
    if (d == 1.0) return true;
  }
  return where.error(std::string("expected true or false") + (allow_01 ? " (or 0 or 1)" : "") + ", found " +
                     describe_kind(value));
}

Result<std::string> read_string(const Json& value, const JsonPath& where) {
  if (!value.is_string()) return where.error("expected a string, found " + describe_kind(value));
  return value.get<std::string>();
}

Result<std::vector<float>> read_float_array(const Json& value, std::size_t n, const JsonPath& where) {
  if (!value.is_array() || value.size() != n) {
    return where.error("expected an array of " + std::to_string(n) + " numbers, found " +
                       (value.is_array() ? "an array of " + std::to_string(value.size()) : describe_kind(value)));
  }
  std::vector<float> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto f = read_float(value[i], where.index(i));
    if (!f) return f.error();
    out.push_back(*f);
  }
  return out;
}

Result<Vec3> read_vec3(const Json& value, const JsonPath& where) {
  auto a = read_float_array(value, 3, where);
  if (!a) return a.error();
  return Vec3{(*a)[0], (*a)[1], (*a)[2]};
}

Result<Vec3> read_scalar_or_vec3(const Json& value, const JsonPath& where) {
  if (value.is_number()) {
    auto f = read_float(value, where);
    if (!f) return f.error();
    return Vec3{*f, *f, *f};
  }
  if (!value.is_array())
    return where.error("expected a number or an array of 3 numbers, found " + describe_kind(value));
  return read_vec3(value, where);
}

}  // namespace probekit::scene::detail
