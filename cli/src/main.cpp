// probekit: the command-line program. It holds no algorithms; each subcommand is a thin layer over
// the libraries (see command_registry.h).
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <new>

#include "cli_args.h"
#include "command_registry.h"
#include "probekit/runtime/core/version.h"

namespace probekit::cli {

std::vector<RegisteredCommand>& registered_commands() {
  static std::vector<RegisteredCommand> commands;
  return commands;
}

CommandRegistration::CommandRegistration(int order, CommandSetup setup) {
  registered_commands().push_back({order, std::move(setup)});
}

}  // namespace probekit::cli

namespace {

// CLI11 messages can span lines; a usage error is one line.
std::string first_line(const std::string& text) {
  const auto end = text.find('\n');
  return end == std::string::npos ? text : text.substr(0, end);
}

// What an allocation failure, which has no file of its own, can still say: the command and the
// files its command line names ("out of memory in 'probekit sh render' (its files: a.exr, b.png)").
std::string out_of_memory_message(int argc, char** argv) {
  std::string command = "probekit";
  std::string files;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    std::error_code ec;
    if (!arg.empty() && arg[0] != '-' && std::filesystem::is_regular_file(arg, ec)) {
      files += (files.empty() ? "" : ", ") + arg;
    } else if (i <= 2 && !arg.empty() && std::islower(static_cast<unsigned char>(arg[0]))) {
      command += " " + arg;  // the subcommand ("bake", "sh render")
    }
  }
  return "out of memory in '" + command + "'" + (files.empty() ? "" : " (its files: " + files + ")");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace probekit::cli;
  CLI::App app{"probekit: baked light probes and irradiance volumes for real-time rendering.", "probekit"};
  app.set_version_flag("--version", std::string("probekit ") + probekit::version_string());
  app.require_subcommand(1);
  app.fallthrough(false);
  app.footer(kExitCodeHelp);

  int exit_code = 0;
  auto& commands = registered_commands();
  std::stable_sort(commands.begin(), commands.end(),
                   [](const RegisteredCommand& a, const RegisteredCommand& b) { return a.order < b.order; });
  for (auto& command : commands) command.setup(app, exit_code);
  refuse_empty_values(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "probekit: usage: " << first_line(e.what()) << " (see probekit --help)\n";
    return kExitUsage;
  } catch (const UsageError& e) {
    std::cerr << "probekit: usage: " << first_line(e.what()) << " (see probekit --help)\n";
    return kExitUsage;
  } catch (const ToolError& e) {
    std::cerr << "probekit: error: " << e.what() << "\n";
    return exit_code_for(e.kind());
  } catch (const std::bad_alloc&) {
    try {
      std::cerr << "probekit: error: " << out_of_memory_message(argc, argv) << "\n";
    } catch (const std::bad_alloc&) {
      std::cerr << "probekit: error: out of memory\n";  // not even the message's few bytes
    }
    return kExitOutOfMemory;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "probekit: error: " << e.what() << "\n";
    return kExitIo;
  } catch (const std::exception& e) {
    std::cerr << "probekit: error: " << e.what() << "\n";
    return kExitDataError;
  }
  return exit_code;
}
