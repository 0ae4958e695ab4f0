// What the master's loop shows a monitoring stack (docs/metrics.md): a snapshot of plain numbers,
// filled in one place (Scheduler::PublishMetrics, master/scheduler_metrics.cc) every
// MasterOptions::metrics_interval_seconds and handed to a MetricsSink (`--metrics`:
// cli/metrics_endpoint.h serves it over HTTP in the Prometheus text format). The scheduler knows
// nothing of HTTP; the sink knows nothing of the scheduler.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "store/store.h"

namespace chainlab {

// The connected workers of one machine (master/worker_pool.h: the address a connection came from;
// "local" for the master's own).
struct MachineMetrics {
  std::string machine;
  int workers = 0;  // connected evaluators
  int slots = 0;    // their capacity, summed
};

struct MasterMetrics {
  double at_unix = 0;             // when the loop filled it (wall clock)
  std::string campaign;           // its name
  std::int64_t evaluations = 0;   // every run's evaluations applied, campaign-wide (runs.evaluations summed)
  std::int64_t applied = 0;       // results applied in this session
  double session_seconds = 0;     // since this session's loop started
  std::map<std::string, int> runs;  // runs by state, as runs.status records it ("initial", "child", "reevaluate", "done")
  std::vector<MachineMetrics> machines;  // by machine name
  int in_flight = 0;    // evaluations leased to workers now (master/lease_book.h)
  int queue_depth = 0;  // evaluations the runs wait on: not answered yet (being computed or waiting for a
                        // worker), and confirmations wanted
  int waiting = 0;      // evaluations no connected worker can confirm (the progress line's WAITING)
  std::string budget_unit;  // "steps" or "cpu_seconds"
  double budget_spent = 0;  // every run's spending, each at most its budget
  double budget_total = 0;  // every run's budget
  CommitStats commits;      // the store's (store/store.h)
};

// Where PublishMetrics hands each snapshot. Called from the master's loop: must not wait.
class MetricsSink {
 public:
  virtual ~MetricsSink() = default;
  virtual void Publish(const MasterMetrics& metrics) = 0;
};

}  // namespace chainlab
