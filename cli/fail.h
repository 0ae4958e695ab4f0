// How a command reports an error: one error line of the log (stderr, and the --log-file),
// "chainlab COMMAND: error: MESSAGE", and the exit status of common/exit_codes.h it stands for.
#pragma once

#include <string_view>

#include "common/exit_codes.h"
#include "common/status.h"

namespace chainlab {

// The exit status for a command refused with `status` (not ok): kExitDamaged for a damaged
// database (Status::Code::kDataLoss), kExitUsage for everything else.
int ExitCodeFor(const Status& status);

// Logs the error line and returns kExitUsage.
int Fail(std::string_view command, std::string_view message);

// The same with `status`'s message, returning ExitCodeFor(status).
int Fail(std::string_view command, const Status& status);

// The error line of a command that failed after it started; returns kExitFailed.
int FailRunning(std::string_view command, std::string_view message);

}  // namespace chainlab
