// What a campaign snapshot (store/campaign_reader.h) says of the master's pace, for every reader of
// it (the dashboard's /api/campaign, `chainlab status`): the windows and thresholds, whether the
// master is running, and the rate over the snapshot's window of master_progress rows. Pure functions.
#pragma once

#include <optional>

#include "store/campaign_reader.h"

namespace chainlab {

// Workers whose last-seen time is this recent count as connected (the master refreshes it every 5 s).
inline constexpr double kWorkerRecentSeconds = 30.0;
// The window of the campaign's evaluation rate (read a snapshot with it: Snapshot(kRateWindowSeconds)).
inline constexpr double kRateWindowSeconds = 60.0;
// A master that wrote no progress row for this long is taken as not running.
inline constexpr double kMasterIdleSeconds = 20.0;

struct ProgressRate {
  double evaluations_per_second = 0;
  double budget_per_second = 0;  // in the campaign's budget unit (simulated steps or CPU seconds)
  double window_seconds = 0;     // the time the two rows span
  double as_of = 0;              // Unix time of the newer row
};

// The rate between the snapshot's window row and its newest row, in the budget unit of the layout it
// was read under; none unless both rows exist and span time.
std::optional<ProgressRate> RateOf(const CampaignSnapshot& snapshot);

// Whether the master wrote a progress row within kMasterIdleSeconds of Unix time `now`.
bool MasterRunning(const CampaignSnapshot& snapshot, double now);

}  // namespace chainlab
