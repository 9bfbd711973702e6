// How subcommands join the probekit program.
//
// Each cmd_*.cpp file defines a static CommandRegistration whose setup function adds its
// subcommand(s) to the CLI11 app and binds their handlers. main() runs setup for all of them,
// parses, and runs the handler of the chosen subcommand. Handlers throw ToolError for failures
// (printed as "probekit: error: <file>: <reason>", exit 1) and UsageError for bad arguments that
// CLI11 cannot see (printed as a one-line usage message, exit 2).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "probekit/runtime/core/error.h"

namespace probekit::cli {

// A failure while doing the work (bad file, failed write): exit 1.
class ToolError : public std::runtime_error {
 public:
  explicit ToolError(const std::string& message) : std::runtime_error(message) {}
  ToolError(const std::string& file, const std::string& reason)
      : std::runtime_error(file.empty() ? reason : file + ": " + reason) {}
  explicit ToolError(const probekit::Error& error) : std::runtime_error(error.to_string()) {}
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

// Unwraps a Result or throws ToolError with its message.
template <class T>
T value_or_throw(probekit::Result<T> result) {
  if (!result.ok()) throw ToolError(result.error());
  return std::move(result).value();
}

}  // namespace probekit::cli
