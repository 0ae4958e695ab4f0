#include "campaign/campaign_cost.h"

namespace chainlab {

double VerifyExtraShare(VerifyPolicy policy) {
  switch (policy) {
    case VerifyPolicy::kNone: return 0.0;
    case VerifyPolicy::kAdopted: return 0.089;
    case VerifyPolicy::kAll: return 1.0;
  }
  return 0.0;
}

CampaignCost EstimateCost(const CampaignConfig& config, const std::map<Morphology, double>& us_per_step, int cores) {
  CampaignCost cost;
  cost.cores = cores;
  const int runs_per_regime = config.trials() * config.variant_count() * config.runs_per_trial;
  for (Morphology m : config.regimes) {
    RegimeCost r;
    r.morphology = m;
    r.runs = runs_per_regime;
    if (config.budget_unit == BudgetUnit::kSteps) {
      r.steps = static_cast<double>(r.runs) * config.budget_per_run;
      r.cpu_hours = r.steps * us_per_step.at(m) * 1e-6 / 3600.0;
    } else {
      r.cpu_hours = static_cast<double>(r.runs) * config.budget_per_run / 3600.0;
    }
    cost.cpu_hours += r.cpu_hours;
    cost.regimes.push_back(r);
  }
  cost.verify_extra_share = VerifyExtraShare(config.scheduler.verify);
  cost.cpu_hours_verified = cost.cpu_hours * (1.0 + cost.verify_extra_share);
  cost.days = cost.cpu_hours_verified / cores / 24.0;
  return cost;
}

}  // namespace chainlab
