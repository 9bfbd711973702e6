#include "cancel_signals.h"

#include <cstdio>
#include <string>

#include "command_registry.h"

namespace probekit::cli {
namespace {

std::atomic<bool>* g_cancel = nullptr;

extern "C" void on_cancel_signal(int sig) {
  if (g_cancel != nullptr) g_cancel->store(true);
  signal(sig, SIG_DFL);
}

}  // namespace

CancelSignalGuard::CancelSignalGuard(std::atomic<bool>& flag) {
  g_cancel = &flag;
  struct sigaction sa {};
  sa.sa_handler = &on_cancel_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  for (std::size_t i = 0; i < std::size(kSignals); ++i) sigaction(kSignals[i], &sa, &previous_[i]);
}

CancelSignalGuard::~CancelSignalGuard() {
  for (std::size_t i = 0; i < std::size(kSignals); ++i) sigaction(kSignals[i], &previous_[i], nullptr);
  g_cancel = nullptr;
}

int report_cancelled(const char* what, const std::string& untouched) {
  std::fprintf(stderr, "probekit: %s cancelled; nothing was written (%s untouched)\n", what, untouched.c_str());
  return kExitCancelled;
}

}  // namespace probekit::cli
