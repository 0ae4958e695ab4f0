// Growing a campaign (docs/config.md, "Growing a campaign"): what may change in an existing
// campaign's config so that the grown campaign is exactly the one that would have been created with
// the new numbers. Only four things may grow: a steps budget (`budget.per_run`, larger),
// `campaign.runs_per_trial` (larger), the trials (`campaign.initial_distances`: more distances,
// appended after the campaign's own, none already there) and the variants (more, appended after the
// campaign's own; a campaign without variants may name its one as a first variant that sets nothing).
// A run's draws come from its place (common/run_seeds.h), so adding runs changes no existing run; a run done by its
// budget continues from the phase it stopped in (RunState::resume_phase). Everything else would
// change recorded lineages and is refused.
#pragma once

#include <string>
#include <vector>

#include "campaign/campaign_config.h"
#include "common/status.h"

namespace chainlab {

// One changed field, as the config's TOML names it (e.g. "budget.per_run") and renders its values.
struct ConfigChange {
  std::string field;
  std::string old_value;
  std::string new_value;
};

// The changes from `current` to `grown` (its [scheduler] settings ignored: they change no lineage);
// added variants are one change, field "variants", the variants' names before and after. An error
// naming the field, its two values and why, for the first change that is not a growth: any field but
// the four above, a smaller or equal value of those, a trial inserted, moved, changed or repeated, a budget in CPU seconds (never exact), a
// variant changed, removed or inserted, or no change at all.
Result<std::vector<ConfigChange>> GrowthChanges(const CampaignConfig& current, const CampaignConfig& grown);

// The id that run `old_id` of `current` has in `grown` (the same regimes; at least as many trials,
// the campaign's own first; at least as many variants and runs per trial): ids stay dense, regime then trial then variant then index (RunId), so
// they are renumbered when runs or variants are added. REQUIRES: 0 <= old_id < current.total_runs(), GrowthChanges(current, grown) ok.
int GrownRunId(const CampaignConfig& current, const CampaignConfig& grown, int old_id);

}  // namespace chainlab
