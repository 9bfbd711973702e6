// Error values for code that reads untrusted input.
//
// Two kinds of failure are kept apart (as meshoptimizer and cgltf do): a caller's programming
// mistake (wrong sizes, null pointers) is an assert; bad bytes in data are an Error returned in a
// Result. No exception leaves the runtime for bad data.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace probekit {

// What kind of failure an Error is, so a program can act on it without reading the message.
enum class ErrorKind {
  malformed,         // the bytes break the format's rules (bad magic, checksum, range, value)
  unsupported,       // well formed but outside what this version reads (version, section, feature)
  limit,             // over a size cap that guards memory and time (file size, counts, dimensions)
  io,                // the operating system failed to open, read, write or rename a file
  cancelled,         // the caller asked the operation to stop
  invalid_argument,  // a setting or option the caller passed is out of range
  out_of_memory,     // an allocation failed
  internal,          // a bug or an unexpected failure of a library underneath
};

// "malformed", "unsupported", ... and back; from_string returns nullopt for an unknown name.
constexpr std::string_view to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::malformed: return "malformed";
    case ErrorKind::unsupported: return "unsupported";
    case ErrorKind::limit: return "limit";
    case ErrorKind::io: return "io";
    case ErrorKind::cancelled: return "cancelled";
    case ErrorKind::invalid_argument: return "invalid_argument";
    case ErrorKind::out_of_memory: return "out_of_memory";
    case ErrorKind::internal: return "internal";
  }
  return "internal";
}
constexpr std::optional<ErrorKind> error_kind_from_string(std::string_view name) {
  for (ErrorKind k :
       {ErrorKind::malformed, ErrorKind::unsupported, ErrorKind::limit, ErrorKind::io, ErrorKind::cancelled,
        ErrorKind::invalid_argument, ErrorKind::out_of_memory, ErrorKind::internal}) {
    if (to_string(k) == name) return k;
  }
  return std::nullopt;
}

struct Error {
  std::string file;     // the file (or "<memory>") the data came from; may be empty
  std::string element;  // which part of it: a section, a field, an index; may be empty
  std::string message;  // what is wrong, in words a user can act on
  // Last, so that Error{file, element, message} still reads as bad data by default.
  ErrorKind kind = ErrorKind::malformed;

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
  Result(T value) : state_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : state_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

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

// A size for messages: "512 KiB", "12.3 MiB", "8.0 GiB".
inline std::string format_bytes(std::uint64_t bytes) {
  char text[32];
  const double b = static_cast<double>(bytes);
  if (bytes < (std::uint64_t{1} << 20)) {
    std::snprintf(text, sizeof text, "%.0f KiB", std::ceil(b / 1024.0));
  } else if (bytes < (std::uint64_t{1} << 30)) {
    std::snprintf(text, sizeof text, "%.1f MiB", b / 1048576.0);
  } else {
    std::snprintf(text, sizeof text, "%.1f GiB", b / 1073741824.0);
  }
  return text;
}

}  // namespace probekit
