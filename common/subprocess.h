// Child processes, started and stopped one way everywhere: `chainlab run`'s local workers, the
// worker supervisor's evaluator processes, the analysis scripts of `chainlab report`/`replay` and
// the dashboard's replays (`chainlab replay` children).
//   - A child dies with its parent (PR_SET_PDEATHSIG, SIGTERM), even one killed with SIGKILL; if
//     the parent is gone before that took effect the child exits at once.
//   - A program that cannot be executed is an error of the spawn (its errno comes back through a
//     close-on-exec pipe), not an exit status 127 found later.
//   - A child is stopped with SIGTERM, repeated each second (one sent between fork and exec is
//     lost), then SIGKILL after a grace period, and always reaped.
// Processes are only ever signalled by the PID these functions returned.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"

namespace chainlab {

// Starts the program at `path` (no PATH search) with `argv` (argv[0] is the name it sees) as a
// child that dies with this process. stdin, stdout and stderr are inherited. Errors: fork failed,
// or exec failed (naming the program and errno's text). REQUIRES: !argv.empty().
Result<pid_t> SpawnProgram(const std::string& path, const std::vector<std::string>& argv);

// As SpawnProgram, with the child's stdout and stderr written to the files `stdout_path` and
// `stderr_path` (created or truncated; an empty path inherits that stream). Errors also name a file
// the child could not open.
Result<pid_t> SpawnProgramWithOutput(const std::string& path, const std::vector<std::string>& argv,
                                     const std::string& stdout_path, const std::string& stderr_path);

// Forks a child that dies with this process and runs `body`, then exits with its return value
// (without exec: it inherits this process's memory, e.g. keys already read). Error if fork fails.
Result<pid_t> SpawnFunction(const std::function<int()>& body);

// How a child ended: its exit status, or 128 + the signal that killed it.
int ExitCodeOf(int wait_status);

// Waits for `pid` to end (retrying on EINTR) and returns ExitCodeOf its status.
Result<int> WaitChild(pid_t pid);

// Waits at most `timeout` for `pid` to end: its ExitCodeOf status, or nullopt if it is still
// running then (it is left running: StopChild it). Error if it is not a child of this process.
Result<std::optional<int>> WaitChildFor(pid_t pid, std::chrono::milliseconds timeout);

// Stops `pid`: SIGTERM at once and each second after, SIGKILL once `grace` has passed, then reaps
// it. Returns how it ended (killed: it needed the SIGKILL), or nullopt if it was not a child of
// this process (already reaped).
struct ChildEnd {
  int exit_code = 0;
  bool killed = false;
};
std::optional<ChildEnd> StopChild(pid_t pid, std::chrono::milliseconds grace = std::chrono::seconds(15));

}  // namespace chainlab
