// The master's scheduler: one ZeroMQ ROUTER socket in one poll loop (the ZeroMQ guide's Paranoid
// Pirate queue, with leases as in beanstalkd):
//   poll -> ZAP requests (with CURVE keys: master/zap_handler.h) -> worker messages (hello,
//   results, heartbeats, drain) -> dispatch work -> heartbeats -> purge silent workers and
//   expired leases -> commit -> progress line.
// A run has its next evaluation in flight and, when slots would otherwise idle, children predicted
// after it (speculation: master/run_queue.h, master/run_pipeline.h, docs/speculation.md); results
// are applied in each run's order, so the lineage is the same for any speculation. A dispatched
// evaluation is leased to a worker; when the worker goes silent or the lease expires the
// evaluation goes back to the queue, and a late result for it is ignored. Each worker is kept
// `prefetch` items ahead of its capacity so that it never waits on the network between
// evaluations. Every result is checked against the result rules (common/result_rules.h) and, as
// scheduler.verify says, confirmed by a second worker before it is applied (master/verification.h);
// a worker that keeps breaking the rules or disagrees with an agreed answer is cut off
// (master/worker_conduct.h, master/worker_pool.h, docs/verification.md).

#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "campaign/campaign_config.h"
#include "campaign/hill_climber.h"
#include "common/status.h"
#include "proto/curve_keys.h"
#include "store/store.h"

namespace chainlab {

class MetricsSink;  // master/metrics.h

struct MasterOptions {
  std::string bind = "tcp://127.0.0.1:5555";
  int heartbeat_ms = 1000;         // to each worker when nothing else was sent for this long
  int worker_timeout_ms = 10000;   // a worker silent this long is gone: its leases are requeued
  int prefetch = 2;                // items kept queued at a worker beyond its capacity
  double lease_base_seconds = 60;  // a lease expires after base + per_step * steps
  double lease_per_step_seconds = 0.01;
  double commit_interval_seconds = 0.5;
  double progress_interval_seconds = 2.0;
  bool progress = true;                // print the progress line on stderr
  bool allow_null_evaluators = false;  // accept `chainlab worker --null` (benchmarks)
  int max_batch = 64;                  // items per request message
  std::optional<int> speculation;      // overrides the config's scheduler.speculation (1, K, kSpeculationAuto)
  std::optional<VerifyPolicy> verify;  // overrides the config's scheduler.verify
  std::optional<int> confirm_machines;  // overrides the config's scheduler.confirm_machines (1, 2, kConfirmMachinesAuto)

  std::optional<CurveServerKeys> curve;  // CurveZMQ (docs/security.md); unset: plaintext (the caller
                                         // restricts it to loopback)
  MetricsSink* metrics = nullptr;        // given a snapshot every metrics_interval_seconds (master/metrics.h); must
                                         // outlive RunMaster
  double metrics_interval_seconds = 1.0;
};

struct MasterSummary {
  bool complete = false;                                         // every run is done
  std::int64_t evaluations = 0;                                  // results applied in this session
  std::int64_t speculative_applied = 0, speculative_wasted = 0;  // in this session
  double wall_seconds = 0;
};

// Runs the campaign until every run is done or *stop becomes true. `on_bound` is called once with
// the endpoint actually bound (useful with tcp://127.0.0.1:*). On return everything is committed.
// A worker whose Hello names another model or numerics fingerprint than `fingerprints` (the
// campaign's, as recorded at its creation) is refused at the door with its own reject code.
Result<MasterSummary> RunMaster(const CampaignConfig& config, const CampaignFingerprints& fingerprints, Store& store,
                                std::vector<RunState> runs, const MasterOptions& options, const std::atomic<bool>& stop,
                                const std::function<void(const std::string&)>& on_bound = {});

}  // namespace chainlab
