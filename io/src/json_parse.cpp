// JSON parsing that refuses repeated keys (json_parse.h): nlohmann's parser callback sees every
// object start and end and every key, so the keys of each open object are kept in a set.
#include "probekit/io/json_parse.h"

#include <cstddef>
#include <unordered_set>
#include <vector>

namespace probekit::io {
namespace {

using json = nlohmann::json;

class KeyTracker {
 public:
  bool operator()(int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        element_starts();
        frames_.push_back(Frame{});
        break;
      case json::parse_event_t::array_start:
        element_starts();
        frames_.emplace_back();
        frames_.back().array = true;
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames_.empty()) frames_.pop_back();
        break;
      case json::parse_event_t::key: {
        Frame& f = frames_.back();
        f.key = parsed.get_ref<const std::string&>();
        if (!f.keys.insert(f.key).second) throw DuplicateJsonKey(path(), f.key);
        break;
      }
      case json::parse_event_t::value: element_starts(); break;
    }
    return true;
  }

 private:
  struct Frame {
    bool array = false;
    std::size_t count = 0;  // arrays: elements begun so far
    std::string key;        // objects: the member being read
    std::unordered_set<std::string> keys;
  };

  void element_starts() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().count;
  }

  // The path of the member being read in the innermost object.
  std::string path() const {
    std::string out;
    for (const Frame& f : frames_) {
      if (f.array) {
        out += "[" + std::to_string(f.count - 1) + "]";
      } else {
        if (!out.empty()) out += '.';
        out += f.key;
      }
    }
    return out;
  }

  std::vector<Frame> frames_;
};

}  // namespace

nlohmann::json parse_json_unique_keys(std::string_view text) {
  KeyTracker tracker;
  // The callback is copied into the parser: hand it a reference.
  return json::parse(text.begin(), text.end(), [&tracker](int depth, json::parse_event_t event, json& parsed) {
    return tracker(depth, event, parsed);
  });
}

}  // namespace probekit::io
