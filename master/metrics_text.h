// The master's metrics as a monitoring stack reads them (docs/metrics.md): the Prometheus text
// format (version 0.0.4) of a MasterMetrics snapshot and of what the database records of
// verification, the health verdict of /healthz, and the evaluations' rate over the last minute.
// Pure: the snapshots and the time are passed in.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <utility>

#include "master/metrics.h"

namespace chainlab {

// What the workers table records of verification (Store::WorkerTotals, the numbers of `chainlab
// status --json`'s "verification"), read at each scrape.
struct RecordedVerification {
  std::int64_t confirmed = 0;       // results confirmed by another machine (per worker whose answer agreed)
  std::int64_t self_confirmed = 0;  // confirmed by one machine only
  std::int64_t disputed = 0;        // answers that disagreed with the agreed one, or with each other
  std::int64_t cut_off = 0;         // workers cut off now
};

// A snapshot older than this, or a last successful commit older than this, is an unhealthy master:
// the loop turns many times a second and commits every half second (MasterOptions).
inline constexpr double kHealthStaleSeconds = 10.0;

struct Health {
  bool healthy = false;
  std::string reason;  // one line: what is fine, or what is not
};

// Healthy while the loop published a snapshot within kHealthStaleSeconds of `now_unix` and the
// store committed within as long. `latest` null: no snapshot yet.
Health HealthOf(const MasterMetrics* latest, double now_unix);

// The evaluations applied per second over the last `window_seconds` of snapshots.
class EvaluationRate {
 public:
  explicit EvaluationRate(double window_seconds = 60) : window_(window_seconds) {}
  // Adds a snapshot's (time, campaign-wide evaluations).
  void Add(double at_unix, std::int64_t evaluations);
  // Per second between the oldest and the newest sample of the window; 0 with fewer than two.
  double PerSecond() const;

 private:
  double window_;
  std::deque<std::pair<double, std::int64_t>> samples_;
};

// The /metrics body: every metric with its HELP and TYPE lines, the snapshot's and the recorded
// verification's, `per_second` as chainlab_evaluations_per_second, and the health as
// chainlab_healthy. `version`: chainlab's.
std::string FormatPrometheus(const MasterMetrics& m, const RecordedVerification& recorded, double per_second,
                             const Health& health, const std::string& version);

}  // namespace chainlab
