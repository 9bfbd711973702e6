// Ctrl-C, and the SIGTERM and SIGHUP that batch schedulers (Slurm, Kubernetes) and closing
// terminals send, for every command that writes: while a CancelSignalGuard lives, the first of
// these signals only raises a flag that the command polls between steps (it then stops, removes
// what it staged, writes nothing and exits kExitCancelled). The signal's default action is then
// back, so a second one ends the process at once (still without touching earlier outputs: files
// are only ever renamed into place complete). Guards nest: the inner one's flag is raised while
// it lives, the outer one's again after.
#pragma once

#include <signal.h>

#include <atomic>
#include <cstddef>
#include <iterator>
#include <string>

namespace probekit::cli {

class CancelSignalGuard {
 public:
  static constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
  // The flag is raised by a signal; it must outlive the guard.
  explicit CancelSignalGuard(std::atomic<bool>& flag);
  ~CancelSignalGuard();
  CancelSignalGuard(const CancelSignalGuard&) = delete;
  CancelSignalGuard& operator=(const CancelSignalGuard&) = delete;

 private:
  std::atomic<bool>* outer_ = nullptr;
  struct sigaction previous_[std::size(kSignals)] {};
};

// Says on stderr that `what` was cancelled and that nothing was written (`untouched` names the
// output left as it was); returns kExitCancelled.
int report_cancelled(const char* what, const std::string& untouched);

}  // namespace probekit::cli
