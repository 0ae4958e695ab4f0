// SIGINT and SIGTERM as a flag: the one piece of process-wide state chainlab keeps, because a
// signal handler can reach nothing else. Long-running loops (master, worker) poll the flag and shut
// down cleanly.
#pragma once

#include <atomic>

namespace chainlab {

// Installs the handlers (again after a fork is fine) and returns the flag they set.
const std::atomic<bool>& InstallStopSignalHandlers();
// The flag, for code that did not install the handlers itself.
const std::atomic<bool>& StopRequested();

}  // namespace chainlab
