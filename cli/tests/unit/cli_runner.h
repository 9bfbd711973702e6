// Runs the real probekit program (PROBEKIT_CLI_PATH) with arguments and captures its exit code,
// standard output and standard error. No shell is involved, so arguments need no quoting.
#pragma once

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "probekit/testing/shared_data.h"

extern char** environ;

namespace probekit::cli::test {

struct RunResult {
  int exit_code = -1;  // -1 when the program did not exit normally (a crash shows as -1)
  std::string out;
  std::string err;
  bool timed_out = false;  // run_probekit_within: killed at the time limit
  long max_rss_kib = -1;   // run_probekit_within: the program's peak resident memory
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Starts probekit without waiting for it, its standard output and error going to the two files;
// -1 when it could not be started.
inline pid_t spawn_probekit(const std::vector<std::string>& args, const std::string& out_path,
                            const std::string& err_path) {
  std::vector<std::string> storage = {PROBEKIT_CLI_PATH};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  if (posix_spawn(&pid, PROBEKIT_CLI_PATH, &actions, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

inline RunResult run_probekit(const std::vector<std::string>& args) {
  probekit::testing::ScratchDir dir("probekit-cli-run");
  const std::string out_path = (dir / "stdout").string();
  const std::string err_path = (dir / "stderr").string();
  RunResult result;
  if (const pid_t pid = spawn_probekit(args, out_path, err_path); pid > 0) {
    int status = 0;
    if (waitpid(pid, &status, 0) == pid && WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  }
  result.out = slurp(out_path);
  result.err = slurp(err_path);
  return result;
}

// run_probekit with a time limit, for cases that used to hang (a FIFO given as an input): past
// `limit` the program is killed (SIGKILL) and the result says timed_out, so that a regression
// fails the test instead of stopping the suite.
inline RunResult run_probekit_within(const std::vector<std::string>& args, std::chrono::milliseconds limit) {
  probekit::testing::ScratchDir dir("probekit-cli-run");
  const std::string out_path = (dir / "stdout").string();
  const std::string err_path = (dir / "stderr").string();
  RunResult result;
  const pid_t pid = spawn_probekit(args, out_path, err_path);
  if (pid <= 0) return result;
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  pid_t done = 0;
  struct rusage usage {};
  while ((done = wait4(pid, &status, WNOHANG, &usage)) == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (done == 0) {
    result.timed_out = true;
    kill(pid, SIGKILL);
    wait4(pid, &status, 0, &usage);
  } else if (done == pid && WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  }
  result.max_rss_kib = usage.ru_maxrss;  // Linux reports KiB
  result.out = slurp(out_path);
  result.err = slurp(err_path);
  return result;
}

// Runs any program (argv[0] searched on PATH when it has no slash) with the environment changed
// by env_changes: "VAR=value" sets VAR, a bare "VAR" removes it. The child leads a process group
// of its own; past `limit` the whole group is killed (SIGKILL), so that a wrapper such as
// xvfb-run does not leave its server behind, and the result says timed_out. exit_code is -1
// when the program could not be started or did not exit normally.
inline RunResult run_program(const std::vector<std::string>& args, const std::vector<std::string>& env_changes,
                             std::chrono::milliseconds limit) {
  probekit::testing::ScratchDir dir("probekit-cli-run");
  const std::string out_path = (dir / "stdout").string();
  const std::string err_path = (dir / "stderr").string();
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    const std::string name = entry.substr(0, entry.find('='));
    bool changed = false;
    for (const std::string& c : env_changes) changed = changed || c.substr(0, c.find('=')) == name;
    if (!changed) env.push_back(entry);
  }
  for (const std::string& c : env_changes) {
    if (c.find('=') != std::string::npos) env.push_back(c);
  }
  std::vector<std::string> storage = args;
  std::vector<char*> argv, envp;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  pid_t pid = -1;
  const int spawned = posix_spawnp(&pid, argv[0], &actions, &attr, argv.data(), envp.data());
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&actions);
  RunResult result;
  if (spawned != 0) {
    result.err = "could not start " + args[0];
    return result;
  }
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  pid_t done = 0;
  while ((done = waitpid(pid, &status, WNOHANG)) == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (done == 0) {
    result.timed_out = true;
    kill(-pid, SIGKILL);
    waitpid(pid, &status, 0);
  } else if (done == pid && WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  }
  result.out = slurp(out_path);
  result.err = slurp(err_path);
  return result;
}

// Whether a program of that name is an executable file in a folder of PATH.
inline bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::string folders = path;
  for (std::size_t start = 0; start <= folders.size();) {
    std::size_t end = folders.find(':', start);
    if (end == std::string::npos) end = folders.size();
    const std::string folder = folders.substr(start, end - start);
    const std::string candidate = (folder.empty() ? std::string(".") : folder) + "/" + program;
    if (access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate)) return true;
    start = end + 1;
  }
  return false;
}

// Number of lines in text (a final line without a newline counts).
inline int line_count(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n' ? 1 : 0;
  if (!text.empty() && text.back() != '\n') ++lines;
  return lines;
}

// Starts probekit, waits until `ready` exists (a lock file a command creates just before it
// installs its signal handler) and a little longer, sends `signal`, and waits for the end.
// Returns the exit code, or -1 when the program was killed by the signal instead of stopping.
inline int signal_probekit_once(const std::vector<std::string>& args, const std::filesystem::path& ready, int signal,
                                const std::filesystem::path& log_dir, std::string* err = nullptr) {
  const std::string out_path = (log_dir / "signal.stdout").string(), err_path = (log_dir / "signal.stderr").string();
  const pid_t pid = spawn_probekit(args, out_path, err_path);
  if (pid <= 0) return -2;
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  while (!std::filesystem::exists(ready, ec) && std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  kill(pid, signal);
  int status = 0;
  waitpid(pid, &status, 0);
  if (err != nullptr) *err = slurp(err_path);
  std::filesystem::remove(out_path, ec);
  std::filesystem::remove(err_path, ec);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace probekit::cli::test
