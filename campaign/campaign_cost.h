// What a campaign costs in CPU time, from this machine's measured time per simulated step (`chainlab
// cost`, worker/step_speed.h measures it): plain arithmetic on the config, no simulator.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "campaign/campaign_config.h"
#include "common/morphology.h"

namespace chainlab {

// The second answers verification asks for, as a share of the evaluations:
//   none: 0; all: every result answered twice (1.0);
//   adopted: +8.9% measured on the `trials` preset (README, "Benchmarks" (f), bench/verify_cost.sh;
//   docs/config.md "The paper preset's budget" uses the same figure).
double VerifyExtraShare(VerifyPolicy policy);

// One regime's part of a campaign's cost.
struct RegimeCost {
  Morphology morphology = Morphology::kQuadruped;
  int runs = 0;                 // trials x variants x runs per trial
  double steps = 0;             // runs x budget (a steps budget); 0 with a CPU-seconds budget
  double cpu_hours = 0;         // without verification's second answers
};

struct CampaignCost {
  std::vector<RegimeCost> regimes;  // in config order
  double cpu_hours = 0;             // the sum, without verification
  double verify_extra_share = 0;    // VerifyExtraShare(config.scheduler.verify)
  double cpu_hours_verified = 0;    // cpu_hours x (1 + verify_extra_share)
  int cores = 1;
  double days = 0;                  // cpu_hours_verified / cores / 24
};

// The cost of `config` on `cores` cores whose time per simulated step is `us_per_step` (per
// morphology, microseconds). A steps budget: runs x budget x time per step; a CPU-seconds budget:
// runs x budget (the time per step is not needed). REQUIRES: cores >= 1; with a steps budget,
// us_per_step holds every morphology of config.regimes.
CampaignCost EstimateCost(const CampaignConfig& config, const std::map<Morphology, double>& us_per_step, int cores);

}  // namespace chainlab
