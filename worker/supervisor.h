// `chainlab worker`'s supervisor: N evaluator processes (worker/evaluator_peer.h), each forked from
// this one (so they inherit keys already read) and dying with it. An evaluator that dies is
// restarted, with back-off if it keeps dying; one refused by the master (exit kEvaluatorRefused)
// or unable to start (kEvaluatorFailed) is not, nor one that ended because the campaign is complete
// (kEvaluatorDone, with exit_when_complete). SIGTERM or SIGINT is passed on to every evaluator,
// which finishes the evaluation in hand and leaves; then Supervise returns.
#pragma once

#include <optional>
#include <string>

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
};

// Runs the evaluators until a stop signal (common/stop_signal.h) or until none is left. Returns
// kEvaluatorRefused if the master refused any of them, else 0.
int Supervise(const SupervisorOptions& options);

}  // namespace chainlab
