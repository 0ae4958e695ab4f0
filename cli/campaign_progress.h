// What `chainlab status` derives from a campaign snapshot (store/campaign_reader.h) for a person or
// a script: the budget spent, the evaluation rate over the last minute of the master's progress rows,
// the ETA, whether the master is running and when it was last heard of, and the connected workers per
// host. A pure function of the snapshot and the time: everything comes from the database, so it works
// beside a quiet (-q) master. The windows and thresholds, and the rate itself, are every
// snapshot reader's (store/progress_rate.h), the dashboard's too.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/campaign_reader.h"

namespace chainlab {

// The connected workers (seen within kWorkerRecentSeconds) of one host.
struct HostWorkers {
  std::string host;
  std::int64_t workers = 0, slots = 0;
  std::int64_t evaluations = 0;  // results accepted from them, over the whole campaign
};

struct CampaignProgress {
  std::int64_t runs = 0, done = 0, active = 0;  // active: not done
  double budget_total = 0, budget_used = 0;     // in the budget's unit, each run counted up to its budget
  double budget_share = 0;                      // budget_used / budget_total (0..1; 0 without runs)
  bool finished = false;                        // every run done
  // The master's newest progress row (none: no master ever ran under schema 3 or later).
  std::optional<double> last_progress_at;  // Unix time
  bool master_running = false;             // its newest row is at most kMasterIdleSeconds old
  // The rate over the last kRateWindowSeconds of progress rows: only while the master runs (a stopped
  // or finished campaign has no rate, never the last one it had) and once two rows span time.
  struct Rate {
    double evaluations_per_second = 0, budget_per_second = 0, window_seconds = 0;
  };
  std::optional<Rate> rate;
  std::optional<double> eta_seconds;  // budget left / budget rate, while running; 0 when finished
  std::vector<HostWorkers> hosts;     // by host name
  std::int64_t workers = 0, slots = 0;  // connected, over every host
};

// The progress of `snapshot` (read with kRateWindowSeconds) at Unix time `now`.
CampaignProgress ProgressOf(const CampaignSnapshot& snapshot, double now);

// The human lines of `chainlab status` for it at Unix time `now`, each ending in a newline, e.g.
//   budget 41.2% spent | 40.1 evaluations/s (last 1 min) | ETA 4 h 12 min
//   master: running (last progress record 3 s ago)
//   workers connected: 3 (6 slots): lab-a 2 (4 slots) lab-b 1 (2 slots)
// A finished campaign says "finished" and when the master's last progress record was (no rate); a
// stopped one says since when the master is not running (no rate, no ETA).
std::string FormatProgressLines(const CampaignProgress& progress, double now);

}  // namespace chainlab
