// SIGINT, SIGTERM and SIGHUP as flags: the one piece of process-wide state chainlab keeps, because a
// signal handler can reach nothing else. Long-running loops (master, worker) poll the stop flag and
// shut down cleanly.
//
// SIGHUP is logrotate's "reopen your log" where the process has a log file (SetHangUpReopensLog,
// which common/logging.h LogToFile calls): it is counted (HangUps; the file sink reopens at its next
// line) and passed on to the process ForwardHangUpTo names. Without a log file it stops the process as
// SIGTERM does (a terminal that closes: the master commits and exits 130).
#pragma once

#include <sys/types.h>

#include <atomic>

namespace chainlab {

// Installs the handlers (again after a fork is fine) and returns the stop flag they set.
const std::atomic<bool>& InstallStopSignalHandlers();
// The flag, for code that did not install the handlers itself.
const std::atomic<bool>& StopRequested();

// From now on SIGHUP is a request to reopen the log file, not a stop.
void SetHangUpReopensLog(bool reopens);
// How many SIGHUPs asked for a reopen so far.
unsigned HangUps();
// A SIGHUP that reopens is also sent to process `pid` (a child with a log file of its own: `run`'s
// local workers); 0: to none.
void ForwardHangUpTo(pid_t pid);

}  // namespace chainlab
