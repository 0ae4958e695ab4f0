// What the hill climber's tests share: a small campaign config (and, from test_campaign.h, made-up
// evaluation results).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "campaign/campaign_config.h"
#include "common/evaluation.h"
#include "tests/campaign/test_campaign.h"

namespace chainlab::hill_climber_testing {

// A small campaign: one regime (quadruped), one trial at d = 0, a large steps budget, and a scaffold
// that fails after 3 generations.
inline CampaignConfig SmallConfig(int runs_per_trial = 1, double budget = 1e12, int failure_generations = 3,
                                  const char* unit = "steps") {
  return testing::OneTrialCampaign({.name = "hill",
                                    .seed = 42,
                                    .runs = runs_per_trial,
                                    .unit = unit,
                                    .budget = budget,
                                    .scaffold = "initial_steps = 100\nharden_distance = 0.01\nease_steps = 10\n"
                                                "failure_generations = " +
                                                std::to_string(failure_generations)});
}

using testing::Outcome;

}  // namespace chainlab::hill_climber_testing
