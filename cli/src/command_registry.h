// How subcommands join the probekit program.
//
// Each cmd_*.cpp file defines a static CommandRegistration whose setup function adds its
// subcommand(s) to the CLI11 app and binds their handlers. main() runs setup for all of them,
// parses, and runs the handler of the chosen subcommand. Handlers throw ToolError for failures
// (printed as "probekit: error: <file>: <reason>", exit code by its kind: exit_code_for) and
// UsageError for bad arguments that CLI11 cannot see (printed as a one-line usage message, exit 2).
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "probekit/runtime/core/error.h"

namespace probekit::cli {

// The program's exit codes (the table in docs/conventions.md and in --help), so that a build
// server can tell bad data from a failing disk, an interrupted run or a bug.
inline constexpr int kExitDataError = 1;    // malformed, unsupported or over a limit: fix the input
inline constexpr int kExitUsage = 2;        // bad command line or setting (also invalid_argument)
inline constexpr int kExitIo = 3;           // the operating system failed to open, read, write or rename
inline constexpr int kExitOutOfMemory = 4;  // an allocation failed: retry with more memory
inline constexpr int kExitInternal = 5;     // a bug or a failure of a library underneath: report it
inline constexpr int kExitCancelled = 130;  // stopped by Ctrl-C (128 + SIGINT, as shells report it)

constexpr int exit_code_for(probekit::ErrorKind kind) {
  switch (kind) {
    case probekit::ErrorKind::malformed:
    case probekit::ErrorKind::unsupported:
    case probekit::ErrorKind::limit: return kExitDataError;
    case probekit::ErrorKind::invalid_argument: return kExitUsage;
    case probekit::ErrorKind::io: return kExitIo;
    case probekit::ErrorKind::out_of_memory: return kExitOutOfMemory;
    case probekit::ErrorKind::internal: return kExitInternal;
    case probekit::ErrorKind::cancelled: return kExitCancelled;
  }
  return kExitInternal;
}

// The exit-code table as --help prints it.
inline constexpr const char* kExitCodeHelp =
    "Exit codes:\n"
    "  0    success\n"
    "  1    bad input data (malformed, unsupported or over a size limit); also a failed check\n"
    "  2    usage: a bad command line or setting\n"
    "  3    i/o: a file could not be opened, read, written or renamed\n"
    "  4    out of memory\n"
    "  5    internal error (a bug or a failing library): please report it\n"
    "  130  cancelled (Ctrl-C)";

// A failure while doing the work (bad file, failed write); its kind picks the exit code.
class ToolError : public std::runtime_error {
 public:
  explicit ToolError(const std::string& message, probekit::ErrorKind kind = probekit::ErrorKind::malformed)
      : std::runtime_error(message), kind_(kind) {}
  ToolError(const std::string& file, const std::string& reason,
            probekit::ErrorKind kind = probekit::ErrorKind::malformed)
      : std::runtime_error(file.empty() ? reason : file + ": " + reason), kind_(kind) {}
  explicit ToolError(const probekit::Error& error) : std::runtime_error(error.to_string()), kind_(error.kind) {}

  probekit::ErrorKind kind() const { return kind_; }

 private:
  probekit::ErrorKind kind_;
};

// Arguments that parse but do not make sense together: exit 2.
class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& message) : std::runtime_error(message) {}
};

// Adds one group of subcommands to the app. The handler bound with CLI11's callback() runs after
// a successful parse; it returns the exit code (0 on success).
using CommandSetup = std::function<void(CLI::App& app, int& exit_code)>;

struct CommandRegistration {
  CommandRegistration(int order, CommandSetup setup);
};

struct RegisteredCommand {
  int order;  // position in --help (lower first)
  CommandSetup setup;
};

std::vector<RegisteredCommand>& registered_commands();

// Unwraps a Result or throws ToolError with its message and kind.
template <class T>
T value_or_throw(probekit::Result<T> result) {
  if (!result.ok()) throw ToolError(result.error());
  return std::move(result).value();
}

}  // namespace probekit::cli
