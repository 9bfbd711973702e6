// JSON parsing that refuses an object with the same key twice.
//
// nlohmann::json keeps the last of two equal keys without a word, so in a hand-edited file
// (a world, a light rig, a volume description) the first value would be ignored silently:
// {"density": 4, ..., "density": 40}. RFC 8259 leaves such objects to the reader; probekit's
// readers refuse them, naming the key and the object it sits in.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace probekit::io {

// Thrown by parse_json_unique_keys for a repeated key. element() is the path of the repeated
// member ("volumes[2].density", "density" at the top level); what() says "duplicate key
// 'density'".
class DuplicateJsonKey : public std::runtime_error {
 public:
  DuplicateJsonKey(std::string element, const std::string& key)
      : std::runtime_error("duplicate key '" + key + "'"), element_(std::move(element)) {}
  const std::string& element() const { return element_; }

 private:
  std::string element_;
};

// json::parse(text) that also throws DuplicateJsonKey at the second occurrence of a key in one
// object. Syntax errors are nlohmann's exceptions, as from json::parse. Linear in the text;
// keeps the keys of the objects being parsed (those open at once), nothing else.
nlohmann::json parse_json_unique_keys(std::string_view text);

}  // namespace probekit::io
