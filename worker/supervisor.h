// `chainlab worker`'s supervisor: N evaluator processes (worker/evaluator_peer.h), each forked from
// this one (so they inherit keys already read) and dying with it. An evaluator that dies is
// restarted, with back-off if it keeps dying; one refused by the master (exit kEvaluatorRefused),
// unable to start (kEvaluatorFailed) or that gave up (kEvaluatorGaveUp) is not, nor one that ended
// because the campaign is complete (kEvaluatorDone, with exit_when_complete). SIGTERM or SIGINT is
// passed on to every evaluator, which finishes the evaluation in hand and leaves; then Supervise
// returns. A SIGHUP that reopens the log file (common/stop_signal.h) is passed on too.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "proto/curve_keys.h"

namespace chainlab {

struct SupervisorOptions {
  std::string endpoint;         // the master's tcp://HOST:PORT
  int processes = 1;            // evaluator processes; >= 1
  bool null_evaluator = false;  // synthetic results (benchmarks only)
  int null_capacity = 1;        // slots each null evaluator announces (to stand in for many cores)
  int heartbeat_ms = 1000;
  int master_timeout_ms = 10000;
  std::optional<CurveClientKeys> curve;  // unset: plaintext
  bool exit_when_complete = false;       // evaluators end when the master says the campaign is complete
  long give_up_after_ms = 0;             // > 0: evaluators end when no master answered for this long
};

// How the evaluators ended, as `chainlab worker`'s exit status (common/exit_codes.h): 0 after a stop
// signal or when none ended otherwise than kEvaluatorDone and kEvaluatorStopped; else the first of
// kExitWorkerRefused (any was refused), kExitWorkerFailed (any could not start) and kExitWorkerGaveUp
// (any gave up). Pure: `ended` is each evaluator's last exit code.
int SupervisorExitCode(const std::vector<int>& ended, bool stopped_by_signal);

// Runs the evaluators until a stop signal (common/stop_signal.h) or until none is left, and
// returns SupervisorExitCode of how they ended, after logging why when it is not 0.
int Supervise(const SupervisorOptions& options);

}  // namespace chainlab
