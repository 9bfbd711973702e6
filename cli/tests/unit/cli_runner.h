// Runs the real probekit program (PROBEKIT_CLI_PATH) with arguments and captures its exit code,
// standard output and standard error. No shell is involved, so arguments need no quoting.
#pragma once

#include <chrono>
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

// Number of lines in text (a final line without a newline counts).
inline int line_count(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n' ? 1 : 0;
  if (!text.empty() && text.back() != '\n') ++lines;
  return lines;
}

}  // namespace probekit::cli::test
