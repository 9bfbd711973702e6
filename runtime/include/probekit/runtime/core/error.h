// Error values for code that reads untrusted input.
//
// Two kinds of failure are kept apart (as meshoptimizer and cgltf do): a caller's programming
// mistake (wrong sizes, null pointers) is an assert; bad bytes in data are an Error returned in a
// Result. No exception leaves the runtime for bad data.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace probekit {

struct Error {
  std::string file;     // the file (or "<memory>") the data came from; may be empty
  std::string element;  // which part of it: a section, a field, an index; may be empty
  std::string message;  // what is wrong, in words a user can act on

  // "file: element: message", leaving out empty parts; what the CLI prints after "probekit: error: ".
  std::string to_string() const {
    std::string out;
    if (!file.empty()) out += file + ": ";
    if (!element.empty()) out += element + ": ";
    out += message;
    return out;
  }
};

// Either a value or an Error. A minimal stand-in for C++23 std::expected.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}            // NOLINT(google-explicit-constructor)
  Result(Error error) : state_(std::move(error)) {}        // NOLINT(google-explicit-constructor)

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { return std::get<0>(state_); }
  const T& value() const& { return std::get<0>(state_); }
  T&& value() && { return std::get<0>(std::move(state_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const { return std::get<1>(state_); }

 private:
  std::variant<T, Error> state_;
};

// Result for operations that produce nothing but can fail.
struct Ok {};
using Status = Result<Ok>;

}  // namespace probekit
