// The JSON of the dashboard's campaign endpoints (docs/dashboard.md), made from the typed rows
// store/campaign_reader.h reads: what a person sees of a campaign, with the derived figures (the
// evaluation rate over the last minute, the ETA, which workers are connected).
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "campaign/campaign_config.h"
#include "store/campaign_reader.h"
#include "store/fig4.h"
#include "store/progress_rate.h"  // the windows and thresholds (kRateWindowSeconds, ...)

namespace chainlab {

// /api/campaign: name, seed, config, its variants (variant, name, settings), runs active/done,
// evaluations, the evaluation rate over the last minute (snapshot read with kRateWindowSeconds), the
// workers seen (host, slots, last seen), budget spent and ETA; layout_version (one more after each
// growth the dashboard saw). The config's numbers are the snapshot's layout's. `now`: Unix time.
nlohmann::json CampaignJson(const CampaignSnapshot& snapshot, double now);
// /api/runs: every run's current state (with its variant and target_cm).
nlohmann::json RunsJson(const std::vector<RunRecord>& runs);
// /api/runs/ID: one run, its Fig. 3a curve, scaffold events and successes.
nlohmann::json RunJson(const RunDetail& run);
// /api/fig4: Fig. 4's table per variant: regimes[g].trials holds one entry per trial and variant
// (the trials by initial distance, whatever the config's order: TrialOrder; then variant), each with
// its `trial` (0-based position in the config), `variant` and `initial_distance`; `variants` names them.
nlohmann::json Fig4Json(const Fig4ByVariant& figures);

}  // namespace chainlab
