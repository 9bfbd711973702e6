// Typed reads of nlohmann::json values with Errors that name the file and the element, shared
// by the glTF preflight checks and the volume descriptions. Nothing here throws: every type or
// range mismatch is an Error ("nodes[2].matrix: expected an array of 16 numbers, found a
// string").
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "probekit/runtime/core/error.h"
#include "probekit/runtime/core/math.h"

namespace probekit::scene::detail {

using Json = nlohmann::json;

// Where a value sits, for messages: the file and the element path ("meshes[0].primitives[1]").
struct JsonPath {
  const std::string* file = nullptr;
  std::string element;

  JsonPath member(std::string_view key) const {
    return {file, element.empty() ? std::string(key) : element + "." + std::string(key)};
  }
  JsonPath index(std::size_t i) const { return {file, element + "[" + std::to_string(i) + "]"}; }
  Error error(std::string message, ErrorKind kind = ErrorKind::malformed) const {
    return Error{file != nullptr ? *file : std::string(), element, std::move(message), kind};
  }
};

// Deepest nesting of arrays and objects accepted in any JSON document we parse. glTF needs
// about 8 levels; the limit keeps recursive consumers (tinygltf's value conversion, copies of
// nlohmann values) far from the end of the stack on hostile input like 10^6 nested '['.
inline constexpr std::size_t kMaxJsonDepth = 128;

// The deepest nesting of '[' and '{' in JSON text (strings and escapes are skipped properly).
// A linear scan that allocates nothing; it does not validate the syntax.
std::size_t json_nesting_depth(std::span<const std::uint8_t> text);

// Parses JSON text after checking its depth against kMaxJsonDepth. Syntax errors carry the
// parser's line/column message; an object with a key twice is an Error naming the member
// ("duplicate key 'density'" at volumes[1].density) unless allow_duplicate_keys (then the last
// value counts, nlohmann's way). Never throws.
Result<Json> parse_json(std::span<const std::uint8_t> text, const JsonPath& where, bool allow_duplicate_keys = false);

// "an object", "a string", "a number", ... for messages.
std::string describe_kind(const Json& value);

// The member `key` of an object, or nullptr (also for non-objects).
const Json* find_member(const Json& object, std::string_view key);

Result<double> read_number(const Json& value, const JsonPath& where);       // finite
Result<float> read_float(const Json& value, const JsonPath& where);         // finite, fits a float
Result<std::uint64_t> read_uint(const Json& value, const JsonPath& where);  // integer >= 0
Result<std::int64_t> read_int(const Json& value, const JsonPath& where);    // integer
// true/false; with allow_01 also the integers 0 and 1 (what an int custom property gives).
Result<bool> read_bool(const Json& value, const JsonPath& where, bool allow_01 = false);
Result<std::string> read_string(const Json& value, const JsonPath& where);
// An array of exactly n finite numbers that fit in a float.
Result<std::vector<float>> read_float_array(const Json& value, std::size_t n, const JsonPath& where);
Result<Vec3> read_vec3(const Json& value, const JsonPath& where);
// A number (used for all three axes) or an array of three numbers.
Result<Vec3> read_scalar_or_vec3(const Json& value, const JsonPath& where);

}  // namespace probekit::scene::detail
