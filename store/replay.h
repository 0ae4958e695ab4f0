// What `chainlab replay` re-evaluates: one controller a campaign recorded (a parent of a run's
// lineage, or one of its successes), with the environment and ODE seed it was evaluated with, so
// that re-evaluating it reproduces the recorded fitness.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "campaign/campaign_config.h"
#include "common/evaluation.h"
#include "common/status.h"
#include "store/store.h"

namespace chainlab {

// Which controller of a run: exactly one of the two, or neither (the run's current parent).
struct ReplaySelection {
  int run_id = 0;
  std::optional<std::int64_t> generation;  // the parent the run had after generation G (replayed in the
                                           // environment it was adopted in, not the run's at G)
  std::optional<int> success;              // success number SEQ of the run (0-based; -1: the last)
};

struct ReplayTarget {
  EvaluationInput input;        // genome, morphology, rules, target distance, steps, ODE seed
  std::string description;      // e.g. "run 3, lineage entry 57 (adopted at generation 812)"
  double recorded_fitness = 0;  // the fitness the campaign recorded for this evaluation
  bool exact_seed = true;       // false: the row predates schema 2, the ODE seed is evaluation 0's
};

// Finds the selected controller in `store` (whose campaign is `config`). Errors name the run and
// what is missing (no such run, no lineage entry by generation G, no success SEQ).
Result<ReplayTarget> FindReplayTarget(Store& store, const CampaignConfig& config, const ReplaySelection& selection);

}  // namespace chainlab
