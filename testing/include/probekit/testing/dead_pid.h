// A process id that names no running process, for tests of the clean-up of what a killed run
// left behind (files and folders named after their process).
#pragma once

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

namespace probekit::testing {

// The id of a child that has exited and been reaped: dead until the system reuses it, which
// takes a full turn of the pid space.
inline long dead_pid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return static_cast<long>(child);
}

}  // namespace probekit::testing
