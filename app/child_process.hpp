#pragma once
// Child processes of the talus executable (a sweep's tasks and their runs):
// started with their output appended to a log file, waited for, and sent
// the signals their parent receives.
#include <sys/types.h>

#include <string>
#include <vector>

namespace talus::app {

// The path of the running talus executable.
std::string own_executable();
// This machine's host name (where a sweep's running state says a run runs).
std::string host_name();

// Starts `arguments` (arguments[0] the program) with standard output and
// error appended to `log` (created if missing). Returns the pid; throws
// std::runtime_error naming the program if it cannot start.
pid_t start_child(const std::vector<std::string>& arguments, const std::string& log);

// How a child ended: its exit code, or 128 + the signal that killed it.
struct ChildEnd {
  int code = 0;
  int signal = 0;  // 0: it exited
};
// Blocks until `pid` ends.
ChildEnd wait_child(pid_t pid);
// The end of a child that has ended, without blocking; false while it runs.
bool poll_child(pid_t pid, ChildEnd& end);

// The shell form of a command line, each argument quoted where it needs it.
std::string command_line(const std::vector<std::string>& arguments);

}  // namespace talus::app
