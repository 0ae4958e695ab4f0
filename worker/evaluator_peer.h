// One evaluator process of `chainlab worker`: a DEALER peer of the master that evaluates the items
// it is sent, one at a time, and sends each result back. It holds no campaign state: everything an
// evaluation needs comes in the item. Modelled on the ZeroMQ guide's Paranoid Pirate worker: a
// liveness deadline, reconnection with exponential back-off, LINGER 0, the socket rebuilt after
// each failure.
#pragma once

#include <atomic>
#include <optional>
#include <string>

#include "common/exit_codes.h"
#include "proto/curve_keys.h"

namespace chainlab {

struct EvaluatorOptions {
  std::string endpoint;           // tcp://HOST:PORT of the master
  std::string worker_id;          // stable name for the master's records, e.g. "host:pid"
  std::string group;              // the `chainlab worker` that started it ("host:pid"), or ""
  bool null_evaluator = false;    // answer instantly with synthetic results (benchmarks)
  int capacity = 1;               // evaluations it holds at once: 1, more only for a null evaluator
  int heartbeat_ms = 1000;        // send a heartbeat when idle this long
  int master_timeout_ms = 10000;  // master silent this long: reconnect
  int backoff_initial_ms = 250;   // first reconnection delay, doubled up to backoff_max_ms
  int backoff_max_ms = 8000;
  std::optional<CurveClientKeys> curve;  // CurveZMQ (docs/security.md); unset: plaintext
  bool exit_when_complete = false;       // a Shutdown saying the campaign is complete ends it (kEvaluatorDone)
  long give_up_after_ms = 0;             // > 0: no message from a master for this long ends it (kEvaluatorGaveUp)
};

// Exit codes of RunEvaluator (and of the evaluator process, read by its supervisor): those of
// `chainlab worker` (common/exit_codes.h) where they mean the same, and kEvaluatorDone, which never
// leaves the supervisor.
inline constexpr int kEvaluatorStopped = kExitOk;            // asked to stop (SIGTERM) and did
inline constexpr int kEvaluatorRefused = kExitWorkerRefused;  // the master refused this worker for good (fingerprint, version, key)
inline constexpr int kEvaluatorFailed = kExitWorkerFailed;   // could not start (ODE not usable, bad endpoint)
inline constexpr int kEvaluatorGaveUp = kExitWorkerGaveUp;   // give_up_after_ms passed with no word from a master
inline constexpr int kEvaluatorDone = 10;  // with exit_when_complete: the master said the campaign is complete

// Runs until *stop becomes true (checked between evaluations and at least every heartbeat), the
// master refuses the worker (a fatal Reject, or its ZAP handler refusing this worker's CURVE key),
// or, with give_up_after_ms, no master sent anything for that long (from the start, or since the
// last message of any master: a welcome, a heartbeat, work), reconnections included.
// A handshake that fails otherwise (no keys against a CURVE master, a wrong server key) is logged
// and retried like an absent master. On stop: finishes the evaluation in hand, sends its result, tells the
// master it is leaving (Drain), and returns.
int RunEvaluator(const EvaluatorOptions& options, const std::atomic<bool>& stop);

}  // namespace chainlab
