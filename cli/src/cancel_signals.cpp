#include "cancel_signals.h"

#include <cstdio>
#include <string>

#include "command_registry.h"

namespace probekit::cli {
namespace {

// Read by the handler on any thread while a guard is made or ends elsewhere: atomic (lock free,
// so safe in a handler).
std::atomic<std::atomic<bool>*> g_cancel{nullptr};
static_assert(std::atomic<std::atomic<bool>*>::is_always_lock_free);

// SA_RESETHAND has restored the default action by the time this runs: a second signal of the
// same kind ends the process.
extern "C" void on_cancel_signal(int) {
  if (std::atomic<bool>* flag = g_cancel.load()) flag->store(true);
}

}  // namespace

CancelSignalGuard::CancelSignalGuard(std::atomic<bool>& flag) : outer_(g_cancel.exchange(&flag)) {
  struct sigaction sa {};
  sa.sa_handler = &on_cancel_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = static_cast<int>(SA_RESTART | SA_RESETHAND);  // reads and writes go on; a second signal: default
  for (std::size_t i = 0; i < std::size(kSignals); ++i) sigaction(kSignals[i], &sa, &previous_[i]);
}

CancelSignalGuard::~CancelSignalGuard() {
  for (std::size_t i = 0; i < std::size(kSignals); ++i) sigaction(kSignals[i], &previous_[i], nullptr);
  g_cancel.store(outer_);
}

int report_cancelled(const char* what, const std::string& untouched) {
  std::fprintf(stderr, "probekit: %s cancelled; nothing was written (%s untouched)\n", what, untouched.c_str());
  return kExitCancelled;
}

}  // namespace probekit::cli
