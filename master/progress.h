// The master's progress line, a line of its log (every 2 s unless -q: stderr, and the --log-file),
// as a pure function of what the scheduler counted, e.g.
//   [master] runs: 1 active, 0 done | 8124 evaluations (40.1/s) | 1 workers, 2 slots | budget 41.2% |
//   ETA 4 min 51 s | speculation 2: 93% useful
#pragma once

#include <cstdint>
#include <string>

#include "common/logging.h"

namespace chainlab {

struct ProgressSnapshot {
  int active_runs = 0, done_runs = 0;
  std::int64_t applied = 0;    // results applied in this session
  double elapsed_seconds = 0;  // since the session started
  int workers = 0, slots = 0;
  double budget_share = 0;    // of the whole campaign's budget, 0..1
  double eta_seconds = -1;    // < 0: unknown
  int speculation_limit = 1;  // evaluations in flight per run now (1: no speculation)
  std::int64_t speculative_applied = 0, speculative_wasted = 0;  // in this session
  std::int64_t cut_off = 0, disagreements = 0;                   // workers cut off, in this session
  std::int64_t confirmed = 0, self_confirmed = 0;                // results applied confirmed by two machines, by one
  std::string waiting;  // what runs wait for and since when (Scheduler::Waiting), "" if nothing waits
};

// The line, without a trailing newline. The speculation part appears once anything was evaluated
// ahead: "useful" is the share of speculative evaluations that were applied; the confirmation part
// once a result was confirmed ("confirmed by 2 machines: N", and "self-confirmed (one machine): M"
// for the results a lone machine confirmed itself); the workers part once a worker was cut off. While something waits, the ETA gives way to "WAITING for ..." (the line's end):
// a run that cannot progress is never shown with an estimate.
std::string FormatProgressLine(const ProgressSnapshot& p);

// The same numbers as the fields of a structured log line (`--log-format json`): runs_active,
// runs_done, evaluations, evaluations_per_second, workers, slots, budget_share, eta_seconds (absent
// while unknown), speculation, speculative_applied, speculative_wasted, cut_off, disagreements,
// confirmed, self_confirmed, waiting (absent while nothing waits).
LogFields ProgressFields(const ProgressSnapshot& p);

// Logs the progress line with its fields (common/logging.h).
void LogProgress(const ProgressSnapshot& p);

}  // namespace chainlab
